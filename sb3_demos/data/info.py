"""A readable description of a demonstration dataset (``sb3-demos info``)."""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from sb3_demos.data.demos import DemoDataset


def _success(success: Any, recorded: bool) -> str:
    if isinstance(success, (int, float)):
        return f"{success:.1%}"
    return "none (the env reports no is_success)" if recorded else "not recorded"


def _space(description: dict[str, Any] | None) -> str:
    if not description:
        return "unknown"
    if description.get("type") == "Dict":
        return "Dict(" + ", ".join(f"{key}: {_space(sub)}" for key, sub in description["spaces"].items()) + ")"
    if description.get("type") == "Discrete":
        start = description.get("start", 0)
        return f"Discrete({description['n']}{f', start={start}' if start else ''})"
    if description.get("type") == "MultiDiscrete":
        return f"MultiDiscrete({description['nvec']})"
    if description.get("type") == "MultiBinary":
        return f"MultiBinary({tuple(description['shape'])})"
    bounds = ""
    if "low" in description and "high" in description:
        bounds = f" in [{min(description['low']):g}, {max(description['high']):g}]"
    return f"Box{tuple(description['shape'])} {description['dtype']}{bounds}"


def _observation_space(dataset: DemoDataset) -> dict[str, Any]:
    """The space the data has (shapes and dtypes read off the arrays)."""
    observations = dataset.observations
    if isinstance(observations, dict):
        return {"type": "Dict", "spaces": {key: _array(value) for key, value in observations.items()}}
    return _array(observations)


def _array(array: np.ndarray) -> dict[str, Any]:
    return {"type": "Box", "shape": list(array.shape[1:]), "dtype": str(array.dtype)}


def describe(dataset: DemoDataset, name: str = "") -> str:
    """Env id, spaces, episodes, transitions, episode ends, success rate, returns and metadata of ``dataset``.

    The success rate is the one recorded at collection (``metadata["summary"]``); the returns,
    lengths and episode ends are computed from the data.

    :param dataset: the demonstrations
    :param name: what to call it in the first line (a path or ``minari:<id>``)
    :return: the description, several lines
    """
    metadata = dict(dataset.metadata)
    returns = dataset.episode_returns()
    lengths = np.bincount(dataset.episode_ids)
    summary = metadata.get("summary", {})
    success = summary.get("success_rate")
    ends = dataset.terminated.sum(), dataset.truncated.sum()
    action_space = metadata.get("action_space") or _array(dataset.actions)
    lines = [
        f"{name or 'demonstrations'}",
        f"  env id:             {metadata.get('env_id', 'unknown')}",
        f"  observation space:  {_space(metadata.get('observation_space') or _observation_space(dataset))}",
        f"  action space:       {_space(action_space)}",
        f"  episodes:           {dataset.n_episodes} ({int(ends[0])} terminated, {int(ends[1])} truncated)",
        f"  transitions:        {len(dataset)} (episode length {lengths.min()}-{lengths.max()}, mean {lengths.mean():.1f})",
        f"  success rate:       {_success(success, 'success_rate' in summary)}",
        f"  return:             mean {returns.mean():.2f}, std {returns.std():.2f}, min {returns.min():.2f}, "
        f"max {returns.max():.2f}",
        f"  expert:             {metadata.get('expert', 'unknown')}",
    ]
    shown = {"env_id", "observation_space", "action_space", "expert", "summary"}
    rest = {key: value for key, value in metadata.items() if key not in shown}
    if rest:
        lines.append("  metadata:")
        lines += [f"    {key}: {json.dumps(value, sort_keys=True)}" for key, value in sorted(rest.items())]
    return "\n".join(lines)
