"""Demonstration files: atomic writes, one collection per recipe across processes, clear errors on corrupt files."""

from __future__ import annotations

import hashlib
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from sb3_demos.data.collection import collect_demos
from sb3_demos.data.demos import DemoDataset


@pytest.fixture(scope="module")
def small_demos() -> DemoDataset:
    return collect_demos("ReacherPenaltySparse-v0", n_episodes=3, noise_std=0.1, progress_bar=False, verbose=0)


def test_truncated_or_corrupt_file_names_the_file(small_demos: DemoDataset, tmp_path: Path) -> None:
    path = small_demos.save(tmp_path / "demos.npz")
    data = path.read_bytes()
    truncated = tmp_path / "truncated.npz"
    truncated.write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match=r"truncated\.npz is truncated or corrupt"):
        DemoDataset.load(truncated)
    corrupt = tmp_path / "corrupt.npz"
    corrupt.write_bytes(data[:100] + bytes(200) + data[300:])  # a damaged member
    with pytest.raises(ValueError, match=r"corrupt\.npz"):
        DemoDataset.load(corrupt)


def test_save_is_atomic(small_demos: DemoDataset, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = small_demos.save(tmp_path / "demos.npz")
    before = path.read_bytes()

    def fail(file: object, **arrays: object) -> None:  # writes part of the file, then fails
        if hasattr(file, "write"):
            file.write(b"partial")
        else:
            Path(str(file)).write_bytes(b"partial")
        raise OSError("disk full")

    monkeypatch.setattr(np, "savez_compressed", fail)
    with pytest.raises(OSError, match="disk full"):
        small_demos.save(path)
    assert path.read_bytes() == before  # the old file is intact
    assert sorted(p.name for p in tmp_path.iterdir()) == ["demos.npz"]  # no temporary file left


COLLECT = textwrap.dedent(
    """
    import hashlib, sys
    from sb3_demos.data.recipes import DemoRecipe

    recipe = DemoRecipe(path=sys.argv[1], env_id="ReacherPenaltySparse-v0", n_episodes=40, noise_std=0.1)
    dataset = recipe.load_or_collect(progress_bar=False)
    print("digest", hashlib.sha256(dataset.actions.tobytes()).hexdigest())
    """
)


def test_two_processes_collecting_one_recipe_end_with_the_same_valid_file(tmp_path: Path) -> None:
    path = tmp_path / "demos" / "shared.npz"
    processes = [
        subprocess.Popen([sys.executable, "-c", COLLECT, str(path)], stdout=subprocess.PIPE, text=True, cwd=tmp_path)
        for _ in range(2)
    ]
    outputs = [process.communicate(timeout=300)[0] for process in processes]
    assert [process.returncode for process in processes] == [0, 0]
    digests = [line.split()[1] for output in outputs for line in output.splitlines() if line.startswith("digest")]
    on_disk = hashlib.sha256(DemoDataset.load(path).actions.tobytes()).hexdigest()
    assert digests == [on_disk, on_disk]
    # collected once: the second process waited on the lock, then loaded the first one's file
    assert sum(output.count("saved demonstrations") for output in outputs) == 1
    assert sorted(p.name for p in path.parent.iterdir()) == ["shared.npz"]  # no lock file or temporary left


def test_the_lock_excludes_and_leaves_no_file(tmp_path: Path) -> None:
    import threading

    from sb3_demos.data.locks import exclusive

    lock, inside, overlaps = tmp_path / "x.npz.lock", [0], []

    def hold() -> None:
        for _ in range(50):
            with exclusive(lock):
                inside[0] += 1
                overlaps.append(inside[0])
                inside[0] -= 1

    threads = [threading.Thread(target=hold) for _ in range(4)]  # flock locks per open file: threads exclude too
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert len(overlaps) == 200 and max(overlaps) == 1 and not lock.exists()
