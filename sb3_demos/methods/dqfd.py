"""DQfD (Hester et al., 2018) for SB3's DQN and sb3-contrib's QR-DQN: the large-margin loss, n-step returns, L2, pre-training.

SB3's ``DQN.train`` (QR-DQN's ``train``) is left unchanged: it computes the one-step Huber TD loss on a batch of a
:class:`~sb3_demos.DemoReplayBuffer` (demonstrations in every batch, at a fixed ratio or by
priority with a demonstration bonus, :mod:`sb3_demos.buffers.priorities`), backpropagates it and
clips the gradient to ``max_grad_norm``. :class:`DQfDCallback` registers a step pre-hook on the
Q-network's optimiser that adds, on the very same transitions (the buffer records the rows it
drew), the gradient of DQfD's other terms::

    lambda_n_step * J_n(Q) + lambda_margin * J_E(Q) + l2_coef * ||theta||^2

* ``J_n``: the Huber loss of ``Q(s, a)`` against the n-step return
  ``r_t + ... + gamma^(n-1) r_(t+n-1) + gamma^n max_a' Q_target(s_(t+n), a')`` (the window stops at
  an episode's end; a time-limit end bootstraps), on online and demonstration transitions;
* ``J_E``: the large-margin supervised loss ``max_a [Q(s, a) + l(a_E, a)] - Q(s, a_E)``, with
  ``l(a_E, a) = margin`` for ``a != a_E`` and 0 for ``a_E``, averaged over the batch's
  demonstration transitions (0 when the batch has none);
* the L2 penalty on the Q-network's weights and biases.

QR-DQN (sb3-contrib): ``Q(s, a)`` is the mean of the quantiles (the margin loss and the greedy
action), and the n-step loss is QR-DQN's own quantile Huber loss against the n-step target
quantiles ``R_n + gamma^n * Z_target(s_(t+n), a*)``, ``a*`` the target network's greedy action,
as QR-DQN's one-step target is built.

The gradient of the sum (the clipped TD gradient plus these) is then clipped to ``max_grad_norm``
again, so no step is longer than DQN allows; DQfD's own loss clips nothing. Pre-training runs
``pretrain_steps`` gradient steps of the whole loss (one-step TD, n-step, margin, L2) on batches
of demonstrations alone when the model has never been trained (``_n_updates == 0`` and
``num_timesteps == 0``: a continued run, ``rl_zoo3.train -i`` or ``learn(reset_num_timesteps=False)``,
is not pre-trained again), the target network updated every ``target_update_interval`` of them.
"""

from __future__ import annotations

from typing import Any, cast

import numpy as np
import torch as th
import torch.nn.functional as F
from gymnasium import spaces
from stable_baselines3 import DQN
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.type_aliases import ReplayBufferSamples
from stable_baselines3.common.utils import polyak_update

from sb3_demos.arguments import check_number
from sb3_demos.buffers.demo_buffer import DemoReplayBuffer
from sb3_demos.methods.actor_critic import is_quantile_model, value_network


def margin_loss(q_values: th.Tensor, demo_actions: th.Tensor, margin: float) -> th.Tensor:
    """DQfD's large-margin loss ``max_a [Q(s, a) + l(a_E, a)] - Q(s, a_E)``, averaged.

    :param q_values: ``(batch, n_actions)``
    :param demo_actions: the demonstrated actions, ``(batch,)`` or ``(batch, 1)`` integers
    :param margin: ``l(a_E, a)`` for every ``a != a_E``
    :return: a scalar (0 for an empty batch)
    """
    if len(q_values) == 0:
        return q_values.sum()
    demo_actions = demo_actions.long().reshape(-1, 1)
    margins = th.full_like(q_values, margin).scatter(1, demo_actions, 0.0)
    demo_q = th.gather(q_values, 1, demo_actions).squeeze(1)
    return ((q_values + margins).max(dim=1).values - demo_q).mean()


