"""Where an IBRL run's success comes from: its two proposals (the RL actor, the frozen IL policy) on their own.

:class:`sb3_demos.IBRLTD3Policy` acts with whichever of its RL actor's and its IL policy's actions the
critics value more. A benchmark that shows only IBRL's success cannot tell a learned RL actor from
an IL policy the critics happen to pick; :func:`proposal_curves` measures each proposal alone at
every checkpoint and how often the IL proposal won.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from bc_quality import batched_success
from zoo_runs import Run


class Proposal:
    """One of an IBRL policy's two proposals on its own, behind ``predict``: its RL actor (``"rl"``) or its IL policy."""

    def __init__(self, policy: Any, which: str) -> None:
        if which not in ("rl", "il"):
            raise ValueError(f"which must be 'rl' or 'il', got {which!r}")
        self.policy, self.which = policy, which

    def predict(self, observation: np.ndarray, deterministic: bool = True) -> tuple[np.ndarray, None]:
        """Deterministic actions of the proposal for a batch of observations (as the policy gets them)."""
        import torch as th

        with th.no_grad():
            obs = th.as_tensor(observation, dtype=th.float32, device=self.policy.device)
            actions = self.policy.actor(obs) if self.which == "rl" else self.policy.il_actions(obs)
        return self.policy.unscale_action(np.clip(actions.cpu().numpy(), -1.0, 1.0)), None


def acting_success(model: Any, envs: list[Any], n_episodes: int, first_seed: int) -> tuple[float, float]:
    """An IBRL (or gated-residual) model's success and the share of its acting choices the IL proposal won.

    :param model: a model whose policy keeps IBRL's tally (``ibrl_counts``), reset here
    :param envs: envs of the run's id, stepped together (:func:`bc_quality.batched_success`)
    :param n_episodes: how many episodes
    :param first_seed: reset seed of the first episode
    :return: the fraction of successful episodes, and the IL proposal's share of the choices in them
    """
    model.policy.ibrl_counts["act"] = [0, 0]
    success = batched_success(model, envs, n_episodes, first_seed)
    won, total = model.policy.ibrl_counts["act"]
    return success, won / max(total, 1)


def proposal_curves(
    run: Run, root: Path, envs: list[Any], save_freq: int, curve: tuple[int, int], final: tuple[int, int]
) -> dict[str, Any]:
    """Each checkpoint's RL actor alone and the IL proposal's share of the acting choices; both proposals at the end.

    :param run: a finished IBRL run (TD3 with ``sb3_demos.IBRLTD3Policy``, ``--save-freq save_freq``)
    :param root: the benchmark's results folder
    :param envs: envs of the run's id, stepped together
    :param curve: ``(n_episodes, first_reset_seed)`` of each checkpoint's evaluation
    :param final: ``(n_episodes, first_reset_seed)`` of the final model's
    :return: ``rl_only`` and ``il_share`` (the fraction of acting choices the IL proposal won in the IBRL
        evaluation), one per checkpoint, then ``final_rl_only`` and ``il_only`` (the frozen IL policy alone)
    """
    from stable_baselines3 import TD3

    folder = run.run_dir(root)
    rl_only, il_share = [], []
    for step in range(save_freq, run.n_timesteps + 1, save_freq):
        model = TD3.load(folder / f"rl_model_{step}_steps.zip", device="cpu")
        policy: Any = model.policy
        rl_only.append(batched_success(Proposal(policy, "rl"), envs, *curve))
        il_share.append(acting_success(model, envs, *curve)[1])
    last: Any = TD3.load(run.model_path(root), device="cpu").policy
    return {
        "rl_only": rl_only,
        "il_share": il_share,
        "final_rl_only": batched_success(Proposal(last, "rl"), envs, *final),
        "il_only": batched_success(Proposal(last, "il"), envs, *final),
    }
