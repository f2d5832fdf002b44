"""Behaviour cloning of an SB3 model's actor on demonstrations ("policy replacement").

What is fitted, per algorithm:

* ``TD3`` / ``DDPG``: MSE between the deterministic actor output and the demonstration action
  scaled to [-1, 1] exactly as SB3 scales buffer actions; the target actor is synced after.
* ``SAC``: MSE between the *deterministic* action (``tanh`` of the Gaussian mean) and the scaled
  demonstration action. SAC's log-std is a state-dependent linear head on the same latent
  features as the mean: it is not fitted, but fitting the mean moves those features, so the std
  after cloning is whatever the head makes of them, not the initial one (SAC's entropy tuning
  then adapts it). A log-likelihood fit would instead shrink the std towards the demonstration
  noise and remove the exploration SAC needs after initialisation.
* ``PPO`` / ``A2C``: MSE between the Gaussian mean (the deterministic action) and the
  demonstration action (in env units, or scaled if the policy squashes its output); the
  state-independent ``log_std`` is not fitted, for the same reason (and the noise-base policy
  of :mod:`sb3_demos.policies.residual` sets its floor explicitly). Discrete, MultiDiscrete and
  MultiBinary actions: the negative log-likelihood of the demonstrated action under the
  policy's categorical (Bernoulli) distribution.
* ``DQN``: the cross-entropy of the demonstrated action under the softmax of the Q-values, so
  the greedy action becomes the demonstrated one. DQfD's large-margin loss is the other choice
  (:class:`sb3_demos.DQfDCallback` pre-trains with it beside the TD losses); alone, it sits on a
  plateau while the Q-values are nearly equal, long enough for early stopping to end the cloning
  (CartPole, 3 episodes, lr 1e-3: 75% of the demonstrated actions after 32 epochs, against 96%
  with the cross-entropy). The target network is synced after.

Observations are normalised exactly as the RL actor sees them: when the model's env is a
``VecNormalize``, its statistics are (optionally) initialised from the demonstrations first and
the demonstrations are normalised with them. Whole episodes are held out for validation; the
weights of the epoch with the best validation loss are kept (early stopping with ``patience``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3 import DQN, TD3
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback
from tqdm.auto import tqdm

from sb3_demos.policies.critic_encoder import encoder_gradients
from sb3_demos.methods.actor_critic import actor_optimizer, actor_parameters, deterministic_actions, is_off_policy, q_value
from sb3_demos.data.recipes import load_demos
from sb3_demos.data.demos import DemoDataset
from sb3_demos.methods.demo_batches import as_model_dtype, as_tensor, prepare_observations, take_rows
from sb3_demos.policies.residual_wrapper import demos_for_env


@dataclass
class BCResult:
    """Losses of a behaviour-cloning run (per epoch) and the epoch whose weights were kept.

    ``train_losses`` are each epoch's running mean over its minibatches; ``validation_losses`` the
    loss of the weights after the epoch on the held-out episodes (without a split: on the training
    ones), which picks ``best_epoch``.
    """

    train_losses: list[float] = field(default_factory=list)
    validation_losses: list[float] = field(default_factory=list)
    best_epoch: int = -1
    n_train: int = 0
    n_validation: int = 0


def _targets(model: BaseAlgorithm, actions: np.ndarray) -> np.ndarray:
    if not isinstance(model.action_space, spaces.Box):
        return actions.astype(np.int64 if isinstance(model, DQN) else np.float32)
    actions = actions.astype(np.float32)
    if is_off_policy(model) or getattr(model.policy, "squash_output", False):
        return model.policy.scale_action(actions).astype(np.float32)
    return actions


def clone_loss(model: BaseAlgorithm, observations: Any, targets: th.Tensor) -> th.Tensor:
    """The cloning loss of a minibatch (see the module docstring).

    :param model: a supported model
    :param observations: the minibatch's observations, as the policy sees them
    :param targets: the demonstration actions (from :func:`_targets`)
    :return: the scalar loss
    """
    if isinstance(model, DQN):
        return th.nn.functional.cross_entropy(model.q_net(observations), targets)
    if not isinstance(model.action_space, spaces.Box):
        return -model.policy.get_distribution(observations).log_prob(targets).mean()  # type: ignore[operator]
    return th.nn.functional.mse_loss(deterministic_actions(model, observations), targets)


def _batched_loss(model: BaseAlgorithm, observations: Any, targets: th.Tensor, chunk: int) -> float:
    """The mean cloning loss over a whole set, in chunks (image observations are cast to float per chunk)."""
    total = 0.0
    for start in range(0, len(targets), chunk):
        rows = slice(start, start + chunk)
        total += clone_loss(model, take_rows(observations, rows), targets[rows]).item() * len(targets[rows])
    return total / len(targets)


def _sync_targets(model: BaseAlgorithm) -> None:
    """Copy the cloned network into its target (TD3/DDPG: the actor's; DQN: the Q-network's)."""
    if isinstance(model, TD3):
        model.actor_target.load_state_dict(model.actor.state_dict())
    if isinstance(model, DQN):
        model.q_net_target.load_state_dict(model.q_net.state_dict())


def _check_arguments(validation_fraction: float, **counts: int) -> None:
    for name, value in counts.items():
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ValueError(f"`{name}` must be an integer >= 1, got {value!r}")
    if isinstance(validation_fraction, bool) or not isinstance(validation_fraction, (int, float)):
        raise ValueError(f"`validation_fraction` must be a number in [0, 1), got {validation_fraction!r}")
    if not 0 <= validation_fraction < 1:
        raise ValueError(f"`validation_fraction` must be in [0, 1), got {validation_fraction!r}")


def behaviour_clone(
    model: BaseAlgorithm,
    demos: str | Path | dict[str, Any] | DemoDataset,
    n_epochs: int = 200,
    batch_size: int = 256,
    learning_rate: float = 1e-3,
    validation_fraction: float = 0.1,
    patience: int = 20,
    init_vec_normalize: bool = True,
    seed: int = 0,
    progress_bar: bool = True,
    verbose: int = 1,
) -> BCResult:
    """Fit the actor of ``model`` to ``demos`` (see the module docstring) and return the losses.

    :param model: a DDPG, TD3, SAC, TQC, PPO, A2C or DQN model (its env defines the spaces)
    :param demos: a ``.npz`` path, ``minari:<dataset_id>``, a recipe dict or a dataset
    :param n_epochs: maximum number of passes over the training episodes
    :param batch_size: minibatch size
    :param learning_rate: Adam learning rate of the cloning (a fresh optimiser; the model's own
        optimisers and their state are not touched)
    :param validation_fraction: fraction of episodes held out (at least one if > 0); 0: the
        training loss of the weights after each epoch picks the epoch kept instead
    :param patience: stop after this many epochs without a better validation loss
    :param init_vec_normalize: first update the model's ``VecNormalize`` statistics with the
        demonstration observations
    :param seed: seeds the split and the minibatch order
    :param progress_bar: show a progress bar over epochs (only on a terminal: none in a log file)
    :param verbose: 1 prints a summary
    :return: the losses per epoch and the epoch whose weights were kept
    """
    _check_arguments(n_epochs=n_epochs, batch_size=batch_size, patience=patience, validation_fraction=validation_fraction)
    env = model.get_env()
    dataset = demos_for_env(load_demos(demos), env, verbose=verbose)
    dataset.check_spaces(model.observation_space, model.action_space)
    spec = env.get_attr("spec", [0])[0] if env is not None else None
    if spec is not None:  # same spaces, another task (a fixed target's demos on random targets) is refused
        dataset.check_env_id(spec.id, demos if isinstance(demos, (str, Path)) else None)
    observations = prepare_observations(model, dataset, init_vec_normalize)
    targets = _targets(model, dataset.actions)

    rng = np.random.default_rng(seed)
    episodes = rng.permutation(dataset.n_episodes)
    n_val = math.ceil(validation_fraction * dataset.n_episodes) if validation_fraction > 0 and dataset.n_episodes > 1 else 0
    validation = np.isin(dataset.episode_ids, episodes[:n_val])
    if validation.all():
        raise ValueError(
            f"no training transitions: validation_fraction={validation_fraction} holds out all {dataset.n_episodes} episodes"
        )
    device = model.device
    train_obs = as_tensor(take_rows(observations, ~validation), device)
    train_act = th.as_tensor(targets[~validation], device=device)
    val_obs = as_tensor(take_rows(observations, validation), device)
    val_act = th.as_tensor(targets[validation], device=device)

    params = list(model.q_net.parameters()) if isinstance(model, DQN) else actor_parameters(model)
    optimizer = th.optim.Adam(params, lr=learning_rate)
    model.policy.set_training_mode(True)
    result = BCResult(n_train=len(train_act), n_validation=len(val_act))
    best_loss, best_state, stale = math.inf, [p.detach().clone() for p in params], 0
    bar = tqdm(range(n_epochs), desc="behaviour cloning", disable=None if progress_bar else True, unit="epoch")
    for epoch in bar:
        order = th.as_tensor(rng.permutation(len(train_act)), device=device)
        total = 0.0
        for start in range(0, len(order), batch_size):
            batch = order[start : start + batch_size]
            with encoder_gradients(model):  # a CriticEncoderTD3Policy's clone trains its encoder too
                loss = clone_loss(model, take_rows(train_obs, batch), train_act[batch])
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            total += loss.item() * len(batch)
        result.train_losses.append(total / len(order))
        if not math.isfinite(result.train_losses[-1]):
            with th.no_grad():  # leave the actor as it was before the divergence
                for parameter, best in zip(params, best_state, strict=True):
                    parameter.copy_(best)
            raise ValueError(
                f"behaviour cloning diverged: training loss {result.train_losses[-1]} in epoch {epoch} "
                f"(learning_rate={learning_rate}); the actor was reset to its weights before that epoch's best"
            )
        # scored: the weights as they are after the epoch (the ones kept if it is the best); without a validation
        # split by their training loss, not the epoch's running mean, which was taken before each of its steps
        scored_obs, scored_act = (val_obs, val_act) if n_val else (train_obs, train_act)
        with th.no_grad():
            score = _batched_loss(model, scored_obs, scored_act, 4 * batch_size)
        result.validation_losses.append(score)
        bar.set_postfix(train=f"{result.train_losses[-1]:.2e}", validation=f"{score:.2e}")
        if score < best_loss:
            best_loss, best_state, stale, result.best_epoch = score, [p.detach().clone() for p in params], 0, epoch
        else:
            stale += 1
            if stale >= patience:
                break
    with th.no_grad():
        for parameter, best in zip(params, best_state, strict=True):
            parameter.copy_(best)
    _sync_targets(model)
    model.policy.set_training_mode(False)
    if getattr(model, "_logger", None) is not None:
        model.logger.record("bc/train_loss", result.train_losses[result.best_epoch])
        model.logger.record("bc/validation_loss", result.validation_losses[result.best_epoch])
        model.logger.record("bc/best_epoch", result.best_epoch)
        model.logger.record("bc/n_epochs", len(result.train_losses))
    if verbose:
        kind = "MSE" if isinstance(model.action_space, spaces.Box) else "NLL"
        print(
            f"behaviour cloning: {len(result.train_losses)} epochs, best epoch {result.best_epoch}, "
            f"train {kind} {result.train_losses[result.best_epoch]:.2e}, validation {kind} "
            f"{result.validation_losses[result.best_epoch]:.2e} ({result.n_train} / {result.n_validation} transitions)"
        )
    return result


class BCCallback(BaseCallback):
    """Run :func:`behaviour_clone` on the model when training starts (an rl_zoo3 ``callback:``).

    Put it before :class:`sb3_demos.PreheatCallback` in the list. With
    ``rl_zoo3.train -i`` (continuing a run) remove it from the YAML: SB3 resets the step counter
    there, so the callback cannot tell a continued run from a new one and would clone again.

    :param demos: a ``.npz`` path, ``minari:<dataset_id>`` or a recipe dict (collected and cached when missing)
    :param verbose: verbosity level
    :param bc_kwargs: any other argument of :func:`behaviour_clone`
    """

    def __init__(self, demos: str | Path | dict[str, Any] | DemoDataset, verbose: int = 1, **bc_kwargs: Any) -> None:
        super().__init__(verbose)
        self.demos = demos
        self.bc_kwargs = bc_kwargs
        self.result: BCResult | None = None

    def _on_training_start(self) -> None:
        if self.result is None:
            self.bc_kwargs.setdefault("verbose", self.verbose)
            self.result = behaviour_clone(self.model, self.demos, **self.bc_kwargs)

    def _on_step(self) -> bool:
        return True


class BCRegularizerCallback(BaseCallback):
    """Add a behaviour-cloning term to the actor's loss on demonstration batches (TD3+BC style).

    Before every actor optimiser step, a step pre-hook samples ``batch_size`` demonstrations and
    adds the gradient of ``mean|Q(s, pi(s))| / alpha * MSE(pi(s), a_demo)`` to the actor's
    gradients, so the actor's loss becomes ``-Q + mean|Q| / alpha * MSE``: the BC weight follows
    the scale of Q (Fujimoto & Gu, 2021, with their ``alpha = 2.5``), which keeps policy
    improvement from leaving the demonstrated actions where the critic extrapolates badly, the
    collapse seen right after pre-heating. Gradient steps in which the actor's gradients were
    dropped (pre-heating) are left alone, so pre-heating still freezes the actor exactly. For
    DDPG, TD3, SAC and TQC (deterministic action of the actor; TQC's Q is the mean of its first
    critic's quantiles), Box or Dict observations. Logs ``train/bc_loss``.

    With ``q_filter`` (Nair et al., 2018) the term keeps only the demonstrations the critic rates
    above the actor's own action, ``Q(s, a_demo) > Q(s, pi(s))`` (first critic), so the actor is
    not pulled towards demonstrated actions it already beats: the squared error of the others
    counts as 0 in the batch mean. Logs ``train/q_filter_kept``, the fraction kept.

    :param demos: a ``.npz`` path, ``minari:<dataset_id>`` or a recipe dict (collected and cached when missing)
    :param alpha: larger trusts the critic more; ``inf`` switches the term off
    :param batch_size: demonstrations per actor step
    :param q_filter: apply the BC term only where the critic prefers the demonstrated action
    :param verbose: verbosity level
    """

    def __init__(
        self,
        demos: str | Path | dict[str, Any] | DemoDataset,
        alpha: float = 2.5,
        batch_size: int = 256,
        q_filter: bool = False,
        verbose: int = 0,
    ) -> None:
        super().__init__(verbose)
        if not isinstance(q_filter, bool):
            raise TypeError(f"`q_filter` must be a bool, got {q_filter!r}")
        if isinstance(alpha, bool) or not isinstance(alpha, (int, float)) or not alpha > 0:
            raise ValueError(f"`alpha` must be a number > 0, got {alpha!r}")
        if not isinstance(batch_size, int) or batch_size < 1:
            raise ValueError(f"`batch_size` must be an integer >= 1, got {batch_size!r}")
        self.demos = demos
        self.alpha = float(alpha)
        self.batch_size = batch_size
        self.q_filter = q_filter
        self.last_loss: float | None = None
        self.last_kept: float | None = None
        self._hook: Any = None

    def _on_training_start(self) -> None:
        model = self.model
        if not is_off_policy(model):
            raise TypeError(f"BCRegularizerCallback supports DDPG, TD3, SAC and TQC, got {type(model).__name__}")
        dataset = demos_for_env(load_demos(self.demos), model.get_env(), verbose=self.verbose)
        dataset.check_spaces(model.observation_space, model.action_space)
        self._n_demos = len(dataset)
        self._raw = dataset.observations  # normalised at every step with the current statistics
        self._actions = th.as_tensor(_targets(model, dataset.actions.astype(np.float32)), device=model.device)
        self._rng = np.random.default_rng(0)
        params = actor_parameters(model)
        if self._hook is not None:
            self._hook.remove()

        def add_bc_gradient(optimizer: th.optim.Optimizer, args: Any, kwargs: Any) -> None:
            if all(p.grad is None for p in params) or not np.isfinite(self.alpha):
                return  # actor frozen (pre-heating) or term off
            rows = self._rng.integers(0, self._n_demos, size=self.batch_size)
            observations = take_rows(self._raw, rows)
            vec_normalize = model.get_vec_normalize_env()
            if vec_normalize is not None:
                observations = vec_normalize.normalize_obs(observations)
            obs = as_tensor(as_model_dtype(observations), model.device)
            demo_actions = self._actions[rows]
            with th.enable_grad():
                actions = deterministic_actions(model, obs)
                with th.no_grad():
                    q_policy = q_value(model, obs, actions)
                    q_scale = q_policy.abs().mean()
                    keep = (q_value(model, obs, demo_actions) > q_policy).float() if self.q_filter else th.ones_like(q_policy)
                errors = ((actions - demo_actions) ** 2).mean(dim=1, keepdim=True)
                loss = q_scale / self.alpha * (keep * errors).mean()
                grads = th.autograd.grad(loss, params, allow_unused=True)
            self.last_kept = float(keep.mean())
            for parameter, grad in zip(params, grads, strict=True):
                if grad is not None and parameter.grad is not None:
                    parameter.grad.add_(grad)
            self.last_loss = float(loss.detach())

        self._hook = actor_optimizer(model).register_step_pre_hook(add_bc_gradient)

    def _on_rollout_end(self) -> None:
        if self.last_loss is not None:
            self.logger.record("train/bc_loss", self.last_loss)
        if self.q_filter and self.last_kept is not None:
            self.logger.record("train/q_filter_kept", self.last_kept)

    def _on_step(self) -> bool:
        return True

    def _on_training_end(self) -> None:
        if self._hook is not None:  # idempotent
            self._hook.remove()
            self._hook = None
