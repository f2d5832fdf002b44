"""The report of ``beyond_ddpgfd.py``: one table per demo regime, d3rlpy's cells beside, the issue's targets.

Two sections of docs/benchmarks.md: the methods as shipped (with vanilla) and the DDPGfD variants with
DDPGfD's tuned TD3 settings (:data:`beyond_ddpgfd_cells.TUNED`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import d3rlpy_peer
import numpy as np
from bc_quality import success
from beyond_ddpgfd_cells import HELD_OUT_SEED, METHODS, TUNED, TUNED_FROM, TUNED_KEYS, Cells, logs_demo_share
from regimes import ENV_ID, REGIMES, regime_recipe
from report import BENCHMARKS_MD, write_section
from seed_cells import cell_row, held_out_iqm, paired_gain

#: the report's two sections: the methods as shipped (and vanilla), and the variants with DDPGfD's tuned settings
SHIPPED_SECTION, TUNED_SECTION = "beyond-ddpgfd", "beyond-ddpgfd-tuned"


def write_report(cells: Cells, results: dict[tuple[str, str], list[dict[str, Any]]], checkpoints: list[int],
                 sizes: tuple[int, int], header: tuple[str, str], path: Path = BENCHMARKS_MD) -> None:  # fmt: skip
    """Write the report's two sections into ``path``: the shipped methods' (only when every cell has results) and the tuned.

    :param sizes: the seeds per cell and the held-out episodes
    :param header: the command and what follows it in each section's first line
    """
    (n_seeds, n_held_out), (command, details) = sizes, header
    shipped = {key: runs for key, runs in cells.items() if key[1] not in TUNED}
    missing = [f"{regime} {method}" for (regime, method) in shipped if not results[(regime, method)]]
    if missing:  # its rows came from runs no longer kept: rewriting it would blank them
        print(f"Section '{SHIPPED_SECTION}' kept as it is: no results kept here for {len(missing)} of its cells "
              f"({', '.join(missing[:4])}{', ...' if len(missing) > 4 else ''}).")  # fmt: skip
    else:
        tables = regime_tables(
            shipped, results, checkpoints, n_seeds, n_held_out, against_ddpgfd=True, peer_algos=list(d3rlpy_peer.ALGOS)
        )
        markdown = f"## Random targets: beyond DDPGfD\n\nCommand: `{command}` {details}\n\n{tables}"
        write_section(SHIPPED_SECTION, markdown, path)
    tuned = {key: runs for key, runs in cells.items() if key[1] in TUNED}
    known = [algo for algo in d3rlpy_peer.ALGOS if algo.endswith("_known")]  # the peer with the same care
    tables = regime_tables(tuned, results, checkpoints, n_seeds, n_held_out, against_ddpgfd=False, peer_algos=known)
    intro = (
        "The Q-filter, IBRL, prioritised and RLPD-style entries with "
        f"`{TUNED_FROM}`'s tuned {', '.join(TUNED_KEYS)} (and its demo ratio where the variant has one; RLPD-style "
        "keeps its 50/50 sampling), beside d3rlpy with the settings known to work (at its defaults: the table above). "
        "Each run's evaluation is kept in git (`benchmarks/recorded/beyond_ddpgfd`)."
    )
    markdown = (f"### The DDPGfD variants with DDPGfD's tuned TD3 settings\n\n{intro} Command: "
                f"`{command} --methods {' '.join(TUNED)}` {details}\n\n{tables}")  # fmt: skip
    write_section(TUNED_SECTION, markdown, path)


def regime_tables(cells: Cells, results: dict[tuple[str, str], list[dict[str, Any]]], checkpoints: list[int],
                  n_seeds: int, n_held_out: int, against_ddpgfd: bool, peer_algos: list[str]) -> str:  # fmt: skip
    """One table per regime of ``cells`` (vanilla's first when it is there), d3rlpy's ``peer_algos`` beside, its targets."""
    rows: list[str] = []
    for regime in ["-", *sorted(REGIMES)]:
        keys = [key for key in cells if key[0] == regime]
        if not keys:
            continue
        title = "no demonstrations" if regime == "-" else f"{regime}: {_describe(regime)}"
        if regime != "-":
            title += f"; the demonstrator without noise: {demonstrator_success(regime, n_held_out):.1%} held out"
        rows += [f"**{title}**", "", "| method | seeds | held-out success, IQM [95% CI] | first >= 0.9 (steps, median) "
                 "| wall s to it (median) | lowest after it |", "|---|---|---|---|---|---|"]  # fmt: skip
        for key in keys:
            label = "vanilla" if key[1] == "vanilla" else METHODS[key[1]][0]
            done, planned = results[key], len(cells[key])
            empty = f"| {label} | not run yet (0 of {planned}) | | | | |"
            rows.append(cell_row(label, done, checkpoints, planned) if done else empty)
        peers: dict[str, list[dict[str, Any]]] = {}
        if regime != "-":
            for algo in peer_algos:
                label = d3rlpy_peer.ALGOS[algo]
                peer = d3rlpy_peer.load_results(regime, algo, range(1, n_seeds + 1))
                rows.append(
                    cell_row(label, peer, checkpoints, n_seeds)
                    if peer
                    else f"| {label} | not run yet (`python benchmarks/d3rlpy_peer.py`) | | | | |"
                )
                if len(peer) == n_seeds:
                    peers[label] = peer
            complete = {key[1]: results[key] for key in keys if len(results[key]) == len(cells[key])}
            rows += ["", targets(regime, complete, peers, checkpoints, against_ddpgfd)]
        shares = [r["demo_share"] for key in keys if logs_demo_share(key[1]) for r in results[key] if "demo_share" in r]
        if shares:
            first, last = np.mean(shares, axis=0)
            rows.append("")
            rows.append(f"Prioritised replay's demo share of its batches (mean over {len(shares)} seeds): {first:.2f} in the "
                        f"first tenth of the logged updates, {last:.2f} in the last quarter.\n")  # fmt: skip
        rows.append("")
    return "\n".join(rows)


def targets(regime: str, complete: dict[str, list[dict[str, Any]]], peers: dict[str, list[dict[str, Any]]],
            checkpoints: list[int], against_ddpgfd: bool = True) -> str:  # fmt: skip
    """The issue's targets for a regime, checked on its complete cells: the best method by held-out IQM.

    ``against_ddpgfd=False`` (a table without DDPGfD's cell) leaves out the paired gain over DDPGfD.
    """
    if not complete:
        return "Targets: no complete cell yet."
    best = max(complete, key=lambda method: held_out_iqm(complete[method]))
    runs, name = complete[best], METHODS[best][0]
    held = np.array([r["held_out"] for r in runs])
    parts = [f"Best method here (held-out IQM, complete cells): **{name}**"]
    if regime == "R2":
        first = [next((c for c, v in zip(checkpoints, r["curve"], strict=True) if v >= 0.9), None) for r in runs]
        stable = [min(r["curve"][checkpoints.index(f) :]) >= 0.9 for r, f in zip(runs, first, strict=True) if f is not None]
        parts.append(f">= 0.99 held out on {int(np.sum(held >= 0.99))} of {len(runs)} seeds (target 9 of 10)")
        parts.append(f"first >= 0.9 within 2000 steps on {sum(f is not None and f <= 2000 for f in first)} of {len(runs)}")
        parts.append(f"never below 0.9 after first reaching it on {sum(stable)} of the {len(stable)} seeds that reach it")
    elif regime == "R3":
        parts.append(f">= 0.9 held out on {int(np.sum(held >= 0.9))} of {len(runs)} seeds (target 9 of 10)")
    if against_ddpgfd:
        if best != "ddpgfd" and "ddpgfd" in complete:
            parts.append(f"gain over DDPGfD {paired_gain(runs, complete['ddpgfd'])}")
        elif best == "ddpgfd":
            parts.append("gain over DDPGfD: none, DDPGfD is the best")
        else:
            parts.append("DDPGfD's cell not complete")
    if peers:
        peer = max(peers, key=lambda label: held_out_iqm(peers[label]))
        parts.append(f"over d3rlpy's best here ({peer.removeprefix('d3rlpy ')}) {paired_gain(runs, peers[peer])}")
    else:
        parts.append("d3rlpy's cells not complete")
    return "Targets: " + "; ".join(parts) + "."


def demonstrator_success(regime: str, n_episodes: int) -> float:
    """The regime's demonstrator without noise on the held-out episodes."""
    import gymnasium as gym

    import sb3_demos_envs  # noqa: F401
    from sb3_demos.data.experts import load_expert

    env = gym.make(ENV_ID)
    expert = load_expert("ik", env, REGIMES[regime].get("expert_kwargs"))
    return success(expert, ENV_ID, n_episodes, HELD_OUT_SEED)


def _describe(regime: str) -> str:
    recipe = regime_recipe(regime)
    slow = f", expert_kwargs {recipe['expert_kwargs']}" if "expert_kwargs" in recipe else ""
    return f"{recipe['n_episodes']} IK demonstrations, noise 0.1{slow}"
