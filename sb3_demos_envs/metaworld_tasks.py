"""Meta-World's 50 manipulation tasks as single-task Gymnasium envs that SB3 and rl_zoo3 train on.

Importing this module does not import Meta-World: :class:`MetaWorldTaskEnv` imports it when an
env is made (``pip install "sb3-demos[metaworld]"``).
"""

from __future__ import annotations

import difflib
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

#: Meta-World 3's task names (``metaworld.env_dict.ALL_V3_ENVIRONMENTS``), in its order.
METAWORLD_TASKS: tuple[str, ...] = (
    "assembly-v3", "basketball-v3", "bin-picking-v3", "box-close-v3", "button-press-topdown-v3",
    "button-press-topdown-wall-v3", "button-press-v3", "button-press-wall-v3", "coffee-button-v3",
    "coffee-pull-v3", "coffee-push-v3", "dial-turn-v3", "disassemble-v3", "door-close-v3", "door-lock-v3",
    "door-open-v3", "door-unlock-v3", "hand-insert-v3", "drawer-close-v3", "drawer-open-v3", "faucet-open-v3",
    "faucet-close-v3", "hammer-v3", "handle-press-side-v3", "handle-press-v3", "handle-pull-side-v3",
    "handle-pull-v3", "lever-pull-v3", "pick-place-wall-v3", "pick-out-of-hole-v3", "pick-place-v3",
    "plate-slide-v3", "plate-slide-side-v3", "plate-slide-back-v3", "plate-slide-back-side-v3",
    "peg-insert-side-v3", "peg-unplug-side-v3", "soccer-v3", "stick-push-v3", "stick-pull-v3", "push-v3",
    "push-wall-v3", "push-back-v3", "reach-v3", "reach-wall-v3", "shelf-place-v3", "sweep-into-v3", "sweep-v3",
    "window-open-v3", "window-close-v3",
)  # fmt: skip

#: The registered id of a task: ``MetaWorld-<task>`` (``MetaWorld-assembly-v3``).
ID_PREFIX = "MetaWorld-"

#: IBRL's episode length (Hu et al., 2024: 100 steps of 2 simulator steps each).
MAX_EPISODE_STEPS = 100

REWARD_TYPES = ("sparse", "dense")


def check_task(task: object) -> str:
    """``task`` if it is one of :data:`METAWORLD_TASKS`; else a ValueError with the closest names."""
    if task in METAWORLD_TASKS:
        return str(task)
    close = difflib.get_close_matches(str(task), METAWORLD_TASKS, n=3)
    hint = f"did you mean {' or '.join(map(repr, close))}?" if close else "e.g. 'box-close-v3'"
    raise ValueError(
        f"unknown Meta-World task {task!r}: use one of the {len(METAWORLD_TASKS)} tasks of METAWORLD_TASKS, {hint}"
    )


def task_of(env_id: str) -> str:
    """The Meta-World task of a registered id (with or without a ``module:`` prefix).

    :param env_id: ``MetaWorld-<task>``, e.g. ``MetaWorld-box-close-v3``
    :return: the task name, e.g. ``box-close-v3``
    """
    name = env_id.rsplit(":", 1)[-1]
    if not name.startswith(ID_PREFIX):
        raise ValueError(f"{env_id!r} is not a Meta-World id: those are {ID_PREFIX}<task>, e.g. {ID_PREFIX}box-close-v3")
    return check_task(name.removeprefix(ID_PREFIX))


def import_metaworld() -> Any:
    """Meta-World's env classes, or an ImportError that says which extra installs it."""
    try:
        from metaworld.env_dict import ALL_V3_ENVIRONMENTS
    except ImportError as error:
        raise ImportError('the Meta-World envs need metaworld: pip install "sb3-demos[metaworld]"') from error
    return ALL_V3_ENVIRONMENTS


