"""deploy/slurm/de-server.sbatch, run as Slurm runs a batch script (its SLURM_* variables set),
and submitted with sbatch to a real single-node Slurm the test starts: the server starts on free
ports with a fresh token, the URL and the exact ssh command are in the output and in the JSON
file beside it, the REST API answers with that token, and the job's end (SIGTERM to the batch
shell; scancel) stops the server gracefully."""
import json
import os
import pathlib
import signal
import subprocess
import time

import requests

REPO = pathlib.Path(__file__).resolve().parents[2]
SCRIPT = REPO / "deploy" / "slurm" / "de-server.sbatch"


def test_sbatch_script_serves_and_stops_gracefully(build_dir, data_dir, tmp_path):
    env = {**os.environ, "SLURM_JOB_ID": "4242", "SLURM_SUBMIT_DIR": str(tmp_path), "SLURM_CPUS_PER_TASK": "2",
           "SLURM_SUBMIT_HOST": "login1", "USER": "tester", "DE_DATA": str(data_dir),
           "DE_SERVER": str(build_dir / "bin" / "de-server")}
    out = tmp_path / "de-server-4242.out"
    with open(out, "w") as log:
        proc = subprocess.Popen(["bash", str(SCRIPT)], stdout=log, stderr=subprocess.STDOUT, env=env, cwd=tmp_path)
    info_path = tmp_path / "de-server-4242.json"
    deadline = time.monotonic() + 30
    while not info_path.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.1)
    assert info_path.exists(), out.read_text()
    info = json.loads(info_path.read_text())
    assert oct(info_path.stat().st_mode & 0o777) == oct(0o600)  # it holds the token
    assert len(info["token"]) == 32 and info["job"] == "4242"
    assert info["url"] == f"http://127.0.0.1:{info['port']}/?token={info['token']}"
    node = info["node"]
    assert info["ssh"] == f"ssh -L {info['port']}:{node}:{info['port']} -L {info['websocket_port']}:{node}:{info['websocket_port']} tester@login1"
    text = out.read_text()
    assert info["ssh"] in text and info["url"] in text
    url = f"http://127.0.0.1:{info['port']}/api/v1/datasets"
    assert requests.get(url, headers={"Authorization": "Bearer " + info["token"]}).status_code == 200
    assert requests.get(url).status_code == 401
    assert requests.get(f"http://127.0.0.1:{info['port']}/api/v1/config", headers={"Authorization": "Bearer " + info["token"]}
                        ).json()["websocket_port"] == info["websocket_port"]
    proc.send_signal(signal.SIGTERM)  # what Slurm sends the batch shell when the job ends
    assert proc.wait(timeout=30) == 0
    text = out.read_text()
    for line in ("job ending, stopping de-server", "de-server: SIGTERM, shutting down", "de-server: stopped",
                 "de-server exited (0)"):
        assert line in text, text
    assert (tmp_path / "de-server-4242-jobs").is_dir()
    assert "--token " not in text  # the token went through a file


def test_sbatch_on_a_real_slurm_then_scancel(slurm, build_dir, data_dir, tmp_path):
    env = {"DE_DATA": str(data_dir), "DE_SERVER": str(build_dir / "bin" / "de-server"), "DE_REPO": str(REPO)}
    r = slurm.run("sbatch", "--parsable", "--cpus-per-task", "2", str(SCRIPT), env=env, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    job = r.stdout.strip().split(";")[0]
    info_path, out = tmp_path / f"de-server-{job}.json", tmp_path / f"de-server-{job}.out"
    deadline = time.monotonic() + 60
    while not info_path.exists() and time.monotonic() < deadline:
        time.sleep(0.2)
    assert info_path.exists(), (out.read_text() if out.exists() else "no output") + slurm.log()
    info = json.loads(info_path.read_text())
    assert info["job"] == job
    headers = {"Authorization": "Bearer " + info["token"]}
    body = {"dataset": "helix", "width": 64, "height": 48}
    render = requests.post(f"http://127.0.0.1:{info['port']}/api/v1/render", json=body, headers=headers, timeout=60)
    assert render.status_code == 200 and render.content[:2] == b"\xff\xd8"
    assert slurm.run("scancel", job).returncode == 0
    deadline = time.monotonic() + 60
    while "de-server exited" not in out.read_text() and time.monotonic() < deadline:
        time.sleep(0.2)
    text = out.read_text()
    for line in ("job ending, stopping de-server", "de-server: SIGTERM, shutting down", "de-server: stopped",
                 "de-server exited (0)"):
        assert line in text, text
