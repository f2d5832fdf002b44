"""Gymnasium Reacher environments with penalty zones, simulated with pymunk, and an IK expert.

Importing the package registers the environment ids listed in :data:`ENV_IDS` (so
``--gym-packages sb3_demos_envs`` makes them available to ``rl_zoo3``):

>>> import gymnasium as gym
>>> import sb3_demos_envs
>>> env = gym.make("ReacherPenaltySparse-v0")
>>> obs, info = env.reset(seed=0)
>>> obs.shape, round(info["distance"], 1)
((16,), 733.9)
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

from sb3_demos_envs.expert import IKExpert
from sb3_demos_envs.fetch_experts import FetchPickAndPlaceExpert, FetchPushExpert, FetchReachExpert, make_fetch_expert
from sb3_demos_envs.layout import ArenaLayout
from sb3_demos_envs.metaworld_tasks import METAWORLD_TASKS
from sb3_demos_envs.metaworld_tasks import MAX_EPISODE_STEPS as METAWORLD_EPISODE_STEPS
from sb3_demos_envs.reacher_penalty import ReacherPenaltyEnv
from sb3_demos_envs.reacher_penalty_goal import ReacherPenaltyGoalEnv
from sb3_demos_envs.reacher_penalty_pixels import ReacherPenaltyPixelsEnv

__version__ = "0.1.0"

#: The report's episode length.
MAX_EPISODE_STEPS = 21

_ENTRY = "sb3_demos_envs.reacher_penalty:ReacherPenaltyEnv"
_GOAL_ENTRY = "sb3_demos_envs.reacher_penalty_goal:ReacherPenaltyGoalEnv"
_PIXELS_ENTRY = "sb3_demos_envs.reacher_penalty_pixels:ReacherPenaltyPixelsEnv"

_SPECS: dict[str, tuple[str, dict[str, object]]] = {
    "ReacherPenalty-v0": (_ENTRY, {"reward_type": "dense"}),
    "ReacherPenaltySparse-v0": (_ENTRY, {"reward_type": "sparse"}),
    "ReacherPenaltyRandom-v0": (_ENTRY, {"reward_type": "dense", "target": None}),
    "ReacherPenaltyRandomSparse-v0": (_ENTRY, {"reward_type": "sparse", "target": None}),
    "ReacherPenaltyGoal-v0": (_GOAL_ENTRY, {"reward_type": "sparse", "target": None}),
    "ReacherPenaltyPixels-v0": (_PIXELS_ENTRY, {"reward_type": "sparse"}),
    "ReacherPenaltyRandomPixels-v0": (_PIXELS_ENTRY, {"reward_type": "sparse", "target": None}),
}

#: Every registered environment id.
ENV_IDS: tuple[str, ...] = tuple(_SPECS)

for _env_id, (_entry_point, _kwargs) in _SPECS.items():
    if _env_id not in registry:
        register(id=_env_id, entry_point=_entry_point, max_episode_steps=MAX_EPISODE_STEPS, kwargs=_kwargs)

#: The Meta-World ids, one per task (``MetaWorld-assembly-v3``, ...; ``pip install "sb3-demos[metaworld]"``,
#: imported only when one is made).
METAWORLD_ENV_IDS: tuple[str, ...] = tuple(f"MetaWorld-{task}" for task in METAWORLD_TASKS)
for _env_id, _task in zip(METAWORLD_ENV_IDS, METAWORLD_TASKS, strict=True):
    if _env_id not in registry:
        register(
            id=_env_id,
            entry_point="sb3_demos_envs.metaworld_tasks:MetaWorldTaskEnv",
            max_episode_steps=METAWORLD_EPISODE_STEPS,
            kwargs={"task": _task},
        )

__all__ = [
    "ENV_IDS",
    "MAX_EPISODE_STEPS",
    "METAWORLD_ENV_IDS",
    "ArenaLayout",
    "FetchPickAndPlaceExpert",
    "FetchPushExpert",
    "FetchReachExpert",
    "IKExpert",
    "ReacherPenaltyEnv",
    "ReacherPenaltyGoalEnv",
    "ReacherPenaltyPixelsEnv",
    "make_fetch_expert",
]
