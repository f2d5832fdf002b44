"""A cell of a seed grid in a benchmark table: its row (IQM, interval, first checkpoint >= 0.9) and paired gains.

A run's result is a mapping with ``held_out`` (the final model's held-out success), ``curve``
(success at each checkpoint) and ``wall_seconds`` (or ``curve_wall``, the wall time at each
checkpoint). Shared by ``beyond_ddpgfd.py`` and ``tuning_studies.py``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from stats import bootstrap_ci, iqm


def cell_row(label: str, results: list[dict[str, Any]], checkpoints: list[int], planned: int | None = None) -> str:
    """One table row: seeds, held-out IQM [95% CI], median first checkpoint >= 0.9, wall seconds to it, lowest after it."""
    held_out = np.array([r["held_out"] for r in results])
    low, high = bootstrap_ci(held_out, iqm) if len(held_out) > 1 else (held_out[0], held_out[0])
    firsts, lows, walls = [], [], []
    for r in results:
        reached = [i for i, value in enumerate(r["curve"]) if value >= 0.9]
        if reached:
            firsts.append(checkpoints[reached[0]])
            # d3rlpy's runs record the wall time at each checkpoint (offline steps included); the
            # SB3 runs' is prorated from their total (one gradient step per env step throughout)
            wall = r.get("curve_wall")
            walls.append(wall[reached[0]] if wall else r["wall_seconds"] * checkpoints[reached[0]] / checkpoints[-1])
            lows.append(min(r["curve"][reached[0] :]))
    seeds = str(len(results)) if planned in (None, len(results)) else f"{len(results)} of {planned} (the rest not run yet)"
    cells = [label, seeds, f"{iqm(held_out):.3f} [{low:.3f}, {high:.3f}]"]
    if firsts:
        cells += [f"{np.median(firsts):.0f} ({len(firsts)}/{len(results)})", f"{np.median(walls):.0f} s", f"{min(lows):.3f}"]
    else:
        cells += [f"not reached (0/{len(results)})", "-", "-"]
    return "| " + " | ".join(cells) + " |"


def paired_gain(a: list[dict[str, Any]], b: list[dict[str, Any]]) -> str:
    """Held-out success of ``a`` minus ``b`` over the seeds both ran (seed order): mean [95% bootstrap CI]."""
    n = min(len(a), len(b))
    difference = np.array([x["held_out"] for x in a[:n]]) - np.array([y["held_out"] for y in b[:n]])
    low, high = bootstrap_ci(difference, np.mean) if n > 1 else (difference[0], difference[0])
    side = "above 0" if low > 0 else "below 0" if high < 0 else "includes 0"
    return f"{np.mean(difference):+.3f} [{low:+.3f}, {high:+.3f}] ({side}, {n} paired seeds)"


def held_out_iqm(results: list[dict[str, Any]]) -> float:
    """IQM over seeds of the final models' held-out success."""
    return float(iqm(np.array([r["held_out"] for r in results])))
