"""``make quickstart``: train TD3 with demonstrations on ReacherPenaltySparse-v0 and show the result.

1. ``python -m rl_zoo3.train --algo td3 --env ReacherPenaltySparse-v0 --gym-packages sb3_demos_envs
   --conf-file hyperparams/td3_ddpgfd.yml`` for 3000 steps (the YAML collects and caches 1000 IK
   demonstrations first), with a deterministic evaluation every 250 steps;
2. evaluates the trained model and the IK expert on the same episodes and prints both;
3. saves ``learning_curve.png`` (eval return and success against env steps) and ``arm.gif``
   (one episode of the trained policy) in the output folder.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

from typing import Any

import numpy as np

from sb3_demos.hyperparams import get_path

ENV_ID = "ReacherPenaltySparse-v0"
HYPERPARAMS = get_path("td3_ddpgfd")  # installed with the package


def evaluate(predict, n_episodes: int) -> dict[str, float]:  # type: ignore[no-untyped-def]
    import gymnasium as gym

    import sb3_demos_envs  # noqa: F401

    env = gym.make(ENV_ID)
    successes, distances, returns, entries = [], [], [], []
    for episode in range(n_episodes):
        obs, _ = env.reset(seed=episode)
        done, total, touched = False, 0.0, False
        while not done:
            obs, reward, terminated, truncated, info = env.step(predict(obs))
            total += float(reward)
            touched |= info["in_penalty_zone"]
            done = terminated or truncated
        successes.append(info["is_success"])
        distances.append(info["distance"])
        returns.append(total)
        entries.append(touched)
    return {
        "success": float(np.mean(successes)),
        "distance": float(np.mean(distances)),
        "return": float(np.mean(returns)),
        "entries": float(np.mean(entries)),
    }


def save_learning_curve(evaluations: Path, expert_return: float, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    data = np.load(evaluations)
    steps = data["timesteps"]
    fig, (left, right) = plt.subplots(1, 2, figsize=(9, 3.2))
    left.plot(steps, data["results"].mean(axis=1), marker="o", label="TD3 + demo buffer")
    left.axhline(expert_return, color="gray", linestyle="--", label="IK expert")
    left.set(xlabel="env steps", ylabel="eval episode return", title=ENV_ID)
    left.legend()
    right.plot(steps, data["successes"].mean(axis=1), marker="o")
    right.set(xlabel="env steps", ylabel="eval success", ylim=(-0.05, 1.05), title="end effector within 30 px at the end")
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def save_gif(model: Any, path: Path) -> None:
    import gymnasium as gym
    from PIL import Image

    env = gym.make(ENV_ID, render_mode="rgb_array")
    obs, _ = env.reset(seed=0)
    frames = [env.render()]
    for _ in range(21):
        obs, *_ = env.step(model.predict(obs, deterministic=True)[0])
        frames.append(env.render())
    images = [Image.fromarray(np.asarray(frame)).resize((250, 250)) for frame in frames]
    images[0].save(path, save_all=True, append_images=images[1:], duration=150, loop=0)


class _Formatter(argparse.ArgumentDefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
    pass


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        prog="sb3-demos quickstart",
        description=__doc__,
        formatter_class=_Formatter,
    )
    parser.add_argument("--output", type=Path, default=Path("quickstart"), help="working folder (demos, logs, figures)")
    parser.add_argument("--n-timesteps", type=int, default=3000, help="env steps of training")
    parser.add_argument("--seed", type=int, default=0, help="rl_zoo3's --seed")
    parser.add_argument("--eval-episodes", type=int, default=20, help="episodes evaluating the trained policy and the expert")
    args = parser.parse_args(argv)
    out = args.output.resolve()
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    print(f"[1/3] training TD3 with the demo buffer on {ENV_ID} for {args.n_timesteps} steps (rl_zoo3) ...", flush=True)
    command = [
        sys.executable, "-m", "rl_zoo3.train", "--algo", "td3", "--env", ENV_ID, "--gym-packages", "sb3_demos_envs",
        "--conf-file", str(HYPERPARAMS), "-n", str(args.n_timesteps), "--seed", str(args.seed), "--eval-freq", "250",
        "--eval-episodes", "1", "--n-eval-envs", "1", "--log-folder", "logs", "--verbose", "0", "--progress",
    ]  # fmt: skip
    subprocess.run(command, cwd=out, check=True, env={**os.environ, "OMP_NUM_THREADS": os.environ.get("OMP_NUM_THREADS", "1")})
    print(f"      done in {time.perf_counter() - start:.0f} s", flush=True)
    # rl_zoo3 numbers runs ReacherPenaltySparse-v0_1, _2, ...: a repeated quickstart uses the newest
    runs = sorted((out / "logs" / "td3").glob(f"{ENV_ID}_*"), key=lambda p: int(p.name.rsplit("_", 1)[1]))
    run_dir = runs[-1]

    print(f"[2/3] evaluating the trained policy and the IK expert on {args.eval_episodes} episodes ...", flush=True)
    import gymnasium as gym
    from stable_baselines3 import TD3

    import sb3_demos_envs

    model = TD3.load(run_dir / f"{ENV_ID}.zip")
    trained = evaluate(lambda o: model.predict(o, deterministic=True)[0], args.eval_episodes)
    expert = sb3_demos_envs.IKExpert(gym.make(ENV_ID))
    reference = evaluate(lambda o: expert.predict(o)[0], args.eval_episodes)
    for name, r in (("TD3 + demo buffer", trained), ("IK expert", reference)):
        print(
            f"      {name:18s} success {r['success']:6.1%}   final distance {r['distance']:6.1f} px   "
            f"return {r['return']:6.1f}   episodes entering a zone {r['entries']:.0%}"
        )

    print("[3/3] saving the learning curve and a GIF ...", flush=True)
    save_learning_curve(run_dir / "evaluations.npz", reference["return"], out / "learning_curve.png")
    save_gif(model, out / "arm.gif")
    print(f"      {out / 'learning_curve.png'}\n      {out / 'arm.gif'}")
    print(f"total time {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
