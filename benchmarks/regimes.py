"""The three demonstration regimes of "Random targets: beyond DDPGfD", shared by its two runners.

``beyond_ddpgfd.py`` (the SB3 methods) and ``d3rlpy_peer.py`` (the peer library) read the very same
demonstration files from here, so neither imports the other's runner for them.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

ENV_ID = "ReacherPenaltyRandomSparse-v0"
ROOT = Path(__file__).resolve().parent / "results" / "beyond_ddpgfd"
REGIMES: dict[str, dict[str, Any]] = {
    "R1": {"n_episodes": 1000},
    "R2": {"n_episodes": 50},
    "R3": {"n_episodes": 1000, "expert_kwargs": {"max_cartesian_step": 20}},
}


def regime_recipe(regime: str) -> dict[str, Any]:
    """The demonstration recipe of a regime (noise 0.1, collection seed 0, the IK expert)."""
    settings = REGIMES[regime]
    recipe = {"path": f"demos/{ENV_ID}_{regime}.npz", "env_id": ENV_ID, "expert": "ik", "noise_std": 0.1, "seed": 0}
    return {**recipe, **settings}


def regime_demos(root: Path, regime: str) -> Any:
    """The regime's demonstrations under ``root`` (collected on first use), the file every run of it reads."""
    from sb3_demos.data.recipes import DemoRecipe

    recipe = regime_recipe(regime)
    return DemoRecipe.from_spec({**recipe, "path": str(root / recipe["path"])}).load_or_collect(progress_bar=False)
