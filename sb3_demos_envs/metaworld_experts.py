"""Meta-World's own scripted policies (``metaworld.policies``) behind SB3's ``predict`` protocol.

Code nobody in this project wrote: each task's policy reads the 39-dim observation (hand, objects,
goal) and returns an action, which is clipped to the action space here (the policies return
values beyond [-1, 1]). ``--expert metaworld`` picks the policy of the env's id.
"""

from __future__ import annotations

import warnings

import numpy as np

from sb3_demos_envs.metaworld_tasks import check_task, task_of
from sb3_demos_envs.scripted_expert import ScriptedExpert


class MetaWorldExpert(ScriptedExpert):
    """The scripted policy of one Meta-World task, on one observation or a batch.

    :param task: a task of :data:`sb3_demos_envs.metaworld_tasks.METAWORLD_TASKS`, e.g. ``"box-close-v3"``
    """

    def __init__(self, task: str) -> None:
        check_task(task)
        try:
            from metaworld.policies import ENV_POLICY_MAP
        except ImportError as error:
            raise ImportError('the Meta-World experts need metaworld: pip install "sb3-demos[metaworld]"') from error
        self.task = task
        self.policy = ENV_POLICY_MAP[task]()  # type: ignore[abstract]  # a concrete subclass

    def act(self, observation: np.ndarray) -> np.ndarray:
        """The policy's action(s) for a ``(39,)`` observation or a ``(n, 39)`` batch.

        :param observation: Meta-World observation(s)
        :return: action(s) in [-1, 1], float32, with the batch axis of ``observation``
        """
        observation = np.asarray(observation, dtype=np.float64)
        if observation.shape[-1:] != (39,) or observation.ndim not in (1, 2):
            raise ValueError(f"a Meta-World observation has shape (39,) or (n, 39), got {observation.shape}")
        rows = observation.reshape(-1, 39)
        with warnings.catch_warnings():
            # Meta-World warns on every call whose action exceeds [-1, 1]; they are clipped below
            warnings.filterwarnings("ignore", message="Constant", category=UserWarning)
            actions = np.stack([self.policy.get_action(row) for row in rows]).astype(np.float32)
        actions = np.clip(actions, -1.0, 1.0)
        return actions.reshape((*observation.shape[:-1], 4))


def make_metaworld_expert(env_id: str) -> MetaWorldExpert:
    """The scripted policy of a ``MetaWorld-<task>`` id.

    :param env_id: e.g. ``MetaWorld-box-close-v3``
    :return: the expert
    """
    return MetaWorldExpert(task_of(env_id))
