"""Bytes an attacker would send: each of these once crashed or exposed the server. Each must get
a 4xx answer naming what is wrong, carry no exception text, and leave the server serving."""
import json
import socket

import requests

from server_process import TOKEN


def raw_http(server, request: bytes) -> bytes:
    """Sends raw request bytes (paths and headers that an HTTP library would escape) and returns
    the whole answer."""
    with socket.create_connection(("127.0.0.1", server.port), timeout=10) as s:
        s.sendall(request)
        chunks = []
        while True:
            data = s.recv(65536)
            if not data:
                break
            chunks.append(data)
            if b"\r\n\r\n" in b"".join(chunks) and b"Content-Length: " in b"".join(chunks):
                head, _, body = b"".join(chunks).partition(b"\r\n\r\n")
                length = int(head.split(b"Content-Length: ")[1].split(b"\r\n")[0])
                if len(body) >= length:
                    break
        return b"".join(chunks)


def status_of(answer: bytes) -> int:
    return int(answer.split(b" ", 2)[1])


def assert_still_serving(server):
    assert requests.get(f"{server.url}/api/v1/health", timeout=10).status_code == 200


def test_invalid_utf8_in_paths_without_a_token(server):
    # These aborted the process: the 404 answer put the raw path into JSON.
    for method, path in (("GET", b"/%ff"), ("POST", b"/%ff"), ("DELETE", b"/x%80"), ("GET", b"/index.html%ff"),
                         ("GET", b"/\xff\xfe")):
        answer = raw_http(server, method.encode() + b" " + path + b" HTTP/1.1\r\nHost: x\r\nConnection: close\r\n"
                                  b"Content-Length: 0\r\n\r\n")
        assert 400 <= status_of(answer) < 500, answer[:200]
        assert b"EXCEPTION_WHAT" not in answer
    assert_still_serving(server)


def test_invalid_utf8_in_names_ids_and_queries(server):
    h = {"Authorization": f"Bearer {TOKEN}"}
    for path in ("/api/v1/datasets/%ff", "/api/v1/datasets/helix/elements/%ff%fe",
                 "/api/v1/datasets/helix/elements?sort=%ff", "/api/v1/datasets/helix/elements?min_length=%ff",
                 "/api/v1/jobs/%ff", "/api/v1/sessions/%ff"):
        r = requests.get(server.url + path, headers=h, timeout=10)
        assert 400 <= r.status_code < 500, (path, r.status_code, r.text)
        assert "EXCEPTION_WHAT" not in r.headers and "json.exception" not in r.text, (path, r.headers)
    assert_still_serving(server)


def test_bodies_nested_deeply_are_refused(client, server):
    # 30,000 levels (under the server's body limit) overflowed the stack when the body was
    # re-serialised; every JSON input is now refused past 64 levels while parsing.
    deep = "[" * 30000 + "]" * 30000
    session = client.create_session(dataset="helix", width=64, height=48)
    h = {"Authorization": f"Bearer {TOKEN}", "Content-Type": "application/json"}
    for path, body in ((f"/api/v1/sessions/{session['id']}/camera", '{"seq": 1, "camera": ' + deep + "}"),
                       (f"/api/v1/sessions/{session['id']}/messages", '{"type": "camera", "seq": 1, "camera": ' + deep + "}"),
                       ("/api/v1/render", '{"dataset": "helix", "camera": ' + deep + "}")):
        r = requests.post(server.url + path, data=body, headers=h, timeout=30)
        assert r.status_code == 400, (path, r.status_code, r.text)
        assert "deeper than 64 levels" in r.json()["error"]["message"]
    client.close_session(session["id"])
    assert_still_serving(server)


def test_numbers_beyond_double_range_name_their_field(server):
    r = requests.post(f"{server.url}/api/v1/render", data='{"dataset": "helix", "width": 1e400}',
                      headers={"Authorization": f"Bearer {TOKEN}"}, timeout=30)
    assert r.status_code == 400, r.text
    assert r.json()["error"]["field"] == "width"
    assert "json.exception" not in r.text and "EXCEPTION_WHAT" not in r.headers


def test_websocket_origin_with_invalid_utf8_is_refused(server, client):
    # This aborted the process on the WebSocket thread.
    session = client.create_session(dataset="helix", width=64, height=48)
    request = (f"GET /api/v1/sessions/{session['id']}/ws HTTP/1.1\r\nHost: 127.0.0.1:{server.ws_port}\r\n"
               f"Upgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
               f"Sec-WebSocket-Version: 13\r\nAuthorization: Bearer {TOKEN}\r\n").encode() + \
        b"Origin: http://evil\xff\r\n\r\n"
    with socket.create_connection(("127.0.0.1", server.ws_port), timeout=10) as s:
        s.sendall(request)
        answer = s.recv(65536)
    assert 400 <= status_of(answer) < 500, answer[:300]
    client.close_session(session["id"])
    assert_still_serving(server)


