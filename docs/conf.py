"""Sphinx configuration: the guides (Markdown, MyST) and the API reference (autodoc from the docstrings)."""

from __future__ import annotations

import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")

import sb3_demos  # noqa: E402

project = "sb3-demos"
author = "the sb3-demos developers"
release = version = sb3_demos.__version__

extensions = ["sphinx.ext.autodoc", "sphinx.ext.napoleon", "sphinx.ext.viewcode", "myst_parser"]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "figures/*.md", "api/_generated/*"]
myst_heading_anchors = 3
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"members": True, "show-inheritance": True}
autodoc_inherit_docstrings = False  # SB3's inherited docstrings use another markup
napoleon_google_docstring = False
napoleon_numpy_docstring = False
html_theme = "sphinx_rtd_theme"
html_title = f"sb3-demos {release}"


# The envs' class docstrings are Gymnasium's Markdown (tables of spaces, rewards and arguments): the API
# page includes them as Markdown, written here from the docstrings, and autodoc shows a pointer instead.
ENV_CLASSES = {
    "sb3_demos_envs.reacher_penalty.ReacherPenaltyEnv": "reacher_penalty",
    "sb3_demos_envs.reacher_penalty_goal.ReacherPenaltyGoalEnv": "reacher_penalty_goal",
    "sb3_demos_envs.reacher_penalty_pixels.ReacherPenaltyPixelsEnv": "reacher_penalty_pixels",
    "sb3_demos_envs.metaworld_tasks.MetaWorldTaskEnv": "metaworld_tasks",
}


def write_env_docstrings(app: object) -> None:
    import importlib
    import inspect

    folder = Path(__file__).parent / "api" / "_generated"
    folder.mkdir(exist_ok=True)
    for path, name in ENV_CLASSES.items():
        module, _, cls = path.rpartition(".")
        text = inspect.cleandoc(getattr(importlib.import_module(module), cls).__doc__ or "")
        text = "\n".join("#" + line if line.startswith("#") else line for line in text.splitlines())  # under the H2
        text = text.replace(":mod:`", "`")
        (folder / f"{name}.md").write_text(text + "\n")


def env_docstring_pointer(app: object, what: str, name: str, obj: object, options: object, lines: list[str]) -> None:
    if what == "class" and name in ENV_CLASSES:
        lines[:] = ["The environment's description (spaces, rewards, episode end, arguments) is above."]


def setup(app: object) -> None:
    app.connect("builder-inited", write_env_docstrings)  # type: ignore[attr-defined]
    app.connect("autodoc-process-docstring", env_docstring_pointer)  # type: ignore[attr-defined]
