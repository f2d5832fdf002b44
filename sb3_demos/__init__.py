"""Learning from demonstrations for Stable-Baselines3.

The public API, importable from the package itself (``from sb3_demos import DemoReplayBuffer``).
YAML files name classes by their defining module (``sb3_demos.buffers.DemoReplayBuffer``),
which works the same.

The names are imported on first use (PEP 562), so ``import sb3_demos`` (and ``sb3-demos --help``)
does not import torch, Stable-Baselines3 or rl_zoo3.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

#: public name -> the module that defines it
_PUBLIC = {
    "ActorLearningRateCallback": "sb3_demos.learning_rates",
    "BCCallback": "sb3_demos.bc",
    "BCRegularizerCallback": "sb3_demos.bc",
    "BCResult": "sb3_demos.bc",
    "DemoBufferCallback": "sb3_demos.callbacks",
    "DemoDataset": "sb3_demos.demos",
    "DemoHerReplayBuffer": "sb3_demos.her_buffers",
    "DemoRecipe": "sb3_demos.recipes",
    "DemoReplayBuffer": "sb3_demos.buffers",
    "ModelExpert": "sb3_demos.experts",
    "NoiseBaseActorCriticPolicy": "sb3_demos.policies",
    "PreheatCallback": "sb3_demos.preheat",
    "ResidualActionWrapper": "sb3_demos.wrappers",
    "ResidualActorCriticPolicy": "sb3_demos.policies",
    "ResidualMultiInputActorCriticPolicy": "sb3_demos.policies",
    "ResidualMultiInputSACPolicy": "sb3_demos.policies",
    "ResidualMultiInputTD3Policy": "sb3_demos.policies",
    "ResidualMultiInputTQCPolicy": "sb3_demos.policies",
    "ResidualSACPolicy": "sb3_demos.policies",
    "ResidualTD3Policy": "sb3_demos.policies",
    "ResidualTQCPolicy": "sb3_demos.policies",
    "behaviour_clone": "sb3_demos.bc",
    "collect_demos": "sb3_demos.collection",
    "demos_for_env": "sb3_demos.wrappers",
    "load_demos": "sb3_demos.recipes",
    "load_expert": "sb3_demos.experts",
    "make_zoo_model": "sb3_demos.zoo",
    "save_demos": "sb3_demos.recipes",
}

__all__ = [
    "ActorLearningRateCallback",
    "BCCallback",
    "BCRegularizerCallback",
    "BCResult",
    "DemoBufferCallback",
    "DemoDataset",
    "DemoHerReplayBuffer",
    "DemoRecipe",
    "DemoReplayBuffer",
    "ModelExpert",
    "NoiseBaseActorCriticPolicy",
    "PreheatCallback",
    "ResidualActionWrapper",
    "ResidualActorCriticPolicy",
    "ResidualMultiInputActorCriticPolicy",
    "ResidualMultiInputSACPolicy",
    "ResidualMultiInputTD3Policy",
    "ResidualMultiInputTQCPolicy",
    "ResidualSACPolicy",
    "ResidualTD3Policy",
    "ResidualTQCPolicy",
    "__version__",
    "behaviour_clone",
    "collect_demos",
    "demos_for_env",
    "load_demos",
    "load_expert",
    "make_zoo_model",
    "save_demos",
]


def __getattr__(name: str) -> Any:
    module = _PUBLIC.get(name)
    if module is None:
        raise AttributeError(f"module 'sb3_demos' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value  # imported once
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_PUBLIC})


if TYPE_CHECKING:  # the names as type checkers and IDEs see them
    from sb3_demos.bc import BCCallback, BCRegularizerCallback, BCResult, behaviour_clone
    from sb3_demos.buffers import DemoReplayBuffer
    from sb3_demos.callbacks import DemoBufferCallback
    from sb3_demos.collection import collect_demos
    from sb3_demos.demos import DemoDataset
    from sb3_demos.experts import ModelExpert, load_expert
    from sb3_demos.her_buffers import DemoHerReplayBuffer
    from sb3_demos.learning_rates import ActorLearningRateCallback
    from sb3_demos.policies import (
        NoiseBaseActorCriticPolicy,
        ResidualActorCriticPolicy,
        ResidualMultiInputActorCriticPolicy,
        ResidualMultiInputSACPolicy,
        ResidualMultiInputTD3Policy,
        ResidualMultiInputTQCPolicy,
        ResidualSACPolicy,
        ResidualTD3Policy,
        ResidualTQCPolicy,
    )
    from sb3_demos.preheat import PreheatCallback
    from sb3_demos.recipes import DemoRecipe, load_demos, save_demos
    from sb3_demos.wrappers import ResidualActionWrapper, demos_for_env
    from sb3_demos.zoo import make_zoo_model