def test_a_bad_host_header_creates_a_session_with_the_servers_own_host(server):
    # An invalid Host answered 500 yet left the session behind.
    before = len(server.client.session.get(f"{server.url}/api/v1/sessions").json()["sessions"])
    for host in (b"evil\xff", b"a b", b"x\"y", b"[::1"):
        body = b"{}"
        answer = raw_http(server, b"POST /api/v1/sessions HTTP/1.1\r\nHost: " + host + b"\r\nAuthorization: Bearer "
                          + TOKEN.encode() + b"\r\nContent-Type: application/json\r\nContent-Length: 2\r\n"
                          b"Connection: close\r\n\r\n" + body)
        assert status_of(answer) == 201, answer[:300]
        links = json.loads(answer.partition(b"\r\n\r\n")[2])
        assert links["websocket_url"].startswith("ws://127.0.0.1:"), links
        server.client.session.delete(f"{server.url}/api/v1/sessions/{links['id']}")
    assert len(server.client.session.get(f"{server.url}/api/v1/sessions").json()["sessions"]) == before


def test_only_the_servers_token_becomes_the_cookie(server):
    # ?token= was copied into Set-Cookie: attribute injection with a right Authorization header.
    r = requests.get(f"{server.url}/api/v1/version?token=x%3B%20Domain%3Dattacker.example",
                     headers={"Authorization": f"Bearer {TOKEN}"}, timeout=10)
    assert r.status_code == 200
    assert "attacker" not in r.headers.get("Set-Cookie", "")
    assert "Set-Cookie" not in r.headers
    r = requests.get(f"{server.url}/api/v1/version?token={TOKEN}", timeout=10)
    assert r.headers["Set-Cookie"].startswith(f"de_token={TOKEN};")


def test_links_out_of_the_data_folder_are_not_served(build_dir, data_dir, tmp_path):
    from server_process import start_server, stop_server

    data = tmp_path / "data"
    data.mkdir()
    (data / "passwd.dee").symlink_to("/etc/passwd")
    (data / "helix.dee").write_bytes((data_dir / "helix.dee").read_bytes())
    (data / "alias.dee").symlink_to(data / "helix.dee")
    (data / "broken.dee").write_bytes(b"DEE\x00" + b"\x00" * 100)
    (data / "my data.dee").write_bytes((data_dir / "helix.dee").read_bytes())
    proc, port, _ = start_server(build_dir, data, tmp_path / "jobs", "--token", TOKEN)
    try:
        url = f"http://127.0.0.1:{port}"
        auth = {"Authorization": f"Bearer {TOKEN}"}
        listed = requests.get(url + "/api/v1/datasets", headers=auth, timeout=10)
        names = [d["name"] for d in listed.json()["datasets"]]
        assert names == ["alias", "broken", "helix"], names
        assert requests.get(url + "/api/v1/datasets/passwd", headers=auth, timeout=10).status_code == 404
        # Messages name files relative to the data folder.
        assert str(tmp_path) not in listed.text
        r = requests.get(url + "/api/v1/datasets/broken", headers=auth, timeout=10)
        assert r.status_code == 422 and "broken.dee" in r.text and str(tmp_path) not in r.text, r.text
    finally:
        assert stop_server(proc) == 0
    # Each file not served says so once in the log (they were skipped without a word).
    log = proc.stderr.read()
    assert log.count("not serving 'passwd.dee': not a regular file in the data folder") == 1, log
    assert log.count("not serving 'my data.dee': a data set's name") == 1, log


def test_a_data_file_replaced_while_served_is_served_as_its_new_version(build_dir, data_dir, tmp_path):
    from server_process import start_server, stop_server

    data = tmp_path / "data"
    data.mkdir()
    target = data / "changing.dee"
    target.write_bytes((data_dir / "helix.dee").read_bytes())
    proc, port, _ = start_server(build_dir, data, tmp_path / "jobs", "--token", TOKEN)
    url = f"http://127.0.0.1:{port}"
    auth = {"Authorization": f"Bearer {TOKEN}"}

    def elements():
        r = requests.get(url + "/api/v1/datasets/changing/elements?limit=1000", headers=auth, timeout=10)
        assert r.status_code == 200, r.text
        return r.json()["total"]

    def render_ok():
        r = requests.post(url + "/api/v1/render", json={"dataset": "changing", "width": 64, "height": 48}, headers=auth,
                          timeout=30)
        return r.status_code

    try:
        helix = elements()
        assert render_ok() == 200
        # Replaced by rename: once served the old content for ever.
        (data / "new.tmp").write_bytes((data_dir / "population.dee").read_bytes())
        (data / "new.tmp").rename(target)
        assert elements() == 200 != helix
        assert render_ok() == 200
        # Rewritten in place: once answered 422 on elements while renders showed the old scene.
        with open(target, "r+b") as f:
            f.truncate(0)
            f.write((data_dir / "straight.dee").read_bytes())
        straight = elements()
        assert straight not in (200,)
        assert render_ok() == 200
        r = requests.get(url + "/api/v1/datasets/changing", headers=auth, timeout=10)
        assert r.json()["elements"] == straight
    finally:
        assert stop_server(proc) == 0


