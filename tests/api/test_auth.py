"""The access rules: token by header, query or cookie; 401 without; WebSocket token and Origin."""
import os

import pytest
import requests
import websocket

from server_process import start_server, stop_server


def test_no_token_wrong_token_and_header_token(server):
    for path in ("/api/v1/datasets", "/api/v1/version", "/api/v1/metrics", "/api/v1/openapi.yaml"):
        r = requests.get(server.url + path)
        assert r.status_code == 401 and r.json()["error"]["field"] == "token", path
    r = requests.get(server.url + "/api/v1/datasets", headers={"Authorization": "Bearer nope"})
    assert r.status_code == 401
    r = requests.get(server.url + "/api/v1/datasets", headers={"Authorization": f"Bearer {server.token}"})
    assert r.status_code == 200


def test_query_token_sets_a_cookie_that_works_alone(server):
    s = requests.Session()
    r = s.get(server.url + f"/api/v1/version?token={server.token}")
    assert r.status_code == 200
    assert "de_token" in s.cookies
    assert s.get(server.url + "/api/v1/version").status_code == 200  # cookie only
    assert requests.get(server.url + "/api/v1/version", cookies={"de_token": "wrong"}).status_code == 401


def test_render_needs_the_token(server):
    r = requests.post(server.url + "/api/v1/render", json={"dataset": "straight"})
    assert r.status_code == 401


def test_websocket_needs_token_and_a_known_origin(server, client):
    sid = client.create_session(dataset="straight", width=64, height=48)["id"]
    with pytest.raises(websocket.WebSocketBadStatusException) as e:
        websocket.create_connection(server.ws_url(sid, token=""), timeout=10)
    assert e.value.status_code == 401
    with pytest.raises(websocket.WebSocketBadStatusException) as e:
        websocket.create_connection(server.ws_url(sid), origin="http://evil.example", timeout=10)
    assert e.value.status_code == 403
    with pytest.raises(websocket.WebSocketBadStatusException) as e:
        websocket.create_connection(server.ws_url("0" * 32), timeout=10)
    assert e.value.status_code == 404
    ws = websocket.create_connection(server.ws_url(sid), origin=f"http://127.0.0.1:{server.port}", timeout=10)
    ws.close()
    client.close_session(sid)


def test_no_auth_server_serves_without_token(build_dir, data_dir, tmp_path):
    proc, port, _ = start_server(build_dir, data_dir, tmp_path / "jobs", "--no-auth")
    try:
        assert requests.get(f"http://127.0.0.1:{port}/api/v1/datasets").status_code == 200
    finally:
        assert stop_server(proc) == 0


def test_token_from_a_file(build_dir, data_dir, tmp_path):
    """--token-file: the token off the command line (ps shows it), its line end dropped; an
    unreadable, empty or malformed file is a usage error naming the file."""
    import subprocess
    token_file = tmp_path / "token"
    token_file.write_text("f" * 32 + "\n")
    proc, port, _ = start_server(build_dir, data_dir, tmp_path / "jobs", "--token-file", str(token_file))
    try:
        url = f"http://127.0.0.1:{port}/api/v1/datasets"
        assert requests.get(url, headers={"Authorization": "Bearer " + "f" * 32}).status_code == 200
        assert requests.get(url, headers={"Authorization": "Bearer " + "e" * 32}).status_code == 401
    finally:
        assert stop_server(proc) == 0
    empty, bad = tmp_path / "empty", tmp_path / "bad"
    empty.write_text("\n")
    bad.write_text("a token with spaces\n")
    big = tmp_path / "big"
    big.write_text("f" * 32 + "\n" + "x" * 5000)
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    # /dev/zero was read without end, a FIFO blocked the start.
    for path, says in ((tmp_path / "missing", "cannot read"), (empty, "no token"), (bad, "--token-file"),
                       ("/dev/zero", "not a regular file"), (fifo, "not a regular file"), (tmp_path, "not a regular file"),
                       (big, "larger than 4096 bytes")):
        r = subprocess.run([str(build_dir / "bin" / "de-server"), "--data", str(data_dir), "--token-file", str(path)],
                           capture_output=True, text=True, timeout=30)
        assert r.returncode == 2 and says in r.stderr, r.stderr
    r = subprocess.run([str(build_dir / "bin" / "de-server"), "--data", str(data_dir), "--token-file", str(token_file),
                        "--token", "x"], capture_output=True, text=True, timeout=30)
    assert r.returncode == 2 and "one of" in r.stderr


def test_public_url_must_be_an_http_url(build_dir, data_dir):
    import subprocess
    for bad in ("ftp://x/", "https://", "https://host/pa th", "https://host/<script>", "https://" + "a" * 3000,
                "https://host:99999/", "https://host:0/", "https://host/a/../b/", "https://host/./", "https://host/.."):
        r = subprocess.run([str(build_dir / "bin" / "de-server"), "--data", str(data_dir), "--public-url", bad],
                           capture_output=True, text=True, timeout=30)
        assert r.returncode == 2 and "--public-url" in r.stderr, bad
    r = subprocess.run([str(build_dir / "bin" / "de-server"), "--data", str(data_dir), "--public-websocket-url", "https://h/x/"],
                       capture_output=True, text=True, timeout=30)
    assert r.returncode == 2 and "needs --public-url" in r.stderr


def test_token_and_no_auth_together_is_a_usage_error(build_dir, data_dir):
    import subprocess
    r = subprocess.run([str(build_dir / "bin" / "de-server"), "--data", str(data_dir), "--no-auth", "--token", "x"],
                       capture_output=True, text=True, timeout=30)
    assert r.returncode == 2 and "--no-auth" in r.stderr
