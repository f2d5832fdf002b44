"""Load a demonstration file (collecting it first if missing) and look inside, in the Python API.

python examples/inspect_demos.py                       # 50 IK episodes on ReacherPenaltySparse-v0
python examples/inspect_demos.py --smoke
python examples/inspect_demos.py --file demos/mine.npz
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from sb3_demos import DemoDataset, collect_demos


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--file", default=None, help="an existing .npz from `sb3-demos collect`")
    parser.add_argument("--smoke", action="store_true", help="tiny budget (tests)")
    args = parser.parse_args()
    path = args.file
    if path is None:  # make one: 50 IK episodes with action noise 0.1
        path = "demos/inspect_example.npz"
        dataset = collect_demos(
            "ReacherPenaltySparse-v0", n_episodes=3 if args.smoke else 50, noise_std=0.1, progress_bar=False
        )
        dataset.save(path)

    demos = DemoDataset.load(path)  # validated; no pickle
    returns = demos.episode_returns()
    lengths = np.bincount(demos.episode_ids)
    print(f"{path}: {demos.n_episodes} episodes, {len(demos)} transitions (episode length {lengths.min()}-{lengths.max()})")
    print(f"env {demos.metadata['env_id']}, expert {demos.metadata['expert']!r}, noise std {demos.metadata['noise_std']}")
    print(f"returns: mean {returns.mean():.1f}, min {returns.min():.1f}, max {returns.max():.1f}")
    print(f"ends: {int(demos.terminated.sum())} terminated, {int(demos.truncated.sum())} truncated (time limit)")
    print(f"actions in env units: shape {demos.actions.shape}, range [{demos.actions.min():.2f}, {demos.actions.max():.2f}]")
    print("collection summary:", json.dumps(demos.metadata["summary"]))


if __name__ == "__main__":
    main()
