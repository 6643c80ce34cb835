"""The deployment files tested against the real components they are written for: the sbatch
scripts on a single-node Slurm (started once for the session), the systemd unit by systemd-analyze, the Open OnDemand app's
templates by Ruby's erb. They start de-server with the helpers of tests/api (server_process),
over a data folder of their own; they run once, not again under the sanitizers."""
import pathlib
import subprocess
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "api"))
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "tools"))

from slurm_cluster import SlurmCluster  # noqa: E402


@pytest.fixture(scope="session")
def data_dir(build_dir, tmp_path_factory) -> pathlib.Path:
    data = tmp_path_factory.mktemp("data")
    for scene in ("helix", "straight"):
        subprocess.run([str(build_dir / "bin" / "de-scene"), "make", scene, "-o", str(data / f"{scene}.dee")],
                       check=True, capture_output=True)
    return data


@pytest.fixture(scope="session")
def slurm(tmp_path_factory):
    cluster = SlurmCluster(tmp_path_factory.mktemp("slurm"))
    try:
        cluster.start()
        yield cluster
    finally:
        cluster.stop()
