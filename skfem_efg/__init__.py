"""skfem_efg: Element-Free Galerkin bases for scikit-fem, FE–EFG coupling and
dynamic crack propagation in 2D linear elasticity.

Heavy modules (numba kernels) load on first use: ``import skfem_efg`` and
a pure-FE script never compile them.
"""

from importlib import import_module

from .materials import Elastic

__version__ = "0.1.0"

_LAZY = {
    "EFGBasis": "skfem_efg.bases.efg",
    "EFGFacetBasis": "skfem_efg.bases.efg",
    "InterfaceBasis": "skfem_efg.bases.interface",
    "Model": "skfem_efg.model",
    "asm": "skfem_efg.forms",
    "ScalarEFGBasis": "skfem_efg.bases.toolbox",
    "consistent_mass": "skfem_efg.assembly",
    "stiffness": "skfem_efg.assembly",
    "mass": "skfem_efg.assembly",
    "lumped_mass": "skfem_efg.assembly",
    "selective_elasticity": "skfem_efg.selective",
    "Dirichlet": "skfem_efg.boundary",
    "solve": "skfem_efg.solvers.static",
    "Explicit": "skfem_efg.solvers.explicit",
    "Load": "skfem_efg.solvers.explicit",
    "Motion": "skfem_efg.solvers.explicit",
    "Support": "skfem_efg.solvers.explicit",
    "BlowUpError": "skfem_efg.solvers.explicit",
    "courant_dt": "skfem_efg.solvers.explicit",
    "PointHistory": "skfem_efg.solvers.recorders",
    "ReactionHistory": "skfem_efg.solvers.recorders",
    "EnergyHistory": "skfem_efg.solvers.recorders",
    "Constant": "skfem_efg.solvers.timefunctions",
    "Step": "skfem_efg.solvers.timefunctions",
    "RampHold": "skfem_efg.solvers.timefunctions",
    "Triangle": "skfem_efg.solvers.timefunctions",
    "Tabulated": "skfem_efg.solvers.timefunctions",
    "run_study": "skfem_efg.studies",
    "CrackGrowth": "skfem_efg.fracture.growth",
    "SIFHistory": "skfem_efg.fracture.history",
    "VTKSeries": "skfem_efg.output.vtk",
    "write_state": "skfem_efg.output.vtk",
    "render": "skfem_efg.output.render",
    "load_scene": "skfem_efg.scenes.run",
    "run_scene": "skfem_efg.scenes.run",
}

__all__ = ["Elastic", *_LAZY]


def __getattr__(name):
    if name in _LAZY:
        return getattr(import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'skfem_efg' has no attribute {name!r}")
