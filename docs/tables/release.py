"""docs/fracture.md: a running tip's K with the advance released at once or
gradually (Freund's running crack, problems.freund.running_crack)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from skfem_efg.problems.freund import running_crack

from . import Block, Table

PAGE = "docs/fracture.md"

#: (case, n_c, release, stages, keyword arguments of running_crack)
CASES = (
    ("1.15h per update, the stable step", 10, "sudden", None, {}),
    ("", 10, "gradual", 2, {}),
    ("", 10, "gradual", 5, {}),
    ("", 10, "gradual", None, {}),
    ("1.15h per update, step ÷ 30 (the seed's 300-step updates)", 300, "sudden", None,
     {"dt_divisor": 30}),
    ("", 300, "gradual", None, {"dt_divisor": 30}),
    ("", 300, "gradual", 30, {"dt_divisor": 30}),
    ("", 300, "gradual", 100, {"dt_divisor": 30}),
    ("1.15h per update, d = 3h", 10, "sudden", None, {"d": 0.3}),
    ("", 10, "gradual", None, {"d": 0.3}),
    ("0.4 c_R, 1.15h per update", 5, "sudden", None, {"speed": 0.4}),
    ("", 5, "gradual", None, {"speed": 0.4}),
    ("small advances: 0.23h per update", 2, "sudden", None, {}),
)


def release_table() -> Block:
    rows = []
    for case, n_c, release, stages, kw in CASES:
        r = running_crack(n_c, release, stages, **kw)
        ratio = r["ratio"]
        S = "" if release == "sudden" else f", S = {r['stages']}"
        rows.append([case, f"{release}{S}", f"{r['advance_h']:.2f}", str(ratio.size),
                     f"{ratio.min():.3f} … {ratio.max():.3f}",
                     f"{100 * np.abs(ratio - 1).max():.1f}", f"{r['run_s']:.1f}"])
    return Block(rows, notes=[
        "Freund's plate W × H = 24 × 8.1, a = 12, h = 0.1, plane strain, ν = 0.3; "
        "K_Ic = Freund's K at c_d t' = 1.5, then a straight run at 0.2 c_R (unless "
        "stated), J-domain d = 2h (unless stated), a check at every update; the ratio "
        "is K_I / (k(v)·K_I(t, 0)) at every check from c_d t' = 3 to H − h."])


#: the beam run of the stress-law comparison: John & Shah's ¾-in notch,
#: Fleming enrichment with HRZ lumping, the seed's 300-step updates
BEAM_KW = {"gamma": 0.734, "speed": "stress", "n_c": 300, "notch": 0.75 * 0.0254,
           "model_options": {"enrich": "fleming", "lumping": "hrz"}}
BEAM_PLOT = "docs/img/beam_stress_release.png"


def _events(h: dict, k: int) -> list[str]:
    """A tip's starts and arrests: time (µs), K_eq/K_Ic read there, y (mm)."""
    from skfem_efg.problems import beam

    on = h["running"][:, k] > 0
    out = []
    for i in np.nonzero(on[1:] != on[:-1])[0] + 1:
        keq = h["Keq"][i, k] / beam.K_IC
        read = "stopped" if not np.isfinite(keq) else f"K_eq {keq:.2f} K_Ic"
        out.append(f"{'starts' if on[i] else 'arrests'} {h['t'][i] * 1e6:.0f} µs ({read}, "
                   f"y = {h['y'][i, k] * 1e3:.0f} mm)")
    return out


def beam_release() -> Block:
    """The beam with the stress-driven speed, released at once and
    gradually: each tip's starts and arrests and how far it grew; writes
    the K_eq histories to docs/img/beam_stress_release.png."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from skfem_efg.problems import beam

    rows, runs = [], {}
    for release in ("sudden", "gradual"):
        r = beam.run(release=release, **BEAM_KW)
        runs[release] = r
        for k, (name, _) in enumerate(r["tips"]):
            rows.append([release, name, "; ".join(_events(r["sif"], k)),
                         f"{r['grown'][name] * 1e3:.1f} mm"])
    fig, axes = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    for ax, (k, name) in zip(axes, enumerate(("midspan", "notch"))):
        for release, style in (("sudden", "-"), ("gradual", "--")):
            h = runs[release]["sif"]
            ax.plot(h["t"] * 1e6, h["Keq"][:, k] / beam.K_IC, style, label=release)
            on = h["running"][:, k] > 0
            ax.plot(h["t"][on] * 1e6, h["Keq"][on, k] / beam.K_IC, "." if release == "sudden"
                    else "x", ms=3, color=ax.lines[-1].get_color())
        ax.axhline(1.0, color="0.5", lw=0.8)
        ax.set_ylabel(f"{name}: K_eq / K_Ic")
        ax.set_ylim(-0.2, 2.5)
        ax.legend(loc="upper left", fontsize=8)
    axes[-1].set_xlabel("t (µs); markers: the tip runs")
    axes[0].set_title("beam, γ = 0.734, stress-driven speed, ¾-in notch, Fleming")
    fig.tight_layout()
    fig.savefig(Path(__file__).resolve().parents[2] / BEAM_PLOT, dpi=110)
    plt.close(fig)
    return Block(rows, notes=[f"The K_eq histories: ![the beam's K_eq, sudden and gradual "
                              f"release](img/{BEAM_PLOT.rsplit('/', 1)[1]})"])


TABLES = [
    Table("fracture-release", PAGE,
          ("case", "release", "advance per update (h)", "checks", "K_I / k(v)K_I(t, 0)",
           "worst |error| %", "run time (s)"),
          release_table, fast=False, timing_columns=(6,),
          what="Freund's running crack: K_I after sudden and gradual release of each advance"),
    Table("fracture-beam-release", PAGE, ("release", "tip", "starts and arrests", "grew"),
          beam_release, fast=False,
          what="the beam, γ = 0.734, stress-driven speed: starts and arrests, sudden or gradual"),
]