FAR = {"position": [1e30, 1e30, 1e30], "target": [0, 0, 0]}


def test_a_camera_beyond_what_rays_hold_is_refused_everywhere(server, client):
    """A camera at 1e30 (anything beyond about 1.8e18 from the scene) ended de-server with
    SIGABRT, Embree's ray.valid() assertion: in REST renders, picks, session camera messages and
    job camera lists alike. Cameras are bounded to ±1e12 cells where they are parsed."""
    auth = {"Authorization": f"Bearer {TOKEN}"}
    for path, body in (("/api/v1/render", {"dataset": "helix", "width": 32, "height": 32, "camera": FAR}),
                       ("/api/v1/pick", {"dataset": "helix", "width": 32, "height": 32, "x": 16, "y": 16, "camera": FAR}),
                       ("/api/v1/jobs", {"dataset": "helix", "width": 32, "height": 32, "cameras": [FAR]}),
                       ("/api/v1/render", {"dataset": "helix", "width": 32, "height": 32,
                                           "camera": {"position": [0, 0, 10], "target": [0, 0, 0], "up": [1e300, 0, 0]}}),
                       ("/api/v1/render", {"dataset": "helix", "width": 32, "height": 32,
                                           "clip": {"point": [1e30, 0, 0], "normal": [1, 0, 0]}})):
        r = requests.post(server.url + path, json=body, headers=auth, timeout=30)
        assert r.status_code == 400, (path, r.status_code, r.text)
        assert r.json()["error"]["field"].startswith(("camera", "cameras", "clip")), r.text
        assert_still_serving(server)
    # Within the bound a far camera renders (the scene is a dot, or nothing).
    near_far = {"position": [1e11, 1e11, 1e11], "target": [0, 0, 0]}
    assert client.render("helix", width=32, height=32, camera=near_far).image[:2] == b"\xff\xd8"
    assert client.pick("helix", 16, 16, width=32, height=32, camera=near_far)["hit"] in (True, False)
    with client.open_session(dataset="helix", width=32, height=32) as s:
        s.send({"type": "camera", "seq": 1, "camera": FAR})
        message = s.receive(timeout=30)
        while not isinstance(message, dict):  # the first (fitted) frame may come first
            message = s.receive(timeout=30)
        assert message["type"] == "error" and message["field"].startswith("camera"), message
    assert_still_serving(server)


def test_error_messages_keep_text_after_a_nul_byte(server):
    """A NUL byte from outside ended the error message there (what() is a C string)."""
    r = requests.post(server.url + "/api/v1/render", json={"dataset": "he\u0000lix-and-more"},
                      headers={"Authorization": f"Bearer {TOKEN}"}, timeout=10)
    assert r.status_code == 404 and "lix-and-more" in r.json()["error"]["message"], r.text


def test_a_huge_camera_seq_is_refused_and_a_new_client_counts_afresh(server, client):
    """A seq of 2^63 - 1 locked its own session: every later camera was older. seq is bounded to
    the integers a browser holds exactly (2^53 - 1), and a client that takes over starts afresh."""
    from de_client import Session
    links = client.create_session(dataset="helix", width=32, height=32, max_accumulation=1)
    first = Session(links, client.token, 30)
    try:
        first.send({"type": "camera", "seq": 2 ** 63 - 1, "camera": "fit"})
        message = first.receive(timeout=30)
        while not isinstance(message, dict) or message.get("type") != "error":
            message = first.receive(timeout=30)
        assert message["field"] == "seq", message
        first.send({"type": "camera", "seq": 2 ** 53 - 1, "camera": "fit"})  # taken: the largest there is
        second = Session(links, client.token, 30)  # takes over: its seq 1 is new again
        second.send({"type": "camera", "seq": 1, "camera": {"position": [0, -60, 5], "target": [0, 0, 5], "up": [0, 0, 1]}})
        for _ in range(10):
            message = second.receive(timeout=30)
            if not isinstance(message, dict) and message.header["seq"] == 1:
                break
        else:
            raise AssertionError("seq 1 was never answered after the take-over")
        second.close()
    finally:
        first.ws.close()
        if client.session.get(server.url + f"/api/v1/sessions/{links['id']}").status_code == 200:
            client.close_session(links["id"])
