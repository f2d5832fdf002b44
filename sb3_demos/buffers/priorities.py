"""Prioritised replay with a demonstration bonus (Vecerik et al., 2017, DDPGfD) for ``DemoReplayBuffer``.

Every stored transition ``i`` has a priority ``p_i = |delta_i| + eps`` (``+ eps_demo`` for
demonstrations) and is drawn with probability ``p_i ** alpha / sum_k p_k ** alpha``. A new
online transition enters at the **maximum priority**: the largest ``|delta| + eps`` measured so
far on any transition, online or demonstration, *without* the demonstration bonus (1 + eps
before the first measurement), so it is replayed at least once soon and never ranks above the
transitions it is measured against because of a bonus it does not have. The demonstrations start
at 1 + eps + eps_demo. ``delta_i`` is the TD error of the transition under the model's current
networks, computed for the previous batch when the next one is drawn (one extra forward pass per
gradient step, after that batch's update, where PER computes it during the update): SB3's
``train`` exposes no TD errors, and this keeps it unchanged. An online row that ``add()``
overwrote after the batch was drawn (the ``train_freq`` new transitions once the FIFO is full)
keeps its new maximum priority: the TD error measured was the replaced transition's.

TD error: ``r + discount * (1 - done) * min_i Q'_i(s', pi'(s')) - Q_1(s, a)`` with the target
actor (TD3/DDPG; SAC: its deterministic action, without the entropy term) and no target-policy
smoothing noise. TQC (sb3-contrib): the mean of the target quantiles TQC keeps (all critics'
quantiles of ``s'`` sorted, the top ``top_quantiles_to_drop_per_net * n_critics`` dropped) against
the mean of all current quantiles of ``(s, a)``. DQN (and with it DQfD):
``r + discount * (1 - done) * max_a' Q_target(s', a') - Q(s, a)``, the target of SB3's own
``DQN.train``; QR-DQN: the same with the quantiles' means. Other algorithms are refused by
:func:`check_priority_model`.

No importance-sampling weights: SB3's critic losses take none, and applying them would mean
copying ``TD3.train``. In expectation, weights ``(N P(i)) ** -beta`` are the same as sampling with
the exponent ``alpha * (1 - beta)`` instead of ``alpha``, so lower ``alpha`` to correct more.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch as th
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.type_aliases import ReplayBufferSamples

from sb3_demos.arguments import check_number
from sb3_demos.methods.actor_critic import deterministic_actions, discrete_q_values


def check_priority_settings(alpha: Any, eps: Any, eps_demo: Any) -> None:
    """``ValueError`` naming the first invalid setting.

    :param alpha: priority exponent, >= 0
    :param eps: priority floor, > 0
    :param eps_demo: demonstration bonus, >= 0
    """
    check_number("priority_alpha", alpha)
    check_number("priority_eps", eps, strict=True)
    check_number("priority_eps_demo", eps_demo)


def check_priority_model(model: BaseAlgorithm) -> None:
    """``TypeError`` unless :func:`td_errors` knows the model's critics (DDPG, TD3, SAC, TQC) or Q-network (DQN).

    :param model: the model that will set the priorities
    """
    policy = getattr(model, "policy", None)
    if (hasattr(policy, "q_net") and hasattr(policy, "q_net_target")) or hasattr(policy, "quantile_net"):
        return
    if not (hasattr(policy, "critic") and hasattr(policy, "critic_target") and hasattr(policy, "actor")):
        raise TypeError(
            f"prioritized replay computes TD errors with an actor and critics (DDPG, TD3, SAC, TQC) or a Q-network (DQN); "
            f"{type(model).__name__} has none"
        )


def td_errors(model: BaseAlgorithm, samples: ReplayBufferSamples) -> np.ndarray:
    """``|delta|`` of a batch under the model's current networks (see the module docstring).

    :param model: DDPG, TD3, SAC, TQC or DQN
    :param samples: a batch as the buffer returned it
    :return: one float64 per transition
    """
    policy: Any = model.policy
    discounts = samples.discounts if samples.discounts is not None else getattr(model, "gamma", 0.99)
    with th.no_grad():
        if hasattr(policy, "q_net") or hasattr(policy, "quantile_net"):  # DQN; QR-DQN by its quantiles' mean
            next_q = discrete_q_values(model, samples.next_observations, target=True).max(dim=1, keepdim=True).values
            current = th.gather(discrete_q_values(model, samples.observations), 1, samples.actions.long())
            target = samples.rewards + (1 - samples.dones) * discounts * next_q
            return (target - current).abs().squeeze(1).double().cpu().numpy()
        if hasattr(policy, "actor_target"):
            next_actions = policy.actor_target(samples.next_observations)
        else:
            next_actions = deterministic_actions(model, samples.next_observations)
        next_values = policy.critic_target(samples.next_observations, next_actions)
        current_values = policy.critic(samples.observations, samples.actions)
        if isinstance(next_values, th.Tensor):  # TQC: (batch, n_critics, n_quantiles)
            n_critics, n_quantiles = next_values.shape[1:]
            n_kept = n_critics * n_quantiles - int(getattr(model, "top_quantiles_to_drop_per_net", 0)) * n_critics
            next_q = th.sort(next_values.reshape(len(next_values), -1), dim=1).values[:, :n_kept].mean(dim=1, keepdim=True)
            current = current_values.mean(dim=(1, 2)).unsqueeze(1)
        else:
            next_q = th.cat(next_values, dim=1).min(dim=1, keepdim=True).values
            current = current_values[0]
        target = samples.rewards + (1 - samples.dones) * discounts * next_q
    return (target - current).abs().squeeze(1).double().cpu().numpy()


class Priorities:
    """Priorities of the online rows (per row and env column) and of the demonstrations, and sampling by them.

    :param buffer_size: rows of the online part
    :param n_envs: env columns
    :param n_demos: demonstration transitions
    :param alpha: priority exponent
    :param eps: priority floor
    :param eps_demo: demonstration bonus
    """

    def __init__(self, buffer_size: int, n_envs: int, n_demos: int, alpha: float, eps: float, eps_demo: float) -> None:
        self.alpha, self.eps, self.eps_demo = float(alpha), float(eps), float(eps_demo)
        self.online = np.zeros((buffer_size, n_envs))
        self.demo = np.full(n_demos, 1.0 + eps + eps_demo)
        self.max_priority = 1.0 + eps  # the largest |delta| + eps measured, without the demonstration bonus
        self.writes = np.zeros(buffer_size, dtype=np.int64)  # how often each online row was written

    def __setstate__(self, state: dict[str, Any]) -> None:
        state.setdefault("writes", np.zeros(len(state["online"]), dtype=np.int64))  # a buffer pickled by 0.1.0
        self.__dict__.update(state)

    def added(self, row: int) -> None:
        """A new online row (all its env columns) enters at :attr:`max_priority`.

        :param row: the row SB3 just wrote
        """
        self.online[row] = self.max_priority
        self.writes[row] += 1

    def update(
        self,
        rows: np.ndarray,
        cols: np.ndarray,
        n_online: int,
        errors: np.ndarray,
        buffer_size: int,
        writes: np.ndarray | None = None,
    ) -> None:
        """Set ``|delta| + eps`` (``+ eps_demo``) on the sampled transitions.

        :param rows: storage rows of the batch (demonstrations at ``buffer_size + j``)
        :param cols: env columns of the online rows
        :param n_online: how many of the batch's first rows are online
        :param errors: ``|delta|`` per transition
        :param buffer_size: rows of the online part
        :param writes: :attr:`writes` of the online rows when the batch was drawn; a row written
            since holds another transition and keeps its priority
        """
        priorities = errors + self.eps
        online_rows, online_cols, online_priorities = rows[:n_online], cols[:n_online], priorities[:n_online]
        if writes is not None:
            unchanged = self.writes[online_rows] == writes
            online_rows, online_cols = online_rows[unchanged], online_cols[unchanged]
            online_priorities = online_priorities[unchanged]
        self.online[online_rows, online_cols] = online_priorities
        self.demo[rows[n_online:] - buffer_size] = priorities[n_online:] + self.eps_demo
        measured = max(float(online_priorities.max(initial=0.0)), float(priorities[n_online:].max(initial=0.0)))
        self.max_priority = max(self.max_priority, measured)

    def sample(
        self, batch_size: int, online_size: int, n_demo: int | None, rng: np.random.Generator | None = None
    ) -> tuple[np.ndarray, np.ndarray, int]:
        """Draw a batch: online first, then demonstrations.

        :param batch_size: transitions in the batch
        :param online_size: filled online rows
        :param n_demo: a fixed number of demonstrations (drawn by priority within each part), or
            ``None``: one draw over both parts, the demonstration share set by the priorities
        :param rng: a generator (``None``: NumPy's global one, which SB3 seeds)
        :return: storage rows (demonstrations as ``j``, to be offset by the caller), env columns
            (online rows only; 0 for demonstrations) and the number of online transitions
        """
        uniform = rng.random if rng is not None else np.random.random

        def draw(n: int, weights: np.ndarray) -> np.ndarray:
            picks = np.searchsorted(np.cumsum(weights), uniform(n) * weights.sum(), side="right")
            return np.minimum(picks, len(weights) - 1)

        online = self.online[:online_size].ravel() ** self.alpha
        demo = self.demo**self.alpha
        if n_demo is None:
            picks = draw(batch_size, np.concatenate([online, demo]))
            picks.sort()  # online picks (the smaller flat indices) first
            n_online = int((picks < len(online)).sum())
            online_picks, demo_picks = picks[:n_online], picks[n_online:] - len(online)
        else:
            n_online = batch_size - n_demo
            online_picks = draw(n_online, online) if n_online else np.zeros(0, dtype=np.int64)
            demo_picks = draw(n_demo, demo) if n_demo else np.zeros(0, dtype=np.int64)
        n_envs = self.online.shape[1]
        rows = np.concatenate([online_picks // n_envs, demo_picks]).astype(np.int64)
        cols = np.concatenate([online_picks % n_envs, np.zeros(len(demo_picks), dtype=np.int64)]).astype(np.int64)
        return rows, cols, n_online
