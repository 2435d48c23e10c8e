import time, numpy as np, skfem
from skfem_efg import Elastic, Model
from skfem_efg.geometry import Crack
from skfem_efg.solvers.explicit import Explicit, Load
from skfem_efg.solvers.timefunctions import Step, RampHold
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
import sys
for contact in [False]+[float(b) for b in sys.argv[1:]]:
    model, f = plate()
    c = face_contact(model, budget=contact) if contact else None
    t0 = time.perf_counter()
    s = Explicit.from_model(model, beta1=0.99, loads=[Load(f, RampHold(3.0))], contact=c)
    print("contact", contact, "omega_K", s.omega_K, "omega", s.omega_max, "kappa", s.kappa, "dt", s.dt, "npts", 0 if c is None else c.n)
    res = s.run(t_end=6.0, progress=False)
    u = res.state.u
    if c is not None:
        g = c.gaps(u); print("gap min", g.min(), "max", g.max())
    x = np.array([[0.3, 1.0, 1.7, 1.0], [1.0, 0.5, 1.0, 1.5]])
    sig = model.stress(u, x)
    print("sigma_yy", np.round(sig[1] if sig.shape[0]==3 else sig, 4))
    KI, KII = stress_intensity(model, u, model.cracks[0], "end", 0.2)
    print("K", KI, KII, "en", s.energies(res.state), time.perf_counter()-t0)
model, f = plate(crack=False)
s = Explicit.from_model(model, beta1=0.99, loads=[Load(f, RampHold(3.0))])
res = s.run(t_end=6.0, progress=False)
x = np.array([[0.3, 1.0, 1.7, 1.0], [1.0, 0.5, 1.0, 1.5]])
print("uncracked sigma", np.round(model.stress(res.state.u, x), 4))
