"""README.md: the Timoshenko cantilever, error against run time."""

from __future__ import annotations

from tables import Block, Table

GRIDS = (12, 24, 48, 96)


def _best(solve, *args, repeat=3):
    return min((solve(*args) for _ in range(repeat)), key=lambda r: r.time)


def timoshenko() -> Block:
    from skfem_efg.problems.timoshenko import solve_efg, solve_fe, solve_model

    solve_efg(12, 3)  # compile before timing
    solve_model(12, 3, (16.0, 32.0, None, None))
    rows, runs = [], []
    for nx in GRIDS:
        ny = nx // 4
        fe = _best(solve_fe, nx, ny)
        hy = _best(solve_model, nx, ny, (16.0, 32.0, None, None))
        efg = _best(solve_efg, nx, ny)
        runs.append((fe, hy, efg))
        rows.append((f"{nx}×{ny}", f"{fe.ndofs}",
                     f"{fe.energy_error:.2e}", f"{fe.time:.2g} s",
                     f"{hy.energy_error:.2e}", f"{hy.time:.2g} s",
                     f"{efg.energy_error:.2e}", f"{efg.time:.2g} s"))
    finest_fe = runs[-1][0]
    cheap = min((e for _, _, e in runs if e.energy_error <= finest_fe.energy_error),
                key=lambda r: r.time)
    acc = [f.energy_error / e.energy_error for f, _, e in runs]
    slow = [e.time / f.time for f, _, e in runs]
    return Block(
        rows,
        notes=[f"At equal nodes EFG is {min(acc):.0f}–{max(acc):.0f}× more accurate than "
               "Q4; the hybrid lies between (its FE ends set the error)."],
        timed_notes=[f"EFG reaches Q4's {finest_fe.nx}×{finest_fe.ny} accuracy on the "
                     f"{cheap.nx}×{cheap.ny} grid in {cheap.time / finest_fe.time:.2f}× the "
                     f"time; at equal nodes it is {min(slow):.0f}–{max(slow):.0f}× slower."])


TABLES = [
    Table("timoshenko-error-vs-time", "README.md",
          ("grid (cells)", "DOFs", "Q4 FE error", "time", "FE\\|EFG\\|FE error", "time",
           "EFG error", "time"),
          timoshenko, fast=True, timing_columns=(3, 5, 7),
          what="Timoshenko cantilever: energy-norm error and run time, FE, hybrid, EFG"),
]
