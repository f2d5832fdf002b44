"""One exploratory run of a variant of a shipped Meta-World YAML entry, evaluated as the grid's runs are.

``python benchmarks/metaworld_pilot.py NAME --task assembly-v3 --seed 1 --set policy_kwargs="dict(...)"``
trains ``rl_zoo3.train`` on the entry of ``--method``'s YAML (``td3_metaworld_demos.yml``, IBRL, by default) with the
``--set`` keys replaced, then evaluates its checkpoints, final model and (IBRL) proposals on the held-out
placements of :mod:`metaworld_grid`. The run lives under ``benchmarks/results/metaworld_pilots`` (ignored by
git, resumable: a finished run is only evaluated, a kept curve of the same entry not even that); the curve is kept in git under
``benchmarks/recorded/metaworld/pilots/NAME-TASK-seedN.json`` with the variant's entry. A pilot never enters the
grid's tables: docs/benchmarks.md writes it up by hand, until the shipped entry is changed to the variant:
``python benchmarks/metaworld_pilot.py NAME --method gated --adopt`` then keeps the pilot's curves of that entry
as the grid's runs (:func:`metaworld_grid.adopt`: the same training and evaluation), and
``metaworld_demos.py --report`` reports them.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import yaml
from metaworld_grid import IBRL_TASKS, METHODS, PARTS, SAVE_FREQ, TASKS
from metaworld_grid import adopt, env_id, evaluate, pilot_path
from zoo_runs import Run, run_all, shipped_settings, write_variant

ROOT = Path(__file__).resolve().parent / "results" / "metaworld_pilots"


def pilot_run(name: str, task: str, seed: int) -> Run:
    """The run of pilot ``name`` on ``task`` and ``seed``: its variant YAML in ``ROOT / "confs"``, its folder in ``ROOT``."""
    label = f"{name}-{task}"
    n_timesteps = PARTS["ibrl" if task in IBRL_TASKS else "more"][1]
    conf = ROOT / "confs" / f"{label}.yml"
    return Run("td3", env_id(task), str(conf), seed, n_timesteps, label, extra=("--save-freq", str(SAVE_FREQ)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("name", help="the pilot's name (a folder and file name)")
    parser.add_argument("--task", choices=TASKS, default="assembly-v3")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--method", choices=list(METHODS), default="ibrl")
    parser.add_argument("--set", nargs="+", default=[], metavar="KEY=YAML", help="entry keys to replace (YAML values)")
    parser.add_argument("--adopt", action="store_true", help="keep its curves of --method's shipped entry as the grid's")
    args = parser.parse_args()
    if args.adopt:
        if args.set:
            parser.error("--adopt takes the pilot's kept curves as they are: no --set")
        print("\n".join(adopt(args.name, args.method)) or f"no curves of pilot {args.name!r} on the grid's tasks and seeds")
        return
    settings = shipped_settings(METHODS[args.method][1], env_id(args.task))
    for item in args.set:
        key, separator, value = item.partition("=")
        if not separator or key not in settings:
            parser.error(f"--set {item!r}: KEY=VALUE with a key of the entry ({', '.join(settings)})")
        settings[key] = yaml.safe_load(value)
    run = pilot_run(args.name, args.task, args.seed)
    path = pilot_path(args.name, args.task, args.seed)
    if path.exists():
        if json.loads(path.read_text()).get("entry") == settings:
            print(f"{run.label} seed {args.seed}: kept in {path}")
            return
        # the name keys the kept curve, the variant's YAML and the run folder: going on (or writing the YAML)
        # would retrain over another pilot and overwrite its record
        parser.error(f"{path} keeps pilot {args.name!r} with other settings: give this variant another name")
    write_variant(run.conf_path(), env_id(args.task), settings)

    def record(run: Run) -> None:
        data = {**evaluate(run, ROOT, args.task, args.method), "entry": settings}
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(data))
        print(f"{run.label} seed {args.seed}: final {data['final']:.2f}, peak {max(data['success']):.2f} -> {path}")

    print(run_all([run], ROOT, -1, n_jobs=1, after=None))
    if run.finished(ROOT):
        record(run)


if __name__ == "__main__":
    main()
