"""de-extract under mpirun: the file one process writes, for 2, 3 and 4 ranks, on periodic and
non-periodic fields in both file formats; bad input found by one rank stops every rank with one
message and leaves no file; a killed rank ends the run without a hang or a file."""
import json
import os
import signal
import subprocess
import time

import h5py
import numpy as np
import pytest

from h5_contents import differences
from mpi_run import mpi_env, mpirun, mpirun_command


def extract_once(run, field, out, *args):
    res = run("de-extract", field, "-o", out, "--json", *args)
    assert res.returncode == 0, res.stderr
    return json.loads(res.stdout)


def write_h5_field(path, phi, periodic=True):
    """phi indexed [z, y, x] (x fastest on disk), as de-extract reads it."""
    with h5py.File(path, "w") as f:
        d = f.create_dataset("phi", data=phi)
        d.attrs["spacing"] = np.array([1.0, 1.0, 1.0])
        d.attrs["periodic"] = np.array([1.0 if periodic else 0.0])


def leftovers(folder, keep):
    return sorted(p.name for p in folder.iterdir() if p.name not in keep)


@pytest.fixture(scope="module")
def grf(run, tmp_path_factory):
    folder = tmp_path_factory.mktemp("grf")
    field = folder / "grf.h5"
    res = run("de-synth", "grf", "--n", 40, "--k0", 0.25, "--seed", 9, "-o", field)
    assert res.returncode == 0, res.stderr
    return field


@pytest.mark.parametrize("ranks", [2, 3, 4])
def test_ranks_write_what_one_process_writes(run, grf, tmp_path, ranks):
    one = extract_once(run, grf, tmp_path / "one.h5")
    res = mpirun(ranks, run.path_of("de-extract"), grf, "-o", tmp_path / "many.h5", "--json")
    assert res.returncode == 0, res.stderr
    many = json.loads(res.stdout)  # rank 0 alone prints
    assert differences(tmp_path / "one.h5", tmp_path / "many.h5") == []
    assert many["ranks"] == ranks and many["handoffs"] > 0
    for key in ("elements", "maxima", "minima", "trajectory_steps", "stored_points", "taylor_scale_cells"):
        assert many[key] == one[key], key
    # Each rank's peak memory, step by step: the peak is the largest step's, and no rank holds
    # the whole grid (its held points are its slab and ghosts).
    assert len(many["per_rank"]) == ranks
    for r in many["per_rank"]:
        steps = r["peak_rss_bytes_by_step"]
        assert set(steps) == {"read", "trace", "label", "store"} and min(steps.values()) > 0
        assert r["peak_rss_bytes"] == max(steps.values())
        assert r["field_points_held"] < 40 ** 3
    assert sum(r["owned_points"] for r in many["per_rank"]) == 40 ** 3
    assert 0 < many["seconds_store_writing"] < many["seconds_store"]
    assert leftovers(tmp_path, {"one.h5", "many.h5"}) == []


def test_a_non_periodic_raw_field_in_c_order(run, grf, tmp_path):
    """The block reader's other paths: a raw file, z fastest, read plane run by plane run."""
    with h5py.File(grf, "r") as f:
        phi = f["phi"][()]  # [z, y, x]
    field = tmp_path / "field.raw"
    np.ascontiguousarray(phi.transpose(2, 1, 0)).astype("<f8").tofile(field)  # C order over (x, y, z)
    nz, ny, nx = phi.shape
    (tmp_path / "field.raw.json").write_text(json.dumps(
        {"dims": [nx, ny, nz], "dtype": "float64", "order": "C", "periodic": False}))
    extract_once(run, field, tmp_path / "one.h5", "--merge-levels", 3)
    res = mpirun(3, run.path_of("de-extract"), field, "-o", tmp_path / "many.h5", "--merge-levels", 3)
    assert res.returncode == 0, res.stderr
    assert differences(tmp_path / "one.h5", tmp_path / "many.h5") == []


def test_a_nan_in_the_last_ranks_planes_stops_every_rank_with_one_message(run, tmp_path):
    phi = np.random.default_rng(4).standard_normal((32, 16, 16))
    phi[31, 6, 5] = np.nan  # the top plane of a non-periodic grid: only the last rank reads it
    write_h5_field(tmp_path / "nan.h5", phi, periodic=False)
    res = mpirun(4, run.path_of("de-extract"), tmp_path / "nan.h5", "-o", tmp_path / "out.h5")
    assert res.returncode == 1
    message = "de-extract: rank 3: " + str(tmp_path / "nan.h5") + ": dataset 'phi': value at grid point (5, 6, 31) is nan"
    assert res.stderr.count(message) == 1, res.stderr
    assert res.stderr.count("de-extract:") == 1, res.stderr
    assert leftovers(tmp_path, {"nan.h5"}) == []


