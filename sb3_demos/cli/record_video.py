"""``python -m sb3_demos.cli.record_video ...``: rl_zoo3's ``record_video`` with the Reacher ids registered.

``rl_zoo3.record_video`` has no ``--gym-packages`` option and Gymnasium 1.x loads no plugins,
so this launcher imports :mod:`sb3_demos_envs` first and then runs rl_zoo3's script unchanged,
with the same arguments.
"""

from __future__ import annotations

import runpy

import sb3_demos_envs  # noqa: F401  (registers the environment ids)


def main() -> None:
    runpy.run_module("rl_zoo3.record_video", run_name="__main__", alter_sys=True)


if __name__ == "__main__":
    main()
