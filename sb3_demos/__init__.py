"""Learning from demonstrations for Stable-Baselines3.

The public API, importable from the package itself (``from sb3_demos import DemoReplayBuffer``).
YAML files name classes by their defining module (``sb3_demos.buffers.DemoReplayBuffer``),
which works the same.
"""

__version__ = "0.1.0"

from sb3_demos.bc import BCCallback, BCRegularizerCallback, BCResult, behaviour_clone
from sb3_demos.buffers import DemoReplayBuffer
from sb3_demos.callbacks import DemoBufferCallback
from sb3_demos.collection import collect_demos
from sb3_demos.recipes import DemoRecipe, load_demos, save_demos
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
from sb3_demos.wrappers import ResidualActionWrapper, demos_for_env
from sb3_demos.zoo import make_zoo_model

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
