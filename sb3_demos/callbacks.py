"""Callbacks usable from an rl_zoo3 ``callback:`` list."""

from __future__ import annotations

from stable_baselines3.common.callbacks import BaseCallback

from sb3_demos.buffers import DemoReplayBuffer
from sb3_demos.demos import bare_env_id


class DemoBufferCallback(BaseCallback):
    """Checks a :class:`~sb3_demos.buffers.DemoReplayBuffer` against the training env and logs its ratio.

    At training start the demonstrations are loaded (collected first if a recipe asks for it)
    and their env id is compared with the training env's: demonstrations from another env (for
    instance dense-reward demos in a sparse-reward run, whose spaces are identical) raise a
    ``ValueError``. Every rollout end logs ``train/demo_ratio`` (the current ratio) and
    ``train/demo_samples`` (demonstrations in the last batch).

    :param verbose: verbosity level
    """

    def __init__(self, verbose: int = 0) -> None:
        super().__init__(verbose)

    def _buffer(self) -> DemoReplayBuffer:
        buffer = getattr(self.model, "replay_buffer", None)
        if not isinstance(buffer, DemoReplayBuffer):
            raise TypeError(
                f"DemoBufferCallback needs a model whose replay buffer is a DemoReplayBuffer, got {type(buffer).__name__}"
            )
        return buffer

    def _on_training_start(self) -> None:
        buffer = self._buffer()
        buffer.load_demos()
        spec = self.training_env.get_attr("spec", [0])[0]
        recorded = buffer.demo_metadata.get("env_id")
        if spec is not None and recorded is not None and bare_env_id(recorded) != bare_env_id(spec.id):
            raise ValueError(f"the demonstrations were collected on {recorded!r}, the model trains on {spec.id!r}")
        if self.verbose:
            print(f"{buffer.n_demos} demonstration transitions from {recorded}, demo ratio {buffer.current_demo_ratio():.2f}")

    def _on_rollout_end(self) -> None:
        buffer = self._buffer()
        self.logger.record("train/demo_ratio", buffer.current_demo_ratio())
        self.logger.record("train/demo_samples", buffer.last_n_demo_samples)

    def _on_step(self) -> bool:
        return True
