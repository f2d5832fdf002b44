"""TD3 from pixels with one image encoder trained by the critics (as in SAC-AE and DrQ), as a TD3/DDPG policy.

SB3's ``CnnPolicy`` for TD3 gives the actor and the critics an encoder each (or, with
``share_features_extractor=True``, one encoder that only the actor's loss trains: the critics read
it without gradient). The pixel RL methods that learn quickly (SAC-AE, Yarats et al. 2019; DrQ,
Kostrikov et al. 2020; DrQ-v2) do the opposite: one encoder, trained by the critics' TD loss, and
the actor reads its features without gradient. :class:`CriticEncoderTD3Policy` is that, with TD3's
``train`` unchanged:

* the critics own the encoder and their optimiser trains it;
* the actor holds the *same* encoder module and runs it under ``no_grad``; its optimiser holds
  only its own layers, so the actor's loss (and the BC term added to it) trains the head alone.
  Behaviour cloning (:func:`~sb3_demos.behaviour_clone`, before any RL) trains the encoder with
  the head (:func:`encoder_gradients`), so a clone's encoder is where the critics start from;
* the target actor and target critics share one target encoder, a Polyak copy (TD3's two soft
  updates both cover it, so its effective rate is ``2 * tau``, as SB3 notes for its shared
  encoder).

Random-shift augmentation (DrQ's, pad and crop back) is the encoder's option:
``features_extractor_kwargs=dict(random_shift=4)`` with :class:`~sb3_demos.SmallCNN`; it is applied
in training mode only (TD3's gradient steps), never when acting or in the targets.

In a YAML: ``policy: "sb3_demos.CriticEncoderTD3Policy"`` (see ``hyperparams/td3_pixels.yml``).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import torch as th
from stable_baselines3.common.policies import BaseModel
from stable_baselines3.common.type_aliases import Schedule
from stable_baselines3.td3.policies import Actor, TD3Policy


class DetachedEncoderActor(Actor):
    """TD3's actor reading its (shared) features extractor without gradient (with it inside :func:`encoder_gradients`)."""

    encoder_gradient = False

    def forward(self, obs: th.Tensor) -> th.Tensor:
        with th.set_grad_enabled(self.encoder_gradient and th.is_grad_enabled()):
            features = self.extract_features(obs, self.features_extractor)
        return self.mu(features)


@contextmanager
def encoder_gradients(model: Any) -> Iterator[None]:
    """Within it, the actor of a :class:`CriticEncoderTD3Policy` model passes gradients into the shared encoder.

    Behaviour cloning uses it; for every other model it does nothing.

    :param model: an SB3 model
    """
    actor = getattr(model, "actor", None)
    if not isinstance(actor, DetachedEncoderActor):
        yield
        return
    actor.encoder_gradient = True
    try:
        yield
    finally:
        actor.encoder_gradient = False


class CriticEncoderTD3Policy(TD3Policy):
    """TD3 policy whose one features extractor is trained by the critics; the actor reads it without gradient.

    Takes every argument of SB3's ``TD3Policy`` (``CnnPolicy``), except ``share_features_extractor``,
    which this policy decides (see the module docstring).

    :param args: ``TD3Policy``'s positional arguments (observation space, action space, schedule)
    :param kwargs: ``TD3Policy``'s keyword arguments
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        if kwargs.pop("share_features_extractor", False):
            raise ValueError(
                "CriticEncoderTD3Policy shares its encoder in its own way (the critics train it); "
                "drop `share_features_extractor`"
            )
        super().__init__(*args, **{**kwargs, "share_features_extractor": False})

    def make_actor(self, features_extractor: Any = None) -> DetachedEncoderActor:
        actor_kwargs = self._update_features_extractor(self.actor_kwargs, features_extractor)
        return DetachedEncoderActor(**actor_kwargs).to(self.device)

    def _build(self, lr_schedule: Schedule) -> None:
        self.critic = self.make_critic(features_extractor=None)  # its own encoder, with gradient in its forward
        self.critic_target = self.make_critic(features_extractor=None)
        self.critic_target.load_state_dict(self.critic.state_dict())
        self.actor = self.make_actor(features_extractor=self.critic.features_extractor)
        self.actor_target = self.make_actor(features_extractor=self.critic_target.features_extractor)
        self.actor_target.load_state_dict(self.actor.state_dict())
        self.actor.optimizer = self.optimizer_class(
            head_parameters(self.actor),
            lr=lr_schedule(1),  # type: ignore[call-arg]
            **self.optimizer_kwargs,
        )
        self.critic.optimizer = self.optimizer_class(
            self.critic.parameters(),
            lr=lr_schedule(1),  # type: ignore[call-arg]
            **self.optimizer_kwargs,
        )
        self.actor_target.set_training_mode(False)
        self.critic_target.set_training_mode(False)


def head_parameters(network: BaseModel) -> list[th.nn.Parameter]:
    """The parameters of ``network`` outside its features extractor."""
    return [param for name, param in network.named_parameters() if not name.startswith("features_extractor.")]