class MetaWorldTaskEnv(gym.Env[np.ndarray, np.ndarray]):
    """
    ## Description
    One Meta-World task (Yu et al., 2019; Meta-World 3) with a new object and goal placement at
    every reset, set up the way IBRL (Hu et al., 2024) trains on it and so that SB3 and rl_zoo3
    take it as it is: the goal position is observed, every reset draws the placement from the
    env's seeded generator (`reset(seed=)` seeds it, which Meta-World ignores), success is
    reported as `is_success`, and SB3's `check_env` passes (Meta-World's envs define
    `compute_reward`, which makes SB3 take them for goal envs). Registered as
    `MetaWorld-<task>` for the 50 tasks of :data:`METAWORLD_TASKS`.

    Goals of training and evaluation are kept apart by their seeds: a placement is a continuous
    draw from the task's range, so episodes whose reset seeds differ see different placements.
    rl_zoo3 seeds its evaluation env with the training seed (its first evaluation episodes see the
    training env's first placements): held-out figures come from envs reset with other seeds
    (``benchmarks/metaworld_demos.py`` uses 20 000 and up).

    ## Action Space
    `Box(-1, 1, (4,), float32)`: the end effector's displacement (x, y, z; 1 = 1 cm per simulator
    step) and the gripper's effort. Out-of-range actions are clipped to [-1, 1] (by design:
    Meta-World's scripted policies return larger values); NaN or infinite actions are an error.

    ## Observation Space
    `Box(39,)` float32: hand position (3), gripper opening (1), object positions and quaternions
    (14), the same 18 values one simulator step earlier, and the goal position (3). The bounds
    are Meta-World's (hand and goal ranges, objects unbounded); Meta-World clips its step
    observations to them, and the reset observation is clipped the same way.

    ## Rewards
    - `"sparse"` (default, IBRL's): 1 on the step that succeeds, else 0.
    - `"dense"`: Meta-World's shaped reward (its v2 reward function, 0 to 10 per simulator step),
      summed over the `action_repeat` simulator steps.

    ## Starting State
    The arm at Meta-World's start pose; object and goal positions drawn uniformly from the
    task's range by the env's generator.

    ## Episode End
    Termination on success (`terminate_on_success=True`, IBRL's `end_on_success`); truncation
    after 100 steps for the registered ids (the class itself sets no limit).

    ## Arguments
    | Argument | Default | Description |
    |----------|---------|-------------|
    | `task` | | a task of :data:`METAWORLD_TASKS`, e.g. `"box-close-v3"` |
    | `reward_type` | `"sparse"` | `"sparse"` or `"dense"` |
    | `action_repeat` | `2` | simulator steps per env step (IBRL's 2) |
    | `terminate_on_success` | `True` | end the episode on the step that succeeds |
    | `render_mode` | `None` | `None` or `"rgb_array"` |
    | `camera_name` | `"corner2"` | Meta-World camera for `render` (IBRL's) |
    | `width`, `height` | `480` | size of the rendered image |

    ## Version History
    * v3: Meta-World 3's tasks (mujoco 3.3.0).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 40}  # noqa: RUF012 (as gym.Env)

    def __init__(
        self,
        task: str,
        reward_type: str = "sparse",
        action_repeat: int = 2,
        terminate_on_success: bool = True,
        render_mode: str | None = None,
        camera_name: str = "corner2",
        width: int = 480,
        height: int = 480,
    ) -> None:
        check_task(task)
        if reward_type not in REWARD_TYPES:
            raise ValueError(f"`reward_type` must be one of {REWARD_TYPES}, got {reward_type!r}")
        if isinstance(action_repeat, bool) or not isinstance(action_repeat, int) or action_repeat < 1:
            raise ValueError(f"`action_repeat` must be an integer >= 1, got {action_repeat!r}")
        if not isinstance(terminate_on_success, bool):
            raise TypeError(f"`terminate_on_success` must be a bool, got {type(terminate_on_success).__name__}")
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"`render_mode` must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        self.task = task
        self.reward_type = reward_type
        self.action_repeat = action_repeat
        self.terminate_on_success = terminate_on_success
        self.render_mode = render_mode
        sim = import_metaworld()[task](render_mode=render_mode, camera_name=camera_name, width=width, height=height)
        # Meta-World's goal-observable set-up without its frozen placement: observe the goal,
        # draw a new placement at every reset from the env's own (seedable) generator
        sim._partially_observable = False
        del sim.sawyer_observation_space  # a cached property: recomputed with the goal's bounds
        sim._set_task_called = True
        sim._freeze_rand_vec = False
        sim.seeded_rand_vec = True
        sim.max_path_length = np.iinfo(np.int64).max  # the TimeLimit of the registered id truncates
        self._sim = sim
        bounds = sim.sawyer_observation_space
        self._low, self._high = bounds.low, bounds.high
        self.observation_space = spaces.Box(bounds.low.astype(np.float32), bounds.high.astype(np.float32), dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (4,), np.float32)

    def _observation(self, observation: np.ndarray) -> np.ndarray:
        return np.clip(observation, self._low, self._high).astype(np.float32)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        if seed is not None:
            self._sim.seed(seed)
        observation, _ = self._sim.reset()
        return self._observation(observation), {"is_success": False}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        action = np.asarray(action, dtype=np.float32)
        if action.shape != (4,):
            raise ValueError(f"a Meta-World action has shape (4,), got {action.shape}")
        if not np.all(np.isfinite(action)):
            raise ValueError(f"the action has non-finite values: {action}")
        action = np.clip(action, -1.0, 1.0)
        dense = 0.0
        info: dict[str, Any] = {}
        for _ in range(self.action_repeat):
            observation, reward, _, _, info = self._sim.step(action)
            dense += float(reward)
            if info["success"]:
                break
        success = bool(info["success"])
        reward = dense if self.reward_type == "dense" else float(success)
        info = {**info, "is_success": success}
        return self._observation(observation), reward, success and self.terminate_on_success, False, info

    def render(self) -> np.ndarray | None:  # type: ignore[override]
        return self._sim.render() if self.render_mode is not None else None

    def close(self) -> None:
        self._sim.close()