class DQfDCallback(BaseCallback):
    """DQfD's losses and pre-training for a DQN trained with a :class:`~sb3_demos.DemoReplayBuffer`.

    See the module docstring for the loss. Logs ``train/dqfd_margin_loss``,
    ``train/dqfd_n_step_loss`` and ``train/dqfd_l2`` (the last gradient step's), and after
    pre-training ``train/dqfd_pretrain_loss`` (the mean of the last 100 steps' total loss).
    Put :class:`~sb3_demos.DemoBufferCallback` before it in the callback list (it loads the
    demonstrations, checks their env id and attaches the model to a prioritised buffer).

    For DQN and QR-DQN (sb3-contrib) with Discrete actions.

    :param margin: ``l(a_E, a)`` for actions other than the demonstrated one (the paper's 0.8)
    :param lambda_margin: weight of the large-margin loss (the paper's 1.0)
    :param lambda_n_step: weight of the n-step loss (the paper's 1.0; 0 switches it off)
    :param n_steps: horizon of the n-step returns (the paper's 10)
    :param l2_coef: weight of the L2 penalty (the paper's 1e-5)
    :param pretrain_steps: gradient steps on the demonstrations before any interaction
        (the paper's 750 000 on Atari; 0: none)
    :param pretrain_batch_size: batch size of pre-training (``None``: the model's ``batch_size``)
    :param verbose: verbosity level
    """

    def __init__(
        self,
        margin: float = 0.8,
        lambda_margin: float = 1.0,
        lambda_n_step: float = 1.0,
        n_steps: int = 10,
        l2_coef: float = 1e-5,
        pretrain_steps: int = 0,
        pretrain_batch_size: int | None = None,
        verbose: int = 0,
    ) -> None:
        super().__init__(verbose)
        self.margin = check_number("margin", margin, 0.0)
        self.lambda_margin = check_number("lambda_margin", lambda_margin, 0.0)
        self.lambda_n_step = check_number("lambda_n_step", lambda_n_step, 0.0)
        self.l2_coef = check_number("l2_coef", l2_coef, 0.0)
        for name, value, low in (("n_steps", n_steps, 1), ("pretrain_steps", pretrain_steps, 0)):
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise ValueError(f"`{name}` must be an integer >= {low}, got {value!r}")
        if pretrain_batch_size is not None and (
            isinstance(pretrain_batch_size, bool) or not isinstance(pretrain_batch_size, int) or pretrain_batch_size < 1
        ):
            raise ValueError(f"`pretrain_batch_size` must be an integer >= 1 or None, got {pretrain_batch_size!r}")
        self.n_steps = n_steps
        self.pretrain_steps = pretrain_steps
        self.pretrain_batch_size = pretrain_batch_size
        self.last_losses: dict[str, float] = {}
        self.pretrain_losses: list[float] = []
        self._hook: Any = None

    # -- the losses --------------------------------------------------------------------------
    def _dqn(self) -> Any:
        if not isinstance(self.model, DQN) and not is_quantile_model(self.model):
            raise TypeError(f"DQfDCallback needs a DQN or QR-DQN model, got {type(self.model).__name__}")
        return self.model

    def _buffer(self) -> DemoReplayBuffer:
        buffer = self._dqn().replay_buffer
        if not isinstance(buffer, DemoReplayBuffer):
            raise TypeError(
                "DQfDCallback needs `replay_buffer_class: sb3_demos.DemoReplayBuffer` (demonstrations in every batch), "
                f"got {type(buffer).__name__}"
            )
        return buffer

    def extra_loss(self, with_td: bool = False) -> th.Tensor:
        """DQfD's terms beside DQN's one-step loss, on the buffer's last batch (see the module docstring).

        :param with_td: also add the one-step Huber TD loss (pre-training, where DQN's ``train`` does not run)
        :return: the scalar loss, differentiable in the Q-network's parameters
        """
        model, buffer = self._dqn(), self._buffer()
        if buffer.last_batch_indices is None:
            raise ValueError("the demo buffer has drawn no batch yet")
        rows, cols, n_online = buffer.last_batch_indices
        env = model._vec_normalize_env
        samples = buffer.n_step_samples(rows, cols, n_online, self.n_steps, model.gamma, env)
        net = value_network(model)
        values = net(samples.observations)  # DQN: (batch, n_actions); QR-DQN: (batch, n_quantiles, n_actions)
        n_step = self._td_loss(model, values, samples)
        q_values = values.mean(dim=1) if values.dim() == 3 else values
        margin = margin_loss(q_values[n_online:], samples.actions[n_online:], self.margin)
        l2 = sum((p**2).sum() for p in net.parameters())
        loss = self.lambda_n_step * n_step + self.lambda_margin * margin + self.l2_coef * l2
        if with_td:
            one_step = samples if self.n_steps == 1 else buffer.n_step_samples(rows, cols, n_online, 1, model.gamma, env)
            loss = loss + self._td_loss(model, values, one_step)
        self.last_losses = {
            "margin_loss": margin.item(),
            "n_step_loss": n_step.item(),
            "l2": float(cast(th.Tensor, l2).detach()),
        }
        return cast(th.Tensor, loss)

    @staticmethod
    def _td_loss(model: Any, values: th.Tensor, samples: ReplayBufferSamples) -> th.Tensor:
        """The algorithm's own TD loss of ``values`` against the (n-step) target of ``samples``."""
        discounts = cast(th.Tensor, samples.discounts)
        with th.no_grad():
            next_values = value_network(model, target=True)(samples.next_observations)
            if values.dim() == 3:  # QR-DQN: the target network's greedy action, by its mean
                greedy = next_values.mean(dim=1, keepdim=True).argmax(dim=2, keepdim=True)
                next_quantiles = next_values.gather(2, greedy.expand(-1, next_values.shape[1], 1)).squeeze(2)
                target = samples.rewards + (1 - samples.dones) * discounts * next_quantiles
            else:
                next_q = next_values.max(dim=1).values.reshape(-1, 1)
                target = samples.rewards + (1 - samples.dones) * discounts * next_q
        if values.dim() == 3:
            from sb3_contrib.common.utils import quantile_huber_loss

            actions = samples.actions[..., None].long().expand(-1, values.shape[1], 1)
            current = th.gather(values, 2, actions).squeeze(2)
            return quantile_huber_loss(current, target, sum_over_quantiles=True)
        return F.smooth_l1_loss(th.gather(values, 1, samples.actions.long()), target)

    def _add_extra_gradient(self, optimizer: th.optim.Optimizer, args: Any, kwargs: Any) -> None:
        model = self._dqn()
        params = list(value_network(model).parameters())
        with th.enable_grad():
            grads = th.autograd.grad(self.extra_loss(), params, allow_unused=True)
        for parameter, grad in zip(params, grads, strict=True):
            if grad is None:
                continue
            if parameter.grad is None:
                parameter.grad = grad.clone()
            else:
                parameter.grad.add_(grad)
        if model.max_grad_norm is not None:
            th.nn.utils.clip_grad_norm_(params, model.max_grad_norm)

    # -- the callback ------------------------------------------------------------------------
    def _on_training_start(self) -> None:
        model, buffer = self._dqn(), self._buffer()
        if not isinstance(model.action_space, spaces.Discrete):
            raise TypeError(f"DQfD needs a Discrete action space, got {model.action_space}")
        buffer.load_demos(model.get_env())
        if buffer.n_demos == 0:
            raise ValueError("DQfD needs demonstrations: the demo buffer's demonstration part is empty")
        if self._hook is not None:
            self._hook.remove()
            self._hook = None
        if self.pretrain_steps and model.num_timesteps == 0 and model._n_updates == 0:
            self._pretrain(model, buffer)
        self._hook = model.policy.optimizer.register_step_pre_hook(self._add_extra_gradient)

    def _pretrain(self, model: Any, buffer: DemoReplayBuffer) -> None:
        batch_size = self.pretrain_batch_size or model.batch_size
        params = list(value_network(model).parameters())
        model.policy.set_training_mode(True)
        losses = []
        for step in range(1, self.pretrain_steps + 1):
            buffer.sample_demos(batch_size, env=model._vec_normalize_env)
            loss = self.extra_loss(with_td=True)
            model.policy.optimizer.zero_grad()
            loss.backward()
            if model.max_grad_norm is not None:
                th.nn.utils.clip_grad_norm_(params, model.max_grad_norm)
            model.policy.optimizer.step()
            losses.append(float(loss.detach()))
            if step % model.target_update_interval == 0:
                polyak_update(value_network(model).parameters(), value_network(model, target=True).parameters(), model.tau)
                polyak_update(model.batch_norm_stats, model.batch_norm_stats_target, 1.0)
        model.policy.set_training_mode(False)
        self.pretrain_losses = losses
        model.logger.record("train/dqfd_pretrain_loss", float(np.mean(losses[-100:])))
        if self.verbose:
            print(f"DQfD pre-training: {self.pretrain_steps} steps on {buffer.n_demos} demonstration transitions, "
                  f"loss {losses[0]:.3f} -> {np.mean(losses[-100:]):.3f}")  # fmt: skip

    def _on_rollout_end(self) -> None:
        for name, value in self.last_losses.items():
            self.logger.record(f"train/dqfd_{name}", value)

    def _on_step(self) -> bool:
        return True

    def _on_training_end(self) -> None:
        if self._hook is not None:
            self._hook.remove()
            self._hook = None
