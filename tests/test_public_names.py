"""Public names: YAMLs and docs use ``sb3_demos.<Name>``; every class name that 0.1.0's YAMLs used still resolves."""

from __future__ import annotations

import importlib
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from rl_zoo3.utils import get_class_by_name

import sb3_demos

REPO = Path(__file__).resolve().parents[1]

#: every dotted class name in the YAMLs shipped with sb3-demos 0.1.0 (hyperparams/*.yml at that version)
NAMES_IN_0_1_0_YAMLS = [
    "sb3_demos.bc.BCCallback",
    "sb3_demos.bc.BCRegularizerCallback",
    "sb3_demos.buffers.DemoReplayBuffer",
    "sb3_demos.callbacks.DemoBufferCallback",
    "sb3_demos.critics.RLPDSACPolicy",
    "sb3_demos.critics.RLPDTD3Policy",
    "sb3_demos.her_buffers.DemoHerReplayBuffer",
    "sb3_demos.ibrl.IBRLCallback",
    "sb3_demos.ibrl.IBRLTD3Policy",
    "sb3_demos.learning_rates.ActorLearningRateCallback",
    "sb3_demos.policies.NoiseBaseActorCriticPolicy",
    "sb3_demos.policies.ResidualSACPolicy",
    "sb3_demos.policies.ResidualTD3Policy",
    "sb3_demos.preheat.PreheatCallback",
    "sb3_demos.wrappers.ResidualActionWrapper",
]


@pytest.mark.parametrize("old", NAMES_IN_0_1_0_YAMLS)
def test_names_of_0_1_0_yamls_resolve_to_the_public_classes(old: str) -> None:
    name = old.rsplit(".", 1)[1]
    assert get_class_by_name(old) is getattr(sb3_demos, name) is get_class_by_name(f"sb3_demos.{name}")


@pytest.mark.parametrize("old", sorted(sb3_demos.MOVED))
def test_moved_modules_import_as_the_same_module(old: str) -> None:
    assert importlib.import_module(old) is importlib.import_module(sb3_demos.MOVED[old])


def test_shipped_yamls_docs_and_readme_name_classes_by_their_public_name() -> None:
    texts = {path: path.read_text() for path in [*REPO.glob("hyperparams/*.yml"), REPO / "README.md", *REPO.glob("docs/*.md")]}
    module_paths = re.compile(r"sb3_demos\.(?:data|buffers|methods|policies|cli)\.\w+\.([A-Z]\w*)")
    for path, text in texts.items():
        found = [match.group(0) for match in module_paths.finditer(text) if match.group(1) in sb3_demos._PUBLIC]
        assert found == [], f"{path.name} names public classes by module path: {found}"
    yamls = [text for path, text in texts.items() if path.suffix == ".yml"]
    in_yamls = {name for text in yamls for name in re.findall(r"sb3_demos\.(\w+)", text)}
    assert {"DemoReplayBuffer", "DemoBufferCallback", "PreheatCallback", "IBRLTD3Policy"} <= in_yamls


def test_python_dash_m_with_an_old_module_path() -> None:
    done = subprocess.run([sys.executable, "-m", "sb3_demos.quickstart", "--help"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0 and "usage: sb3-demos quickstart" in done.stdout, done.stderr


def test_the_version_is_the_distributions() -> None:
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    assert project["version"] == sb3_demos.__version__
    assert f"## {sb3_demos.__version__}" in (REPO / "CHANGELOG.md").read_text()


def test_importing_an_old_module_path_keeps_the_public_function_of_the_same_name() -> None:
    code = (
        "import sb3_demos.dagger, sb3_demos\n"
        "from sb3_demos import dagger\n"
        "from sb3_demos.methods.dagger import dagger as function\n"
        "assert dagger is function and sb3_demos.dagger is function, dagger\n"
        "from sb3_demos.dagger import dagger as old, DaggerResult\n"  # 0.1.0's form
        "assert old is function and DaggerResult is sb3_demos.DaggerResult\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)
