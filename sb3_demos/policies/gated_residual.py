"""A residual whose critic decides, per state, whether to apply it: IBRL's selection with the base as the IL proposal.

A residual policy (:class:`~sb3_demos.ResidualTD3Policy` behind
:class:`~sb3_demos.ResidualActionWrapper`) acts ``base(s) + scale * pi(s)`` from the first
step. While its critic is still wrong, the actor's updates can move ``pi`` to corrections that
cost the base much of its success (measured on Meta-World, docs/benchmarks.md). Here acting and
the TD target take, per state, the proposal the critics value more among the residual ``pi(s)``
and *no correction* (the zero action, the base alone), as IBRL does with its IL policy
(:mod:`sb3_demos.policies.ibrl`):

* acting: ``a = argmax_{a in {pi(s), 0}} min_i Q_i(s, a)`` (also when evaluating); SB3 then adds
  its exploration noise to the chosen action;
* target: ``a' = argmax_{a in {pi'(s'), 0}} min_i Q'_i(s', a)``; SB3 then adds its
  target-policy smoothing noise.

So the base acts wherever the critics do not value the residual's correction above it, and the
critics learn the value of the base as the fallback. Everything else is
:class:`~sb3_demos.IBRLTD3Policy`'s (the options ``act_with_target_critics``,
``act_margin``, ``target_proposal_noise``, RLPD-style critics) with the actor's output layer starting at zero, as
:class:`~sb3_demos.ResidualTD3Policy`'s: the first policy is the base exactly. It needs no
:class:`~sb3_demos.IBRLCallback` (the "IL policy" is the zero action, there is nothing to clone).

In a YAML: ``policy: "sb3_demos.GatedResidualTD3Policy"`` with ``sb3_demos.ResidualActionWrapper``
as the ``env_wrapper`` (see ``hyperparams/td3_metaworld_gated_residual.yml``).
"""

from __future__ import annotations

from typing import Any

import torch as th
from stable_baselines3.common.preprocessing import get_action_dim

from sb3_demos.policies.ibrl import IBRLTD3Policy
from sb3_demos.policies.residual import _zero_last_linear


class GatedResidualTD3Policy(IBRLTD3Policy):
    """TD3/DDPG residual policy whose critics choose per state between its correction and none (see the module docstring).

    :param critic_layer_norm: LayerNorm after every hidden layer of the Q-networks
    :param n_target_critics: size of the random subset of target critics the TD target (and its
        selection) takes the minimum over; ``None``: all of them, TD3's rule
    :param act_with_target_critics: acting (and evaluating) selects with the target critics;
        ``False``: with the online critics
    :param act_margin: acting applies the correction only where the critics value it at least this
        much above none; 0: the plain comparison
    :param target_proposal_noise: std of the smoothing noise added to the target actor's proposal
        before the TD target's selection; 0: none (TD3's smoothing noise after it)
    :param target_proposal_noise_clip: that noise is clipped to ``[-clip, clip]``
    :param actor_dropout: dropout probability after every hidden layer of the actor; 0: none
    :param args: ``TD3Policy``'s arguments (``net_arch``, ``n_critics``, ...)
    :param kwargs: ``TD3Policy``'s keyword arguments
    """

    def _build(self, lr_schedule: Any) -> None:
        super()._build(lr_schedule)
        _zero_last_linear(self.actor.mu)
        self.actor_target.load_state_dict(self.actor.state_dict())
        _zero_last_linear(self.il_actor.mu)  # the "IL policy": tanh(0) = 0, no correction, for every state
        self.il_ready.fill_(True)

    def il_actions(self, obs: th.Tensor) -> th.Tensor:
        """No correction (the base alone): zero actions, one per state.

        :param obs: observations as the actor sees them
        :return: zeros of shape ``(n_states, action_dim)``
        """
        return th.zeros((obs.shape[0], get_action_dim(self.action_space)), dtype=obs.dtype, device=obs.device)

    def set_il_actor(self, state_dict: dict[str, th.Tensor]) -> None:
        """Not available: the proposal beside the residual is always the zero action.

        :param state_dict: unused
        """
        raise TypeError("GatedResidualTD3Policy's second proposal is the zero correction; it takes no IL policy")
