import time, sys, numpy as np, skfem
from skfem_efg import Elastic, Model
from skfem_efg.geometry import Crack
from skfem_efg.solvers.explicit import Explicit, Load
from skfem_efg.solvers.timefunctions import RampHold
from skfem_efg.fracture.contact import face_contact
from skfem_efg.fracture.interaction import stress_intensity
mat = Elastic(E=1.0, nu=0.3, rho=1.0, plane="strain")
W = H = 2.0; n = 40
def plate(crack=True, sign=-1.0):
    mesh = skfem.MeshQuad.init_tensor(np.linspace(0, W, n + 1), np.linspace(0, H, n + 2))
    mesh = mesh.with_boundaries({"top": lambda x: np.isclose(x[1], H), "bottom": lambda x: np.isclose(x[1], 0.0)})
    cr = [Crack(np.array([[0.6, 1.0], [1.4, 1.0]]), tips="both", name="c")] if crack else []
    model = Model(mesh, mat, efg=lambda x: np.ones(x.shape[1], dtype=bool), cracks=cr)
    f = model.traction("top", [0.0, sign]) + model.traction("bottom", [0.0, -sign])
    return model, f
x = np.array([[0.3, 1.0, 1.7, 1.0, 0.45], [1.0, 0.5, 1.0, 1.5, 1.0]])
for sign, contact, ps in [(-1, False, 1), (1, False, 1)] + [(-1, True, float(p)) for p in sys.argv[1:]]:
    model, f = plate(sign=sign)
    c = face_contact(model, per_spacing=ps) if contact else None
    t0 = time.perf_counter()
    s = Explicit.from_model(model, beta1=0.99, loads=[Load(f, RampHold(3.0))], contact=c)
    res = s.run(t_end=6.0, progress=False)
    u = res.state.u
    if c is not None:
        g = c.gaps(u); print("npts", c.n, "gap min", g.min(), "max", g.max(), "sweeps", s.stepper.out[1], "steps", s.stepper.out[2])
    print(sign, contact, ps, "sigma_yy", np.round(model.stress(u, x)[1], 4), "K", stress_intensity(model, u, model.cracks[0], "end", 0.2), "bal", s.energies(res.state)["balance"], time.perf_counter() - t0)
model, f = plate(crack=False)
s = Explicit.from_model(model, beta1=0.99, loads=[Load(f, RampHold(3.0))])
res = s.run(t_end=6.0, progress=False)
print("uncracked sigma_yy", np.round(model.stress(res.state.u, x)[1], 4), "bal", s.energies(res.state)["balance"])
# K with faces term for the contact run
model, f = plate(sign=-1)
c = face_contact(model)
s = Explicit.from_model(model, beta1=0.99, loads=[Load(f, RampHold(3.0))], contact=c)
res = s.run(t_end=6.0, progress=False)
lam = s.contact_forces()
print("lam", lam.round(4))
for d in (0.15, 0.2, 0.3):
    print("d", d, "K plain", stress_intensity(model, res.state.u, model.cracks[0], "end", d),
      "with faces", stress_intensity(model, res.state.u, model.cracks[0], "end", d, faces=(c.points, c.normals, lam)),
      "dyn", stress_intensity(model, res.state.u, model.cracks[0], "end", d, velocity=res.state.v, acceleration=res.state.a, faces=(c.points, c.normals, lam)))
