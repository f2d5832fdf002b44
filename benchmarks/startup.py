"""How long ``sb3-demos`` takes to answer ``--help``, against a bare interpreter and the SB3 stack's imports.

    python benchmarks/startup.py [--repeats 7]

Each command runs as a fresh process (``python -m sb3_demos.cli ...``, what the ``sb3-demos``
script runs); the time is the median wall time of ``--repeats`` runs, reported beside
``python -c pass`` (the floor) and ``python -c "import sb3_demos.methods.bc"`` (torch, SB3 and the
package's SB3 side: what every command, ``--help`` included, imported before the CLI was made
lazy). A check in the same run lists which of torch, stable_baselines3 and rl_zoo3 each help
command imports (none should).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time

from report import machine, write_section

HELP_COMMANDS = [
    ["--help"],
    ["--version"],
    ["collect", "--help"],
    ["bc", "--help"],
    ["dagger", "--help"],
    ["tune", "--help"],
    ["quickstart", "--help"],
]
HEAVY = ("torch", "stable_baselines3", "rl_zoo3")


def wall(command: list[str], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run(command, check=True, capture_output=True)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def heavy_imports(arguments: list[str]) -> list[str]:
    """The heavy modules imported while the command runs (it is run in-process, ``--help`` exits)."""
    probe = (
        "import sys\nfrom sb3_demos.cli import main\ntry:\n    main(sys.argv[1:])\nexcept SystemExit:\n    pass\n"
        f"print('heavy:' + ','.join(m for m in {HEAVY!r} if m in sys.modules))"
    )
    done = subprocess.run([sys.executable, "-c", probe, *arguments], check=True, capture_output=True, text=True)
    line = next(line for line in reversed(done.stdout.splitlines()) if line.startswith("heavy:"))
    return [name for name in line.removeprefix("heavy:").split(",") if name]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--note", default="", help="what else the machine was doing, said in the section")
    args = parser.parse_args()
    python = [sys.executable]
    floor = wall([*python, "-c", "pass"], args.repeats)
    stack = wall([*python, "-c", "import sb3_demos.methods.bc"], args.repeats)
    rows = [
        "| command | median wall time | over `python -c pass` | imports torch / SB3 / rl_zoo3 |",
        "|---|---|---|---|",
        f"| `python -c pass` | {floor * 1000:.0f} ms | 1.0 | |",
        f'| `python -c "import sb3_demos.methods.bc"` | {stack * 1000:.0f} ms | {stack / floor:.1f} | torch, SB3 |',
    ]
    for arguments in HELP_COMMANDS:
        seconds = wall([*python, "-m", "sb3_demos.cli", *arguments], args.repeats)
        heavy = heavy_imports(arguments)
        imported = ", ".join(heavy) or "none"
        rows.append(f"| `sb3-demos {' '.join(arguments)}` | {seconds * 1000:.0f} ms | {seconds / floor:.1f} | {imported} |")
    markdown = "\n".join(
        [
            "## Startup of the `sb3-demos` command",
            "",
            f"`python benchmarks/startup.py --repeats {args.repeats}` ({machine()}; median of {args.repeats} fresh "
            "processes each). The help commands import neither torch nor SB3 nor rl_zoo3: the command's modules "
            "import them when a command runs (`sb3_demos/__init__.py` resolves its public names on first use)."
            + (f" {args.note}" if args.note else ""),
            "",
            *rows,
        ]
    )
    write_section("startup", markdown)


if __name__ == "__main__":
    main()
