import sys, time, numpy as np, skfem
from skfem_efg import Elastic, Model
from skfem_efg.geometry import Crack
from skfem_efg.solvers.explicit import Explicit, Load
from skfem_efg.solvers.timefunctions import RampHold
from skfem_efg.fracture.contact import face_contact
from skfem_efg.fracture.interaction import stress_intensity
mat = Elastic(E=1.0, nu=0.3, rho=1.0, plane="strain")
n = int(sys.argv[1]) if len(sys.argv) > 1 else 40
def plate(sign=-1.0, enrich=None):
    mesh = skfem.MeshQuad.init_tensor(np.linspace(0, 2, n + 1), np.linspace(0, 2, n + 2))
    mesh = mesh.with_boundaries({"top": lambda x: np.isclose(x[1], 2), "bottom": lambda x: np.isclose(x[1], 0.0)})
    model = Model(mesh, mat, efg=lambda x: np.ones(x.shape[1], dtype=bool), cracks=[Crack(np.array([[0.6, 1.0], [1.4, 1.0]]), tips="both", name="c")], enrich=enrich)
    f = model.traction("top", [0.0, sign]) + model.traction("bottom", [0.0, -sign])
    return model, f
for enrich in (None, "fleming"):
  for ps, tol, sw in [(2, 1e-4, 2000), (3, 1e-4, 3000), (4, 1e-4, 4000)]:
    model, f = plate(enrich=enrich)
    c = face_contact(model, per_spacing=ps); c.tol = tol; c.sweeps = sw
    s = Explicit.from_model(model, beta1=0.99, loads=[Load(f, RampHold(float(sys.argv[2]) if len(sys.argv) > 2 else 3.0))], contact=c)
    t0 = time.perf_counter(); res = s.run(t_end=2 * (float(sys.argv[2]) if len(sys.argv) > 2 else 3.0), progress=False); el = time.perf_counter() - t0
    g = c.gaps(res.state.u); lam = s.contact_forces()
    K = stress_intensity(model, res.state.u, model.cracks[0], "end", 0.2, velocity=res.state.v, acceleration=res.state.a, faces=(c.points, c.normals, lam, c.lengths))
    K2 = stress_intensity(model, res.state.u, model.cracks[0], "end", 0.2, velocity=res.state.v, acceleration=res.state.a, faces=(c.points, c.normals, lam, c.lengths), face_stress=True)
    print("  face_stress K", K2)
    print(enrich, "ps", ps, "n", c.n, "gap", g.min(), "sweeps/step", s.stepper.out[1] / max(s.stepper.out[2], 1), "K", K, f"{el:.1f}s", flush=True)
