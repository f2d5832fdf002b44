"""A learning rate for the actor different from the critic's, for DDPG, TD3 and SAC."""

from __future__ import annotations

from stable_baselines3.common.callbacks import BaseCallback
from torch.utils.hooks import RemovableHandle

from sb3_demos.arguments import check_number
from sb3_demos.methods.actor_critic import actor_optimizer, is_off_policy


class ActorLearningRateCallback(BaseCallback):
    """Give the actor its own learning rate (an rl_zoo3 ``callback:``); the model's ``learning_rate`` stays the critic's.

    SB3 resets every optimiser's rate from the model's one schedule at each ``train()`` call, so
    the rate cannot simply be set once. A step pre-hook on the actor's optimiser sets it right
    before every actor step instead, after SB3's reset. The source report used 1e-4 for the actor
    and 1e-3 for the critic; Fujimoto et al.'s TD3 study found a 10x lower actor rate more
    stable. Logs ``train/actor_learning_rate``.

    With ``warmup_steps > 0`` the rate rises linearly from 0 at env step ``warmup_start`` to
    ``learning_rate`` at ``warmup_start + warmup_steps`` (0 before). After pre-heating the actor's
    Adam state is empty, and Adam's first steps move every weight by about the full rate in the
    direction of its gradient's sign: dozens of such coherent steps can throw a cloned policy
    off at once. A warm-up starting where pre-heating ends lets the moment estimates settle first.

    :param learning_rate: the actor's learning rate (> 0)
    :param warmup_steps: length of the linear warm-up, in env steps (0: none)
    :param warmup_start: env step where the warm-up starts (e.g. the pre-heating length)
    :param verbose: verbosity level
    """

    def __init__(self, learning_rate: float, warmup_steps: int = 0, warmup_start: int = 0, verbose: int = 0) -> None:
        super().__init__(verbose)
        check_number("learning_rate", learning_rate, strict=True)
        for name, value in (("warmup_steps", warmup_steps), ("warmup_start", warmup_start)):
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise ValueError(f"`{name}` must be an integer >= 0, got {value!r}")
        self.learning_rate = float(learning_rate)
        self.warmup_steps = warmup_steps
        self.warmup_start = warmup_start
        self._hook: RemovableHandle | None = None

    def _on_training_start(self) -> None:
        if not is_off_policy(self.model):
            raise TypeError(f"ActorLearningRateCallback supports DDPG, TD3, SAC and TQC, got {type(self.model).__name__}")
        if self._hook is not None:
            self._hook.remove()

        def set_rate(optimizer, args, kwargs) -> None:  # type: ignore[no-untyped-def]
            for group in optimizer.param_groups:
                group["lr"] = self.current_rate()

        self._hook = actor_optimizer(self.model).register_step_pre_hook(set_rate)

    def current_rate(self) -> float:
        """The actor's rate at the current step (after the warm-up, if any).

        :return: the learning rate
        """
        if self.warmup_steps == 0:
            return self.learning_rate
        progress = (self.model.num_timesteps - self.warmup_start) / self.warmup_steps
        return self.learning_rate * min(1.0, max(0.0, progress))

    def _on_rollout_end(self) -> None:
        self.logger.record("train/actor_learning_rate", self.current_rate())

    def _on_step(self) -> bool:
        return True

    def _on_training_end(self) -> None:
        if self._hook is not None:  # idempotent: rl_zoo3 may call this twice
            self._hook.remove()
            self._hook = None
