"""Callbacks usable from an rl_zoo3 ``callback:`` list."""

from __future__ import annotations

from pathlib import Path

from stable_baselines3.common.callbacks import BaseCallback

from sb3_demos.buffers.demo_buffer import DemoReplayBuffer
from sb3_demos.data.demos import bare_env_id
from sb3_demos.buffers.her_buffer import DemoHerReplayBuffer


class DemoBufferCallback(BaseCallback):
    """Checks a demo buffer against the training env and logs its ratio.

    For :class:`~sb3_demos.DemoReplayBuffer` and :class:`~sb3_demos.DemoHerReplayBuffer`.

    At training start the demonstrations are loaded (collected first if a recipe asks for it)
    and their env id is compared with the training env's: demonstrations from another env (for
    instance dense-reward demos in a sparse-reward run, whose spaces are identical) raise a
    ``ValueError``; so does an algorithm-level ``n_steps`` or ``gamma`` that differs from the
    buffer's (SB3 hands its ``n_steps`` to the buffer only when ``replay_buffer_class`` is unset,
    so ``n_steps: 3`` beside a demo buffer would silently train one-step returns: give them in
    ``replay_buffer_kwargs``). On a :class:`~sb3_demos.ResidualActionWrapper` env the
    demonstrations' actions are converted to residual actions first. Every rollout end logs
    ``train/demo_ratio`` (the current ratio) and
    ``train/demo_samples`` (demonstrations in the last batch).

    :param verbose: verbosity level
    """

    def __init__(self, verbose: int = 0) -> None:
        super().__init__(verbose)

    def _buffer(self) -> DemoReplayBuffer | DemoHerReplayBuffer:
        buffer = getattr(self.model, "replay_buffer", None)
        if not isinstance(buffer, (DemoReplayBuffer, DemoHerReplayBuffer)):
            raise TypeError(
                "DemoBufferCallback needs a model whose replay buffer is a DemoReplayBuffer or DemoHerReplayBuffer, "
                f"got {type(buffer).__name__}"
            )
        return buffer

    def _on_training_start(self) -> None:
        buffer = self._buffer()
        model_n_steps = int(getattr(self.model, "n_steps", 1))
        buffer_n_steps = int(getattr(buffer, "n_steps", 1))
        name = type(buffer).__name__
        if model_n_steps > 1 and model_n_steps != buffer_n_steps:
            raise ValueError(
                f"the algorithm has n_steps={model_n_steps} but its {name} n_steps={buffer_n_steps}: SB3 does not "
                "pass n_steps to a custom buffer; set `n_steps` (and `gamma`) in replay_buffer_kwargs instead"
            )
        model_gamma = float(getattr(self.model, "gamma", 0.0))
        if buffer_n_steps > 1 and getattr(buffer, "gamma", None) != model_gamma:
            raise ValueError(f"the algorithm has gamma={model_gamma} but its {name} gamma={getattr(buffer, 'gamma', None)}")
        buffer.load_demos(self.training_env)
        if isinstance(buffer, DemoReplayBuffer) and buffer.prioritized:
            buffer.set_priority_model(self.model)
        spec = self.training_env.get_attr("spec", [0])[0]
        recorded = buffer.demo_metadata.get("env_id")
        if spec is not None and recorded is not None and bare_env_id(recorded) != bare_env_id(spec.id):
            source = buffer.demos_spec.get("path") if isinstance(buffer.demos_spec, dict) else buffer.demos_spec
            where = f"{source}: " if isinstance(source, (str, Path)) else ""
            raise ValueError(f"{where}the demonstrations were collected on {recorded!r}, the model trains on {spec.id!r}")
        if self.verbose:
            print(f"{buffer.n_demos} demonstration transitions from {recorded}, demo ratio {buffer.current_demo_ratio():.2f}")

    def _on_rollout_end(self) -> None:
        buffer = self._buffer()
        self.logger.record("train/demo_ratio", buffer.current_demo_ratio())
        self.logger.record("train/demo_samples", buffer.last_n_demo_samples)

    def _on_step(self) -> bool:
        return True
