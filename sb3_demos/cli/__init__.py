"""The RL Zoo and command-line side: the ``sb3-demos`` command (``parser``, ``commands``), models built
from rl_zoo3 YAMLs (``zoo``), ``sb3-demos tune`` (``tuning``), env id checks (``env_ids``), the
quickstart and ``record_video``.

Importing this package is cheap (no torch, SB3 or rl_zoo3): the ``sb3-demos`` script's entry point is
``sb3_demos.cli:main``.
"""

from sb3_demos.cli.parser import ALGOS, build_parser, main

__all__ = ["ALGOS", "build_parser", "main"]
