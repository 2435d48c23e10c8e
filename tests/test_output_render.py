"""Off-screen pyvista renders and the message without pyvista."""

import subprocess
import sys

import numpy as np
import pytest
from conftest import grid

from skfem_efg import Elastic, Model

MAT = Elastic(1.0, 0.3, plane="stress")


def bent_bar():
    m = grid(16, 4, L=4.0, H=1.0)
    model = Model(m, MAT, efg=(1.0, 3.0, None, None))
    K = model.stiffness()
    f = model.traction(lambda x: np.isclose(x[0], 4.0), (0.0, -1e-3))
    u = model.solve(K, f, D=model.dofs(nodes=lambda x: np.isclose(x[0], 0.0)))
    return model, u


def test_render_png(tmp_path):
    """A PNG of the requested size, not blank: many colours, the body's
    colour map and the black region outlines."""
    import matplotlib.image as mpimg
    import pyvista  # noqa: F401  (in the test extra: a missing pyvista fails, not skips)

    from skfem_efg.geometry import Crack
    from skfem_efg.output.render import render

    model, u = bent_bar()
    crack = Crack(np.array([[2.0, 0.0], [2.0, 0.3]]), tips="end")  # drawn only
    path = render(tmp_path / "bar.png", model, u, "sigma_xx", window_size=(640, 320),
                  cracks=[crack])
    img = mpimg.imread(path)
    assert img.shape[:2] == (320, 640)
    rgb = (img[..., :3] * 255).astype(int)
    colours = np.unique(rgb.reshape(-1, 3), axis=0)
    assert len(colours) > 100
    white = (rgb == 255).all(axis=2).mean()
    assert 0.2 < white < 0.95  # background around a drawn body
    red = (rgb[..., 0] > 200) & (rgb[..., 1] < 60) & (rgb[..., 2] < 60)
    assert red.sum() > 20  # the crack
    assert not list(tmp_path.glob(".*"))
    with pytest.raises(ValueError, match="component"):
        render(tmp_path / "x.png", model, u, "sigma_zz")


def test_render_without_pyvista_names_the_extra(tmp_path):
    """With pyvista unimportable, render raises ImportError with the
    install hint and writes nothing."""
    code = ("import sys; sys.modules['pyvista'] = None\n"
            "import numpy as np, skfem\n"
            "from skfem_efg import Elastic, Model\n"
            "from skfem_efg.output.render import render\n"
            "m = skfem.MeshQuad.init_tensor(np.linspace(0, 1, 3), np.linspace(0, 1, 3))\n"
            "model = Model(m, Elastic(1.0, 0.3))\n"
            "try:\n"
            f"    render(r'{tmp_path / 'a.png'}', model, np.zeros(model.N))\n"
            "except ImportError as err:\n"
            "    print(err)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert 'pip install "skfem_efg[viz]"' in out.stdout
    assert not list(tmp_path.iterdir())
