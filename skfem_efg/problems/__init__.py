"""Problems: the study problems with their references, runs and metrics.

- :mod:`.timoshenko`: the Timoshenko cantilever (exact solution, FE, EFG
  and hybrid runs); :mod:`.edge_crack`: the single-edge-crack plate with
  Tada's geometry factor; :mod:`.williams_patch`: Williams' field round a
  square patch, the tip anywhere (exact K); :mod:`.freund`: Freund's
  suddenly loaded crack;
  :mod:`.beam`: the three-point-bend beam with growing cracks;
  :mod:`.kalthoff`: the Kalthoff–Winkler plate; :mod:`.shear_wall`: the
  cracked shear wall under a pulse; :mod:`.kirsch`: a circular hole in a
  plate under tension (Kirsch); :mod:`.grids`: graded node coordinates;
  :mod:`.metrics`: summary metrics of fracture runs for a study's results
  table;
- study scenes (``scene(params, folder) -> metrics``, see
  :mod:`skfem_efg.studies`) are registered by short name in :data:`SCENES`;
  :func:`get` resolves a short name or a ``"package.module:function"``
  string without importing anything else.

Layering: problems build on the library (model, solvers, fracture,
output) and import nothing from :mod:`skfem_efg.scenes`; the built-in
scene files of :mod:`skfem_efg.scenes.builtin` take their reference values
from here.
"""
from collections.abc import Callable
from importlib import import_module

#: short name → "module:function" of the built-in study scenes
SCENES = {
    "sent": "skfem_efg.problems.edge_crack:sent_scene",
    "cantilever": "skfem_efg.problems.timoshenko:cantilever_scene",
    "beam": "skfem_efg.problems.beam:beam_scene",
}


def get(name: str) -> Callable:
    """The scene function for a short name (:data:`SCENES`) or a
    ``"module:function"`` path; ValueError naming the known scenes."""
    target = SCENES.get(name, name)
    if ":" not in target:
        raise ValueError(f"unknown scene {name!r}: use one of {sorted(SCENES)} or "
                         "'package.module:function'")
    module, func = target.split(":", 1)
    try:
        return getattr(import_module(module), func)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"scene {name!r}: cannot load {target!r} ({exc})") from exc
