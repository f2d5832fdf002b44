"""The grid of ``beyond_ddpgfd.py``: its methods, their YAML variants per demo regime, and the runs of each cell.

Every cell runs a shipped entry of ``ReacherPenaltyRandomSparse-v0`` with only the regime's demonstration
recipe (and the residual's cloned base) and the budget changed; the ``*_tuned`` methods also take DDPGfD's
tuned TD3 settings (:func:`with_tuned_td3`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from regimes import ENV_ID, REGIMES, regime_recipe
from zoo_runs import Run, shipped_settings, write_variant

METHODS = {
    "ddpgfd": ("DDPGfD", "td3_ddpgfd.yml"),
    "bc_preheat": ("BC + pre-heating", "td3_bc.yml"),
    "qfilter": ("DDPGfD + Q-filter", "td3_ddpgfd_qfilter.yml"),
    "residual": ("residual on the cloned base", "td3_residual_bc.yml"),
    "ibrl": ("IBRL", "td3_ibrl.yml"),
    "rlpd": ("RLPD-style", "td3_rlpd.yml"),
    "prioritized": ("prioritised (DDPGfD PER)", "td3_ddpgfd_per.yml"),
}
#: the DDPGfD variants again, with DDPGfD's tuned TD3 settings (the 30-trial study's, td3_ddpgfd.yml) in place of
#: the pre-tuning ones they ship with: the same care for the variants as for DDPGfD. The demo ratio is DDPGfD's
#: tuned one where the variant has a numeric ratio, except RLPD-style (its 50/50 sampling is the method's own);
#: prioritised replay keeps its single pool, RLPD-style its 2 gradient steps per env step.
TUNED_FROM, TUNED_KEYS = "td3_ddpgfd.yml", ("learning_rate", "batch_size", "gamma", "tau", "noise_std")
TUNED = {"qfilter_tuned": "qfilter", "ibrl_tuned": "ibrl", "prioritized_tuned": "prioritized", "rlpd_tuned": "rlpd"}
METHODS.update({name: (f"{METHODS[base][0]} (DDPGfD's tuned TD3 settings)", METHODS[base][1]) for name, base in TUNED.items()})
FIXED_SEED, HELD_OUT_SEED = 10_000, 20_000
Cells = dict[tuple[str, str], list[Run]]  # (regime, method) -> its runs; ("-", "vanilla") uses no demonstrations


def logs_demo_share(method: str) -> bool:
    """Whether a cell's runs log their batches' demo share (prioritised replay, shipped or tuned: ``--verbose 1``)."""
    return TUNED.get(method, method) == "prioritized"


def with_recipe(settings: Any, recipe: dict[str, Any]) -> Any:
    """``settings`` with every demonstration recipe (a mapping with ``path`` and ``env_id``) replaced by ``recipe``."""
    if isinstance(settings, dict):
        if "path" in settings and "env_id" in settings:
            return dict(recipe)
        return {key: with_recipe(value, recipe) for key, value in settings.items()}
    if isinstance(settings, list):
        return [with_recipe(value, recipe) for value in settings]
    return settings


def base_path(regime: str) -> str:
    """The cloned base of a regime's residual cell, relative to the runs' working directory."""
    return f"models/bc_td3_{ENV_ID}_{regime}.zip"


def variant(root: Path, method: str, regime: str, n_timesteps: int) -> str:
    """The YAML of one cell: the shipped entry with the regime's recipe (and cloned base) and the budget."""
    settings = with_recipe(shipped_settings(METHODS[method][1], ENV_ID), regime_recipe(regime))
    if method in TUNED:
        with_tuned_td3(settings, method)
    settings["n_timesteps"] = n_timesteps
    for wrapper in settings.get("env_wrapper") or []:
        for kwargs in wrapper.values() if isinstance(wrapper, dict) else []:
            if str(kwargs.get("base", "")).endswith(".zip"):
                kwargs["base"] = base_path(regime)
    return write_variant(root / "yaml" / f"{regime}_{method}.yml", ENV_ID, settings)


def with_tuned_td3(settings: dict[str, Any], method: str) -> None:
    """Put DDPGfD's tuned TD3 settings (:data:`TUNED_KEYS`, and its demo ratio where it applies) into a variant's entry."""
    tuned = shipped_settings(TUNED_FROM, ENV_ID)
    for key in TUNED_KEYS:
        settings[key] = tuned[key]
    kwargs = settings.get("replay_buffer_kwargs")
    if method != "rlpd_tuned" and isinstance(kwargs, dict) and isinstance(kwargs.get("demo_ratio"), (int, float)):
        kwargs["demo_ratio"] = tuned["replay_buffer_kwargs"]["demo_ratio"]


def all_cells(root: Path, n_timesteps: int, save_freq: int, n_seeds: int, ten_seeds: list[str]) -> Cells:
    """Every (regime, method) cell of the table and its runs: ``n_seeds`` seeds, 10 for ``ten_seeds`` in R2 and R3."""
    extra = ("--save-freq", str(save_freq))
    cells = {("-", "vanilla"): [Run("td3", ENV_ID, _vanilla(root, n_timesteps), s, n_timesteps, "vanilla", extra)
                                for s in range(1, n_seeds + 1)]}  # fmt: skip
    for regime in sorted(REGIMES):
        for method in METHODS:
            conf = variant(root, method, regime, n_timesteps)
            logs = ("--verbose", "1") if logs_demo_share(method) else ()  # its demo share, from SB3's log
            seeds = range(1, (max(n_seeds, 10) if method in ten_seeds and regime in ("R2", "R3") else n_seeds) + 1)
            cells[(regime, method)] = [
                Run("td3", ENV_ID, conf, s, n_timesteps, f"{regime}-{method}", (*extra, *logs)) for s in seeds
            ]
    return cells


def _vanilla(root: Path, n_timesteps: int) -> str:
    settings = shipped_settings("td3.yml", ENV_ID)
    settings["n_timesteps"] = n_timesteps
    return write_variant(root / "yaml" / "vanilla.yml", ENV_ID, settings)
