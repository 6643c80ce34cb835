"""deploy/slurm/de-extract.sbatch on the single-node Slurm the tests start: extraction and
approximation by srun over 2 and 4 tasks write what one process writes; a bad field ends the
job with the message and no file."""
import json
import pathlib
import subprocess
import time

import h5py
import numpy as np
import pytest

from h5_contents import differences
from mpi_run import MPI_ENV

REPO = pathlib.Path(__file__).resolve().parents[2]
SCRIPT = REPO / "deploy" / "slurm" / "de-extract.sbatch"


def wait_for(slurm, job, out, seconds=300):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        r = slurm.run("squeue", "-h", "-j", job)
        if r.returncode == 0 and not r.stdout.strip():
            return out.read_text() if out.exists() else ""
        time.sleep(0.5)
    raise AssertionError(f"job {job} did not end: " + (out.read_text() if out.exists() else "") + slurm.log())


def submit(slurm, build_dir, folder, tasks, *args):
    # More tasks than this machine's CPUs: --overcommit lets Slurm place them anyway.
    env = {**MPI_ENV, "DE_BIN": str(build_dir / "bin"), "DE_REPO": str(REPO)}
    r = slurm.run("sbatch", "--parsable", "--ntasks", str(tasks), "--overcommit", str(SCRIPT), *map(str, args),
                  env=env, cwd=folder)
    assert r.returncode == 0, r.stderr
    job = r.stdout.strip().split(";")[0]
    out = folder / f"de-extract-{job}.out"
    return job, out


@pytest.fixture(scope="module")
def reference(build_dir, tmp_path_factory):
    """A field and what one process makes of it."""
    folder = tmp_path_factory.mktemp("one")
    field = folder / "grf.h5"
    bin_dir = build_dir / "bin"
    for cmd in ([bin_dir / "de-synth", "grf", "--n", 32, "--k0", 0.3, "--seed", 4, "-o", field],
                [bin_dir / "de-extract", field, "-o", folder / "des.h5"]):
        r = subprocess.run(list(map(str, cmd)), capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stderr
    return folder


@pytest.mark.parametrize("tasks", [2, 4])
def test_sbatch_over_tasks_writes_what_one_process_writes(slurm, build_dir, reference, tmp_path, tasks):
    job, out = submit(slurm, build_dir, tmp_path, tasks, reference / "grf.h5", tmp_path / "des", "2,5")
    text = wait_for(slurm, job, out)
    assert f"over {tasks} tasks" in text and "de-extract.sbatch: done" in text, text + slurm.log()
    summary = json.loads(text[text.index("{"):text.index("\n}") + 2])
    assert summary["ranks"] == tasks
    assert differences(reference / "des.h5", tmp_path / "des.h5") == []
    # A .dee names its trajectory file: one process approximates the job's, for the same bytes.
    one = subprocess.run([str(build_dir / "bin" / "de-approx"), str(tmp_path / "des.h5"), "--delta", "2,5", "-o",
                          str(tmp_path / "one-d{delta}.dee")], capture_output=True, text=True, timeout=300)
    assert one.returncode == 0, one.stderr
    for delta in ("2", "5"):
        assert (tmp_path / f"one-d{delta}.dee").read_bytes() == (tmp_path / f"des-d{delta}.dee").read_bytes()


def test_sbatch_with_a_bad_field_fails_with_its_message(slurm, build_dir, tmp_path):
    phi = np.random.default_rng(2).standard_normal((16, 8, 8))
    phi[15, 1, 2] = np.inf
    with h5py.File(tmp_path / "bad.h5", "w") as f:
        f.create_dataset("phi", data=phi).attrs["periodic"] = np.array([0.0])
    job, out = submit(slurm, build_dir, tmp_path, 2, tmp_path / "bad.h5", tmp_path / "des")
    text = wait_for(slurm, job, out)
    assert "de-extract: rank 1: " in text and "value at grid point (2, 1, 15) is inf" in text, text
    assert "de-extract.sbatch: done" not in text
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.h5", out.name]
    state = slurm.run("scontrol", "show", "job", job).stdout
    assert "JobState=FAILED" in state or "ExitCode=1" in state or not state, state
