import numpy as np, skfem
from scipy.sparse import diags
from skfem_efg import Elastic, Model
from skfem_efg.geometry import Crack
from skfem_efg.solvers.stepsize import estimate_omega_max
from skfem_efg.fracture.contact import face_contact
mat = Elastic(E=1.0, nu=0.3, rho=1.0, plane="strain")
for n, L in ((40, 0.8), (80, 0.8), (40, 1.6)):
    mesh = skfem.MeshQuad.init_tensor(np.linspace(0, 2, n + 1), np.linspace(0, 2, n + 2))
    model = Model(mesh, mat, efg=lambda x: np.ones(x.shape[1], dtype=bool),
                  cracks=[Crack(np.array([[1 - L/2, 1.0], [1 + L/2, 1.0]]), tips="both", name="c")])
    K, m = model.stiffness(), model.mass(lumped=True)
    c = face_contact(model)
    h = 2 / n
    wK = estimate_omega_max(K, m)
    for alpha in (1, 10, 100, 1000):
        kappa = alpha * mat.E / h
        Kc = c.B.T @ diags(kappa * c.w) @ c.B
        w = estimate_omega_max(K + Kc, m)
        print(f"n={n} L={L} alpha={alpha}: kappa={kappa:.3g} omega ratio {w/wK:.3f}  weyl {np.sqrt(1 + kappa*c.largest(1/m)/wK**2):.3f}")
