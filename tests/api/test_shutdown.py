"""SIGTERM: sockets close with a reason, the server exits 0."""
import json
import signal

import websocket

from server_process import TOKEN, start_server
from frames import next_frame, next_message


def test_sigterm_closes_websockets_with_a_reason_and_exits_0(build_dir, data_dir, tmp_path):
    proc, port, ws_port = start_server(build_dir, data_dir, tmp_path / "jobs", "--token", TOKEN)
    import requests
    h = {"Authorization": f"Bearer {TOKEN}"}
    sid = requests.post(f"http://127.0.0.1:{port}/api/v1/sessions", json={"dataset": "straight", "width": 32, "height": 24,
                                                                            "max_accumulation": 1}, headers=h).json()["id"]
    job = requests.post(f"http://127.0.0.1:{port}/api/v1/jobs", headers=h,
                        json={"dataset": "population", "orbit": {"frames": 40}, "width": 320, "height": 240}).json()
    assert job["frames_total"] == 40
    ws = websocket.create_connection(f"ws://127.0.0.1:{ws_port}/api/v1/sessions/{sid}/ws?token={TOKEN}", timeout=30)
    next_message(ws)  # hello
    next_frame(ws)
    proc.send_signal(signal.SIGTERM)
    kind, code, reason = next_message(ws)
    assert kind == "close" and code == 1001 and reason == "server shutting down"
    assert proc.wait(timeout=20) == 0
    out = proc.stdout.read()
    assert "shutting down" in out and "stopped" in out
