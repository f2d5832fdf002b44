"""Learning from demonstrations for Stable-Baselines3.

The public API is importable from the package itself (``from sb3_demos import DemoReplayBuffer``),
and YAML files name its classes the same way (``sb3_demos.DemoReplayBuffer``: rl_zoo3's
``get_class_by_name`` resolves them here), so the modules behind them can move without breaking a
user's YAML. The subpackages, as a map:

* ``sb3_demos.data``: demonstration files, Minari datasets, recipes, collection, experts;
* ``sb3_demos.buffers``: the demo replay buffers, prioritised replay, ``DemoBufferCallback``;
* ``sb3_demos.methods``: behaviour cloning and the BC term, pre-heating, actor learning rate, IBRL, DAgger;
* ``sb3_demos.policies``: residual policies (also gated by their critics) and their env wrapper, PPO's noise base,
  RLPD-style critics;
* ``sb3_demos.cli``: the ``sb3-demos`` command, models from rl_zoo3 YAMLs, ``sb3-demos tune``.

The names are imported on first use (PEP 562), so ``import sb3_demos`` (and ``sb3-demos --help``)
does not import torch, Stable-Baselines3 or rl_zoo3. The module paths of 0.1.0
(``sb3_demos.bc.BCCallback``, ``sb3_demos.her_buffers.DemoHerReplayBuffer``, ...: :data:`MOVED`)
still resolve, to the same objects, so YAMLs and models saved with them keep working.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
from types import CodeType, ModuleType
from typing import TYPE_CHECKING, Any

__version__ = "0.2.0"

#: public name -> the module that defines it
_PUBLIC = {
    "ActorLearningRateCallback": "sb3_demos.methods.learning_rates",
    "BCCallback": "sb3_demos.methods.bc",
    "BCRegularizerCallback": "sb3_demos.methods.bc",
    "BCResult": "sb3_demos.methods.bc",
    "CriticEncoderTD3Policy": "sb3_demos.policies.critic_encoder",
    "DQfDCallback": "sb3_demos.methods.dqfd",
    "DaggerResult": "sb3_demos.methods.dagger",
    "DemoBufferCallback": "sb3_demos.buffers.callbacks",
    "DemoDataset": "sb3_demos.data.demos",
    "DemoHerReplayBuffer": "sb3_demos.buffers.her_buffer",
    "DemoRecipe": "sb3_demos.data.recipes",
    "DemoReplayBuffer": "sb3_demos.buffers.demo_buffer",
    "EnsembleCritic": "sb3_demos.policies.critics",
    "GatedResidualTD3Policy": "sb3_demos.policies.gated_residual",
    "IBRLCallback": "sb3_demos.methods.ibrl",
    "IBRLTD3Policy": "sb3_demos.policies.ibrl",
    "ModelExpert": "sb3_demos.data.experts",
    "NoiseBaseActorCriticPolicy": "sb3_demos.policies.noise_base",
    "PreheatCallback": "sb3_demos.methods.preheat",
    "RLPDSACPolicy": "sb3_demos.policies.critics",
    "RLPDTD3Policy": "sb3_demos.policies.critics",
    "ResidualActionWrapper": "sb3_demos.policies.residual_wrapper",
    "ResidualActorCriticPolicy": "sb3_demos.policies.residual",
    "ResidualMultiInputActorCriticPolicy": "sb3_demos.policies.residual",
    "ResidualMultiInputSACPolicy": "sb3_demos.policies.residual",
    "ResidualMultiInputTD3Policy": "sb3_demos.policies.residual",
    "ResidualMultiInputTQCPolicy": "sb3_demos.policies.residual",
    "ResidualSACPolicy": "sb3_demos.policies.residual",
    "ResidualTD3Policy": "sb3_demos.policies.residual",
    "ResidualTQCPolicy": "sb3_demos.policies.residual",
    "SmallCNN": "sb3_demos.policies.small_cnn",
    "behaviour_clone": "sb3_demos.methods.bc",
    "collect_demos": "sb3_demos.data.collection",
    "dagger": "sb3_demos.methods.dagger",
    "demos_for_env": "sb3_demos.policies.residual_wrapper",
    "load_demos": "sb3_demos.data.recipes",
    "load_expert": "sb3_demos.data.experts",
    "make_zoo_model": "sb3_demos.cli.zoo",
    "save_demos": "sb3_demos.data.recipes",
}

#: module paths of sb3-demos 0.1.0 -> where the module lives now
MOVED = {
    "sb3_demos.demos": "sb3_demos.data.demos",
    "sb3_demos.recipes": "sb3_demos.data.recipes",
    "sb3_demos.collection": "sb3_demos.data.collection",
    "sb3_demos.experts": "sb3_demos.data.experts",
    "sb3_demos.minari_datasets": "sb3_demos.data.minari_datasets",
    "sb3_demos.info": "sb3_demos.data.info",
    "sb3_demos.her_buffers": "sb3_demos.buffers.her_buffer",
    "sb3_demos.priorities": "sb3_demos.buffers.priorities",
    "sb3_demos.callbacks": "sb3_demos.buffers.callbacks",
    "sb3_demos.bc": "sb3_demos.methods.bc",
    "sb3_demos.preheat": "sb3_demos.methods.preheat",
    "sb3_demos.learning_rates": "sb3_demos.methods.learning_rates",
    "sb3_demos.ibrl": "sb3_demos.methods.ibrl",
    "sb3_demos.dagger": "sb3_demos.methods.dagger",
    "sb3_demos.actor_critic": "sb3_demos.methods.actor_critic",
    "sb3_demos.critics": "sb3_demos.policies.critics",
    "sb3_demos.wrappers": "sb3_demos.policies.residual_wrapper",
    "sb3_demos.zoo": "sb3_demos.cli.zoo",
    "sb3_demos.tuning": "sb3_demos.cli.tuning",
    "sb3_demos.quickstart": "sb3_demos.cli.quickstart",
    "sb3_demos.record_video": "sb3_demos.cli.record_video",
}

__all__ = [
    "ActorLearningRateCallback",
    "BCCallback",
    "BCRegularizerCallback",
    "BCResult",
    "CriticEncoderTD3Policy",
    "DQfDCallback",
    "DaggerResult",
    "DemoBufferCallback",
    "DemoDataset",
    "DemoHerReplayBuffer",
    "DemoRecipe",
    "DemoReplayBuffer",
    "EnsembleCritic",
    "GatedResidualTD3Policy",
    "IBRLCallback",
    "IBRLTD3Policy",
    "ModelExpert",
    "NoiseBaseActorCriticPolicy",
    "PreheatCallback",
    "RLPDSACPolicy",
    "RLPDTD3Policy",
    "ResidualActionWrapper",
    "ResidualActorCriticPolicy",
    "ResidualMultiInputActorCriticPolicy",
    "ResidualMultiInputSACPolicy",
    "ResidualMultiInputTD3Policy",
    "ResidualMultiInputTQCPolicy",
    "ResidualSACPolicy",
    "ResidualTD3Policy",
    "ResidualTQCPolicy",
    "SmallCNN",
    "__version__",
    "behaviour_clone",
    "collect_demos",
    "dagger",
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


class _MovedModules(importlib.abc.MetaPathFinder, importlib.abc.InspectLoader):
    """Imports a 0.1.0 module path (:data:`MOVED`) as the module now at its new path (the same object).

    Also serves ``python -m`` with an old path (``get_code``), as for ``sb3_demos.quickstart``.
    """

    def find_spec(self, fullname: str, path: Any = None, target: Any = None) -> importlib.machinery.ModuleSpec | None:
        if fullname not in MOVED:
            return None
        return importlib.util.spec_from_loader(fullname, self)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        return importlib.import_module(MOVED[spec.name])

    def exec_module(self, module: ModuleType) -> None:
        pass  # already executed under its new name

    def get_code(self, fullname: str) -> CodeType | None:
        new = importlib.util.find_spec(MOVED[fullname])
        loader = getattr(new, "loader", None)
        return loader.get_code(MOVED[fullname]) if isinstance(loader, importlib.abc.InspectLoader) else None

    def get_source(self, fullname: str) -> str | None:
        return None


if not any(isinstance(finder, _MovedModules) for finder in sys.meta_path):
    sys.meta_path.append(_MovedModules())


class _Package(ModuleType):
    """This package's module: importing a 0.1.0 path that is also a public name (``sb3_demos.dagger``) must not
    rebind the public name (the function ``dagger``) to the module, as the import system does for a submodule."""

    def __setattr__(self, name: str, value: Any) -> None:
        if isinstance(value, ModuleType) and name in _PUBLIC and f"{self.__name__}.{name}" in MOVED:
            return
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package


if TYPE_CHECKING:  # the names as type checkers and IDEs see them
    from sb3_demos.methods.bc import BCCallback, BCRegularizerCallback, BCResult, behaviour_clone
    from sb3_demos.buffers.demo_buffer import DemoReplayBuffer
    from sb3_demos.buffers.callbacks import DemoBufferCallback
    from sb3_demos.methods.dqfd import DQfDCallback
    from sb3_demos.data.collection import collect_demos
    from sb3_demos.data.demos import DemoDataset
    from sb3_demos.data.experts import ModelExpert, load_expert
    from sb3_demos.buffers.her_buffer import DemoHerReplayBuffer
    from sb3_demos.methods.dagger import DaggerResult, dagger
    from sb3_demos.methods.ibrl import IBRLCallback
    from sb3_demos.policies.gated_residual import GatedResidualTD3Policy
    from sb3_demos.policies.ibrl import IBRLTD3Policy
    from sb3_demos.methods.learning_rates import ActorLearningRateCallback
    from sb3_demos.policies.critics import EnsembleCritic, RLPDSACPolicy, RLPDTD3Policy
    from sb3_demos.policies.noise_base import NoiseBaseActorCriticPolicy
    from sb3_demos.policies.residual import (
        ResidualActorCriticPolicy,
        ResidualMultiInputActorCriticPolicy,
        ResidualMultiInputSACPolicy,
        ResidualMultiInputTD3Policy,
        ResidualMultiInputTQCPolicy,
        ResidualSACPolicy,
        ResidualTD3Policy,
        ResidualTQCPolicy,
    )
    from sb3_demos.methods.preheat import PreheatCallback
    from sb3_demos.policies.critic_encoder import CriticEncoderTD3Policy
    from sb3_demos.policies.small_cnn import SmallCNN
    from sb3_demos.data.recipes import DemoRecipe, load_demos, save_demos
    from sb3_demos.policies.residual_wrapper import ResidualActionWrapper, demos_for_env
    from sb3_demos.cli.zoo import make_zoo_model
