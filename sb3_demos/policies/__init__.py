"""Policies: the residual policies (zero-initialised output, ``residual``) with their env side
(``residual_wrapper``: ``ResidualActionWrapper``), the residual gated by its critics (``gated_residual``),
PPO/A2C with a noise base (``noise_base``), the RLPD-style critics (``critics``), IBRL's policy (``ibrl``),
a small CNN for images (``small_cnn``) and TD3 with the image encoder trained by the critics (``critic_encoder``).

``sb3_demos.policies.ResidualTD3Policy`` and the other names of 0.1.0's ``sb3_demos.policies`` resolve here.
"""

from __future__ import annotations

import importlib
from typing import Any

from sb3_demos import _PUBLIC

#: the public names defined in this subpackage (``sb3_demos._PUBLIC``), by module
_NAMES = {
    **{name: module for name, module in _PUBLIC.items() if module.startswith("sb3_demos.policies.")},
    "NoiseBaseGaussianDistribution": "sb3_demos.policies.noise_base",
}


def __getattr__(name: str) -> Any:
    if name not in _NAMES:
        raise AttributeError(f"module 'sb3_demos.policies' has no attribute {name!r}")
    return getattr(importlib.import_module(_NAMES[name]), name)
