"""Replay buffers with demonstrations: ``DemoReplayBuffer`` (DDPGfD's permanent demo part, uniform or
prioritised by ``priorities``), ``DemoHerReplayBuffer`` (HER's) and ``DemoBufferCallback``, which checks
a buffer against the training env.

``sb3_demos.buffers.DemoReplayBuffer`` (the name YAMLs of 0.1.0 use) resolves here.
"""

from __future__ import annotations

import importlib
from typing import Any

from sb3_demos import _PUBLIC

#: the public names defined in this subpackage (``sb3_demos._PUBLIC``), by module
_NAMES = {name: module for name, module in _PUBLIC.items() if module.startswith("sb3_demos.buffers.")}


def __getattr__(name: str) -> Any:
    if name not in _NAMES:
        raise AttributeError(f"module 'sb3_demos.buffers' has no attribute {name!r}")
    return getattr(importlib.import_module(_NAMES[name]), name)
