"""Batch jobs: an orbit with progress, frames and archive; a camera list; cancel; delete; limits;
and restarts on the same --jobs-dir, after SIGTERM and after SIGKILL."""
import io
import tarfile
import time

import pytest

from de_client import DeClient, DeError
from frames import decoded
from server_process import TOKEN, start_server, stop_server


def test_orbit_job_frames_and_archive(client):
    job = client.submit_job("helix", orbit={"frames": 6}, width=80, height=60, format="png", shadows=True)
    assert job["state"] in ("queued", "running", "done") and job["frames_total"] == 6
    seen = []
    final = client.wait_job(job["id"], progress=lambda j: seen.append(j["frames_done"]))
    assert final["state"] == "done" and final["frames_done"] == 6 and final["progress"] == 1.0
    assert seen == sorted(seen)
    frames = [client.job_frame(job["id"], n) for n in range(6)]
    images = [decoded(f, "PNG") for f in frames]
    assert all(image.size == (80, 60) for image in images)
    assert len({image.tobytes() for image in images}) > 1  # the camera moved
    with tarfile.open(fileobj=io.BytesIO(client.job_archive(job["id"]))) as tar:
        names = tar.getnames()
        assert names == [f"frame_{n:05d}.png" for n in range(6)]
        assert tar.extractfile(names[3]).read() == frames[3]
    assert any(j["id"] == job["id"] for j in client.session.get(client.base + "/api/v1/jobs").json()["jobs"])


def test_camera_list_job(client):
    cams = ["fit", {"position": [0, -80, 0], "target": [20, 0, 0], "up": [0, 0, 1]}]
    job = client.submit_job("straight", cameras=cams, width=50, height=40)
    final = client.wait_job(job["id"])
    assert final["state"] == "done"
    assert decoded(client.job_frame(job["id"], 1), "JPEG").size == (50, 40)


def test_cancel_a_running_job_keeps_whole_frames(client):
    job = client.submit_job("population", orbit={"frames": 40}, width=640, height=480, shadows=True, ao_samples=4,
                            accumulate=4)
    while client.job(job["id"])["frames_done"] < 1:
        time.sleep(0.05)
    cancelled = client.cancel_job(job["id"])
    assert cancelled["state"] == "cancelled"
    time.sleep(1.0)
    final = client.job(job["id"])
    assert final["state"] == "cancelled" and 1 <= final["frames_done"] < 40
    assert decoded(client.job_frame(job["id"], 0), "JPEG").size == (640, 480)
    with pytest.raises(DeError) as e:
        client.job_archive(job["id"])
    assert e.value.status == 409
    assert client.cancel_job(job["id"]) is None  # a finished job is deleted
    with pytest.raises(DeError) as e:
        client.job(job["id"])
    assert e.value.status == 404


@pytest.mark.parametrize("body,status,field", [
    ({"dataset": "helix"}, 400, ""),
    ({"dataset": "helix", "orbit": {"frames": 2}, "cameras": ["fit"]}, 400, ""),
    ({"dataset": "helix", "orbit": {"frames": 0}}, 400, "orbit.frames"),
    ({"dataset": "helix", "orbit": {"frames": 41}}, 413, "orbit.frames"),
    ({"dataset": "helix", "cameras": []}, 400, "cameras"),
    ({"dataset": "helix", "cameras": ["fit", 3]}, 400, "cameras[1]"),
    ({"dataset": "nope", "orbit": {"frames": 2}}, 404, "dataset"),
    ({"dataset": "helix", "orbit": {"frames": 2}, "width": 1500, "height": 1500}, 413, "width"),
])
def test_bad_jobs(client, body, status, field):
    r = client.session.post(client.base + "/api/v1/jobs", json=body)
    assert r.status_code == status, r.text
    assert r.json()["error"]["field"] == field


def test_unknown_job_and_frame(client):
    r = client.session.get(client.base + "/api/v1/jobs/" + "f" * 32)
    assert r.status_code == 404
    job = client.submit_job("straight", orbit={"frames": 1}, width=16, height=16)
    client.wait_job(job["id"])
    r = client.session.get(client.base + f"/api/v1/jobs/{job['id']}/frames/5")
    assert r.status_code == 404 and r.json()["error"]["field"] == "n"


def listed_jobs(client) -> dict:
    return {j["id"]: j for j in client.session.get(client.base + "/api/v1/jobs").json()["jobs"]}


def started(build_dir, data_dir, jobs_dir, **limits):
    proc, port, _ = start_server(build_dir, data_dir, jobs_dir, "--token", TOKEN, **limits)
    return proc, DeClient(f"http://127.0.0.1:{port}", TOKEN, timeout=30)


def test_a_restarted_server_lists_its_done_job_and_serves_its_archive(build_dir, data_dir, tmp_path):
    jobs_dir = tmp_path / "jobs"
    proc, client = started(build_dir, data_dir, jobs_dir)
    try:
        job = client.submit_job("helix", orbit={"frames": 3}, width=40, height=30, format="png")
        assert client.wait_job(job["id"], timeout=60)["state"] == "done"
        archive = client.job_archive(job["id"])
    finally:
        assert stop_server(proc) == 0, proc.stderr.read()

    proc, client = started(build_dir, data_dir, jobs_dir)
    try:
        restored = listed_jobs(client)[job["id"]]
        assert restored["state"] == "done" and restored["frames_done"] == 3 and restored["frames_total"] == 3
        assert restored["dataset"] == "helix"
        assert client.job_archive(job["id"]) == archive
        assert decoded(client.job_frame(job["id"], 2), "PNG").size == (40, 30)
    finally:
        assert stop_server(proc) == 0, proc.stderr.read()


def test_a_killed_servers_job_comes_back_interrupted_and_no_temporaries_stay(build_dir, data_dir, tmp_path):
    jobs_dir = tmp_path / "jobs"
    proc, client = started(build_dir, data_dir, jobs_dir, max_job_frames=200)
    try:
        job = client.submit_job("population", orbit={"frames": 200}, width=64, height=48)
        deadline = time.monotonic() + 60
        while client.job(job["id"])["frames_done"] < 3:
            assert time.monotonic() < deadline, "the job did not start"
            time.sleep(0.02)
    finally:
        proc.kill()  # SIGKILL: nothing is cleaned up, nothing marked interrupted
        proc.wait(timeout=20)
    # What a kill during a write leaves, of both temporary kinds, in case this kill missed one.
    job_dir = jobs_dir / job["id"]
    (job_dir / ".frame_00199.tmp-4242-7.jpg").write_bytes(b"half a frame")
    (job_dir / ".job.json.tmp-Ab12Cd").write_bytes(b"{")

    proc, client = started(build_dir, data_dir, jobs_dir, max_job_frames=200)
    try:
        assert not [p.name for p in jobs_dir.rglob("*") if ".tmp-" in p.name]
        restored = listed_jobs(client)[job["id"]]
        assert restored["state"] == "interrupted"
        assert 3 <= restored["frames_done"] < 200 and restored["frames_total"] == 200
        last = restored["frames_done"] - 1
        assert decoded(client.job_frame(job["id"], last), "JPEG").size == (64, 48)
        with pytest.raises(DeError) as e:
            client.job_frame(job["id"], last + 1)
        assert e.value.status == 404
        with pytest.raises(DeError) as e:
            client.job_archive(job["id"])
        assert e.value.status == 409
        assert client.cancel_job(job["id"]) is None  # an interrupted job is finished: deleted
        assert not job_dir.exists()
    finally:
        assert stop_server(proc) == 0, proc.stderr.read()
