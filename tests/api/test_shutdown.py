"""SIGTERM: sockets close with a reason, the server exits 0."""
import signal

import pytest

from de_client import DeClient, SessionClosed
from frames import next_frame, open_session
from server_process import TOKEN, start_server


def test_sigterm_closes_websockets_with_a_reason_and_exits_0(build_dir, data_dir, tmp_path):
    proc, port, _ = start_server(build_dir, data_dir, tmp_path / "jobs", "--token", TOKEN)
    client = DeClient(f"http://127.0.0.1:{port}", TOKEN, timeout=30)
    with open_session(client, dataset="straight", width=32, height=24, max_accumulation=1) as s:
        job = client.submit_job("population", orbit={"frames": 40}, width=320, height=240)
        assert job["frames_total"] == 40
        next_frame(s)
        proc.send_signal(signal.SIGTERM)
        with pytest.raises(SessionClosed) as closed:
            s.receive()
        assert closed.value.code == 1001 and closed.value.reason == "server shutting down"
    assert proc.wait(timeout=20) == 0
    out = proc.stdout.read()
    assert "shutting down" in out and "stopped" in out
