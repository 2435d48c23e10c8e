import sys, numpy as np
sys.argv = ["x", "40"]
exec(open("/work/scratch/contact_k.py").read().split("for enrich in")[0])
for ps, sw in ((2, 2000), (4, 4000), (4, 40000)):
    model, f = plate()
    c = face_contact(model, per_spacing=ps); c.tol = 1e-4 if sw < 40000 else 1e-10; c.sweeps = sw
    s = Explicit.from_model(model, beta1=0.99, loads=[Load(f, RampHold(3.0))], contact=c)
    res = s.run(t_end=6.0, progress=False)
    fine = face_contact(model, per_spacing=20)
    g = fine.gaps(res.state.u)
    x = fine.points[:, 0]
    sel = x > 1.2
    print(ps, sw, "sweeps/step", s.stepper.out[1] / s.stepper.out[2], "fine gap min", g.min(), "near tip:", np.round(g[sel][::4] * 1e3, 3))
    lam = s.contact_forces(); print("  lam near tip", np.round(lam[c.points[:, 0] > 1.2], 4))
    print("  K", stress_intensity(model, res.state.u, model.cracks[0], "end", 0.2, velocity=res.state.v, acceleration=res.state.a, faces=(c.points, c.normals, lam, c.lengths)))