def test_a_truncated_field_file_stops_every_rank(run, grf, tmp_path):
    cut = tmp_path / "cut.h5"
    cut.write_bytes(grf.read_bytes()[: grf.stat().st_size * 2 // 3])
    res = mpirun(2, run.path_of("de-extract"), cut, "-o", tmp_path / "out.h5")
    assert res.returncode == 1
    assert res.stderr.count("de-extract: rank 0: " + str(cut)) == 1, res.stderr
    assert leftovers(tmp_path, {"cut.h5"}) == []


def test_more_ranks_than_the_grid_has_slabs_is_a_clear_error(run, tmp_path):
    write_h5_field(tmp_path / "thin.h5", np.random.default_rng(1).standard_normal((4, 8, 8)))
    res = mpirun(3, run.path_of("de-extract"), tmp_path / "thin.h5", "-o", tmp_path / "out.h5", "--merge-levels", 2)
    assert res.returncode == 1
    assert res.stderr.count("3 ranks need at least 3 runs of 2 z planes") == 1, res.stderr


def test_a_killed_rank_ends_the_run_and_leaves_no_file(run, tmp_path):
    """Killed while rank 0 writes the trajectory file: mpirun ends the other ranks (SIGTERM),
    and rank 0 removes its temporary file on the way out."""
    field = tmp_path / "big.h5"
    assert run("de-synth", "grf", "--n", 64, "--k0", 0.2, "--seed", 5, "-o", field).returncode == 0
    out = tmp_path / "out.h5"
    # Many stored trajectories per element, one thread a rank: seconds of writing to kill into.
    cmd = mpirun_command(3, run.path_of("de-extract"), field, "-o", out, "--threads", 1, "--store-stride", 1,
                         "--max-traj-per-de", 100000)
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=mpi_env())
    try:
        temporary = []
        for _ in range(1200):
            temporary = [p for p in tmp_path.iterdir() if ".tmp-" in p.name]
            if temporary or proc.poll() is not None:
                break
            time.sleep(0.05)
        assert temporary, "rank 0 never started writing"
        ranks = subprocess.run(["pgrep", "-P", str(proc.pid), "de-extract"], capture_output=True, text=True).stdout.split()
        assert len(ranks) == 3, ranks
        os.kill(int(ranks[-1]), signal.SIGKILL)
        _, stderr = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode != 0
    assert "signal 9" in stderr or "Killed" in stderr, stderr
    assert leftovers(tmp_path, {"big.h5"}) == []


def without_times_and_names(summary):
    summary.pop("seconds")
    for o in summary["outputs"]:
        o.pop("approximation_seconds_cpu")
        o.pop("file")
    return summary


@pytest.mark.parametrize("ranks", [2, 3])
def test_de_approx_ranks_write_the_bytes_one_process_writes(run, grf, tmp_path, ranks):
    trajectories = tmp_path / "des.h5"
    extract_once(run, grf, trajectories)
    res = run("de-approx", trajectories, "--delta", "2,5", "-o", tmp_path / "one-{delta}.dee", "--metrics", "--json")
    assert res.returncode == 0, res.stderr
    one = json.loads(res.stdout)
    res = mpirun(ranks, run.path_of("de-approx"), trajectories, "--delta", "2,5", "-o", tmp_path / "many-{delta}.dee",
                 "--metrics", "--json")
    assert res.returncode == 0, res.stderr
    many = json.loads(res.stdout)
    for delta in ("2", "5"):
        assert (tmp_path / f"one-{delta}.dee").read_bytes() == (tmp_path / f"many-{delta}.dee").read_bytes()
    assert without_times_and_names(many) == without_times_and_names(one)
    assert one["elements"] > 20


def test_de_approx_on_a_truncated_trajectory_file_stops_every_rank(run, grf, tmp_path):
    trajectories = tmp_path / "des.h5"
    extract_once(run, grf, trajectories)
    cut = tmp_path / "cut.h5"
    cut.write_bytes(trajectories.read_bytes()[:4096])
    res = mpirun(3, run.path_of("de-approx"), cut, "--delta", 5, "-o", tmp_path / "out.dee")
    assert res.returncode == 1
    assert res.stderr.count("de-approx: rank 0: " + str(cut)) == 1, res.stderr
    assert leftovers(tmp_path, {"des.h5", "cut.h5"}) == []
