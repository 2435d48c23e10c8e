"""Built-in scenes (``skfem-efg scenes``), as scene dicts to write as TOML
and start from.

- ``wave_in_a_bar``: a steel bar hit by a piston (1 m/s), FE|EFG|FE,
  explicit with β₁ = 0.99 (the README's main example as a scene);
- ``timoshenko``: the Timoshenko cantilever, FE|EFG|FE, static, tip
  deflection against Timoshenko's 2D solution;
- ``sent``: a single-edge-cracked plate in tension (a/W = 0.5, H/W = 2,
  plane strain), EFG band with Fleming enrichment, K_I against Tada's
  polynomial;
- the seed's dynamic-fracture scenes of :mod:`.seed_scenes` (``beam``,
  ``kalthoff``, ``shear_wall_scan``, ``shear_wall``, ``shear_wall_2_scan``,
  ``shear_wall_2``, ``freund``), each with a quick variant (``quick=True``;
  ``skfem-efg scenes NAME --quick``).
"""

from __future__ import annotations

import math

from ..materials import Elastic
from . import seed_scenes
from .tomlfile import dumps

STEEL = {"name": "steel", "E": 200e9, "nu": 0.3, "rho": 8000.0, "plane": "strain"}

#: name → one-line description (the listing shows these without building a scene)
DESCRIPTIONS = {
    "wave_in_a_bar": "P-wave in a steel bar hit by a piston at 1 m/s; FE|EFG|FE",
    "timoshenko": "Timoshenko cantilever, parabolic end shear, FE|EFG|FE",
    "sent": "single edge crack in tension, a/W = 0.5, K_I against Tada",
    **seed_scenes.DESCRIPTIONS,
}


def _wave() -> dict:
    L, H = 0.2, 0.008
    c_d = Elastic(**{k: v for k, v in STEEL.items() if k != "name"}).c_d
    return {
        "scene": {"name": "wave_in_a_bar", "description": DESCRIPTIONS["wave_in_a_bar"]},
        "geometry": {"x": [0.0, L], "y": [0.0, H], "nx": 200, "ny": 8},
        "partition": {"efg": {"x0": 0.25 * L, "x1": 0.75 * L}, "fe_edges": "boundary"},
        "materials": [dict(STEEL)],
        "motions": [{"name": "piston", "edge": "left", "components": "x", "kind": "velocity",
                     "amplitude": 1.0, "time": {"type": "step", "t0": 0.0}}],
        "supports": [{"name": "rollers", "edge": ["bottom", "top"], "components": "y"}],
        "solver": {"type": "explicit", "t_end": float(f"{0.6 * L / c_d:.6g}"), "beta1": 0.99},
        "output": {"folder": "out/wave_in_a_bar", "vtu": True, "vtu_every": 20,
                   "history": {"points": [[0.25 * L, H / 2], [0.5 * L, H / 2],
                                          [0.75 * L, H / 2]],
                               "quantities": ["u", "sigma"], "every": 5,
                               "reactions": ["piston"], "energy": True}},
    }


def _timoshenko() -> dict:
    # problems.timoshenko loads scikit-fem (0.4 s): the listing does without it
    from ..problems.timoshenko import Cantilever

    c = Cantilever()
    return {
        "scene": {"name": "timoshenko", "description": DESCRIPTIONS["timoshenko"]},
        "geometry": {"x": [0.0, c.L], "y": [-c.D / 2, c.D / 2], "nx": 48, "ny": 12},
        "partition": {"efg": {"x0": c.L / 3, "x1": 2 * c.L / 3}},
        "materials": [{"name": "elastic", "E": c.E, "nu": c.nu, "plane": "stress"}],
        "loads": [{"name": "shear", "type": "traction", "edge": "right",
                   "value": [0.0, -c.P / c.D], "profile": "parabolic"}],
        "supports": [{"name": "wall", "edge": "left", "components": "x"},
                     {"name": "pin", "point": [0.0, 0.0], "components": "y"}],
        "solver": {"type": "static"},
        "output": {"folder": "out/timoshenko", "history": {"reactions": ["wall", "pin"]}},
        "report": [{"type": "displacement", "name": "tip deflection", "point": [c.L, 0.0],
                    "component": "y", "reference": -c.tip_deflection,
                    "reference_name": "Timoshenko"}],
    }


def _sent() -> dict:
    # problems.edge_crack loads scikit-fem (0.4 s): the listing does without it
    from ..problems.edge_crack import tada_sent_factor

    W, a, nx = 1.0, 0.5, 20
    return {
        "scene": {"name": "sent", "description": DESCRIPTIONS["sent"]},
        "geometry": {"x": [0.0, W], "y": [-W, W], "nx": nx, "ny": 2 * nx + 1},
        "partition": {"efg": {"y0": -0.7 * W, "y1": 0.7 * W}, "enrich": "fleming",
                      "dmax": 3.0},
        "materials": [{"name": "unit", "E": 1.0, "nu": 0.3, "plane": "strain"}],
        "cracks": [{"name": "edge", "points": [[0.0, 0.0], [a, 0.0]], "tips": "end"}],
        "loads": [{"name": "pull top", "edge": "top", "value": [0.0, 1.0]},
                  {"name": "pull bottom", "edge": "bottom", "value": [0.0, -1.0]}],
        "supports": [{"name": "pin", "point": [0.0, -W], "components": "xy"},
                     {"name": "roller", "point": [W, -W], "components": "y"}],
        "solver": {"type": "static"},
        "output": {"folder": "out/sent"},
        "report": [{"type": "sif", "name": "K_I", "crack": "edge", "tip": "end",
                    "d": 3.0 * W / nx,
                    "reference": float(f"{math.sqrt(math.pi * a) * tada_sent_factor(a / W):.6g}"),
                    "reference_name": "Tada"}],
    }


SCENES = {"wave_in_a_bar": _wave, "timoshenko": _timoshenko, "sent": _sent}
#: the scenes with a quick variant (name → scene(quick) -> dict)
QUICK = dict(seed_scenes.SCENES)


def names() -> list[str]:
    """The built-in scene names."""
    return list(SCENES) + list(QUICK)


def description(name: str) -> str:
    """A built-in scene's one-line description; KeyError naming the choices."""
    if name not in DESCRIPTIONS:
        raise KeyError(f"no built-in scene {name!r}; there are {names()}")
    return DESCRIPTIONS[name]


def has_quick(name: str) -> bool:
    """Whether a built-in scene has a quick variant."""
    return name in QUICK


def scene(name: str, quick: bool = False) -> dict:
    """A built-in scene dict (``quick``: its quick variant); KeyError naming
    the choices, ValueError for a scene without a quick variant."""
    if name in QUICK:
        return QUICK[name](quick)
    if name not in SCENES:
        raise KeyError(f"no built-in scene {name!r}; there are {names()}")
    if quick:
        raise ValueError(f"built-in scene {name!r} has no quick variant (it is quick); "
                         f"those with one: {list(QUICK)}")
    return SCENES[name]()


def toml(name: str, quick: bool = False) -> str:
    """A built-in scene as TOML text, with a header comment."""
    s = scene(name, quick)
    stem = f"{name}_quick" if quick else name
    head = (f"skfem_efg scene {name!r}{' (quick variant)' if quick else ''}: "
            f"{s['scene']['description']}\n"
            f"run it with:  skfem-efg run {stem}.toml\n"
            "reference of every key: docs/scenes.md")
    return dumps(s, head)
