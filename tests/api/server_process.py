"""Starting and stopping a de-server for the API tests (the fixtures are in conftest.py)."""
import dataclasses
import pathlib
import re
import signal
import subprocess
import sys
import time

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "protocol" / "python"))
from de_client import DeClient  # noqa: E402,F401

TOKEN = "0123456789abcdef0123456789abcdef"
LIMITS = {"max_pixels": 2_000_000, "max_sessions": 6, "max_job_frames": 40, "max_body_bytes": 65536}


@dataclasses.dataclass
class Server:
    proc: subprocess.Popen
    url: str
    port: int
    ws_port: int
    token: str
    data: pathlib.Path
    client: DeClient

    def ws_url(self, session_id: str, token: str | None = None) -> str:
        t = self.token if token is None else token
        return f"ws://127.0.0.1:{self.ws_port}/api/v1/sessions/{session_id}/ws" + (f"?token={t}" if t else "")


def start_server(build_dir: pathlib.Path, data: pathlib.Path, jobs: pathlib.Path, *extra: str, **limits: int):
    """A de-server on free ports with the LIMITS (any of them overridden by keyword):
    (process, HTTP port, WebSocket port)."""
    lim = {**LIMITS, **limits}
    args = [str(build_dir / "bin" / "de-server"), "--data", str(data), "--listen", "127.0.0.1:0", "--ws-port", "0",
            "--jobs-dir", str(jobs), "--max-pixels", str(lim["max_pixels"]), "--max-sessions", str(lim["max_sessions"]),
            "--max-job-frames", str(lim["max_job_frames"]), "--max-body-bytes", str(lim["max_body_bytes"]),
            "--threads", "2", *extra]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        m = re.search(r"http://127\.0\.0\.1:(\d+)/\S* \(WebSocket port (\d+)\)", line)
        if m:
            return proc, int(m.group(1)), int(m.group(2))
        if proc.poll() is not None:
            break
    proc.kill()
    pytest.fail(f"de-server did not start: {proc.stderr.read()}")


def stop_server(proc: subprocess.Popen) -> int:
    proc.send_signal(signal.SIGTERM)
    try:
        return proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()
        return -999
