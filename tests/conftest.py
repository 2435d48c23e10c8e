import numpy as np
import pytest
import skfem

from skfem_efg.scenes import builtin
from skfem_efg.scenes.tomlfile import dumps


def grid(nx=8, ny=4, L=2.0, H=1.0, perturb=0.0, seed=0):
    """nx × ny quad cells on [0, L] × [0, H]; interior nodes moved by up to
    ``perturb`` of the spacing."""
    m = skfem.MeshQuad.init_tensor(np.linspace(0, L, nx + 1), np.linspace(0, H, ny + 1))
    if perturb:
        p = m.p.copy()
        inner = np.setdiff1d(np.arange(m.nvertices), m.boundary_nodes())
        h = np.array([[L / nx], [H / ny]])
        p[:, inner] += perturb * h * np.random.default_rng(seed).uniform(-1, 1, (2, inner.size))
        m = skfem.MeshQuad(p, m.t)
    return m


@pytest.fixture
def mesh():
    return grid()


@pytest.fixture
def perturbed_mesh():
    return grid(perturb=0.3)


def write_scene(tmp_path, name, edit=None):
    """A built-in scene (after ``edit(dict)``) written as TOML in tmp_path."""
    data = builtin.scene(name)
    if edit is not None:
        edit(data)
    path = tmp_path / f"{name}.toml"
    path.write_text(dumps(data))
    return path


def assert_growth_resumes(run, steps: int, killed: int, path) -> tuple:
    """``run(steps, path)`` → (Result, CrackGrowth) of a growth run:
    killed after ``killed`` steps and resumed from the checkpoint at
    ``path`` to ``steps``, its state, paths and K history equal an
    uninterrupted run's bitwise. Returns the uninterrupted (Result,
    CrackGrowth)."""
    ref, g_ref = run(steps, None)
    run(killed, path)
    res, g = run(steps, path)
    np.testing.assert_array_equal(res.state.u, ref.state.u)
    for name, p in g_ref.paths().items():
        np.testing.assert_array_equal(g.paths()[name], p)
    np.testing.assert_array_equal(res.histories["growth"]["KI"], ref.histories["growth"]["KI"])
    return ref, g_ref
