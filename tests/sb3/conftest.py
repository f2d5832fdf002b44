"""SB3 2.9.2's own tests, run with this package's demo buffers in place of SB3's replay buffers.

The ``test_sb3_*.py`` files are SB3 2.9.2's ``tests/test_*.py`` (its source distribution; MIT
licence, ``LICENSE.sb3``), copied unchanged except where a file's header says otherwise. For every
test in this folder (and only there), :mod:`sb3_substitutes` replaces SB3's buffers: every
off-policy model SB3 builds gets a ``DemoReplayBuffer`` where SB3 would build a ``ReplayBuffer``,
``DictReplayBuffer`` or ``NStepReplayBuffer`` (same ``n_steps`` and ``gamma``) and a
``DemoHerReplayBuffer`` where the test asks for ``HerReplayBuffer``, holding a few random-action
demonstration episodes of the test's own env (a deep copy: the test's env and the global RNG are
untouched) at ``demo_ratio=0.25``; the buffers the files construct themselves are
``sb3_substitutes.ReplayBuffer`` / ``DictReplayBuffer`` (demonstrations drawn from the spaces).
SB3's one ``expensive`` test (saving a policy of more than 2 GB, nothing of the buffers) is
deselected, as SB3's own test run does (``-m expensive`` runs it).
"""

from __future__ import annotations

import pytest
from sb3_substitutes import setup_model_with_demos
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm


@pytest.fixture(autouse=True)
def demo_buffers(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(OffPolicyAlgorithm, "_setup_model", setup_model_with_demos)
