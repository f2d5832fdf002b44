"""The base of the scripted experts: SB3's ``predict`` protocol around a stateless ``act``."""

from __future__ import annotations

from typing import Any

import numpy as np


class ScriptedExpert:
    """A deterministic expert without recurrent state: :meth:`predict` answers with :meth:`act`.

    Subclasses implement :meth:`act` on one observation or a batch (the Fetch experts of
    :mod:`sb3_demos_envs.fetch_experts`, Meta-World's policies in :mod:`sb3_demos_envs.metaworld_experts`).
    """

    def act(self, observation: Any) -> np.ndarray:
        """The expert's action(s) for an observation, with or without a batch axis.

        :param observation: the env's observation (an array or a dict of arrays)
        :return: the action(s), float32, with the batch axis of ``observation``
        """
        raise NotImplementedError

    def predict(
        self,
        observation: Any,
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """The expert's action for one observation or a batch.

        :param observation: an observation, with or without a batch axis
        :param state: unused (no recurrent state)
        :param episode_start: unused
        :param deterministic: unused (the expert is deterministic)
        :return: the action(s) and ``None``
        """
        return self.act(observation), None
