"""Clients that try to take more than their share: bodies beyond the limit however framed, slow
or idle connections, MJPEG streams, renders too big or abandoned, and a stop in the middle of a
long render. Each of these once grew the server's memory, stalled every other client, or kept
the process alive; the server here has small limits so that each case is quick."""
import json
import pathlib
import select
import signal
import socket
import threading
import time

import pytest
import requests

from frames import orbit_camera
from metrics_text import metric, parse_metrics
from server_process import TOKEN, start_server, stop_server

AUTH = {"Authorization": f"Bearer {TOKEN}"}
REQUEST_SECONDS = 2
PER_ADDRESS = 12
MJPEG_STREAMS = 2
WORK_RAYS = 400_000_000


def rss_mb(pid: int, field: str = "VmRSS") -> float:
    for line in pathlib.Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1]) / 1024
    raise AssertionError(f"no {field}")


def reset_peak_rss(pid: int) -> None:
    """Starts VmHWM (the peak resident memory) afresh, so that a buffer freed before we look
    still shows."""
    pathlib.Path(f"/proc/{pid}/clear_refs").write_text("5")


def start(build_dir, data_dir, jobs, *extra):
    proc, port, ws_port = start_server(build_dir, data_dir, jobs, "--token", TOKEN, "--request-seconds", str(REQUEST_SECONDS),
                                       "--max-connections-per-address", str(PER_ADDRESS), "--max-mjpeg-streams",
                                       str(MJPEG_STREAMS), "--max-work-rays", str(WORK_RAYS), *extra)
    return proc, f"http://127.0.0.1:{port}", port


@pytest.fixture(scope="module")
def limited(build_dir, data_dir, tmp_path_factory):
    proc, url, port = start(build_dir, data_dir, tmp_path_factory.mktemp("jobs"))
    yield proc, url, port
    assert stop_server(proc) == 0, proc.stderr.read()


def served(url: str) -> bool:
    """Health answers (the timeout only stops a hung test: a server with no worker left never answers)."""
    return requests.get(url + "/api/v1/health", timeout=10).status_code == 200


def rest_frames(url: str, name: str) -> float:
    """The REST renders' count `name` (de_frames_total, de_frames_abandoned_total) on the metrics page."""
    text = requests.get(url + "/api/v1/metrics", headers=AUTH, timeout=10).text
    return metric(parse_metrics(text), name, kind="rest")


def answer_of(sock: socket.socket, timeout: float = 10) -> bytes:
    sock.settimeout(timeout)
    chunks = []
    try:
        while True:
            data = sock.recv(65536)
            if not data:
                break
            chunks.append(data)
    except (TimeoutError, ConnectionResetError):
        pass
    return b"".join(chunks)


def chunked(sock: socket.socket, head: bytes, total: int, chunk: int = 65536) -> None:
    """Sends a chunked body of `total` bytes after `head`, stopping quietly when the server closes."""
    try:
        sock.sendall(head)
        piece = b"%x\r\n" % chunk + b"x" * chunk + b"\r\n"
        for _ in range(total // chunk):
            sock.sendall(piece)
        sock.sendall(b"0\r\n\r\n")
    except (BrokenPipeError, ConnectionResetError):
        pass


@pytest.mark.parametrize("path, token", [("/", False), ("/api/v1/health", False), ("/api/v1/render", False),
                                         ("/api/v1/render", True)])
def test_a_chunked_body_over_the_limit_is_not_read(limited, path, token):
    # 64 MiB chunked: this once grew the server by its size, before any token check.
    proc, url, port = limited
    reset_peak_rss(proc.pid)
    before = rss_mb(proc.pid)
    with socket.create_connection(("127.0.0.1", port), timeout=10) as s:
        head = (f"POST {path} HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                + (f"Authorization: Bearer {TOKEN}\r\n" if token else "") + "Transfer-Encoding: chunked\r\n\r\n").encode()
        sender = threading.Thread(target=chunked, args=(s, head, 64 << 20))
        sender.start()
        answer = answer_of(s)
        sender.join(timeout=30)
    status = int(answer.split(b" ", 2)[1])
    assert status == (413 if token else 401 if path == "/api/v1/render" else 400), answer[:300]
    assert b'"error"' in answer
    assert rss_mb(proc.pid, "VmHWM") - before < 32, "the body was buffered"
    assert served(url)


def test_a_chunked_body_within_the_limit_is_taken(limited):
    proc, url, port = limited
    body = json.dumps({"dataset": "helix", "width": 64, "height": 48}).encode()
    with socket.create_connection(("127.0.0.1", port), timeout=20) as s:
        s.sendall(f"POST /api/v1/render HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer {TOKEN}\r\n"
                  "Transfer-Encoding: chunked\r\nConnection: close\r\n\r\n".encode()
                  + b"%x\r\n" % len(body) + body + b"\r\n0\r\n\r\n")
        answer = answer_of(s, 30)
    assert answer.startswith(b"HTTP/1.1 200"), answer[:300]
    assert b"image/jpeg" in answer


def test_a_compressed_body_is_refused(limited):
    # cpp-httplib would inflate it without bound.
    _, url, _ = limited
    r = requests.post(url + "/api/v1/render", data=b"\x1f\x8b" + b"\x00" * 100, timeout=10,
                      headers={**AUTH, "Content-Encoding": "gzip", "Content-Type": "application/json"})
    assert r.status_code == 415
    assert r.json()["error"]["field"] == "Content-Encoding"


def test_a_request_sent_a_byte_at_a_time_is_cut_off(limited):
    # Each byte restarted cpp-httplib's read timeout: the connection held a worker for ever.
    _, url, port = limited
    with socket.create_connection(("127.0.0.1", port), timeout=10) as s:
        t0 = time.monotonic()
        closed = False
        for byte in b"GET /api/v1/health HTTP/1.1\r\nHost: x\r\nX-Padding: " + b"a" * 200:
            try:
                s.sendall(bytes([byte]))
            except (BrokenPipeError, ConnectionResetError):
                closed = True
                break
            time.sleep(0.1)
            if time.monotonic() - t0 > REQUEST_SECONDS + 4:
                break
        if not closed:
            s.settimeout(1)
            try:
                closed = s.recv(1024) is not None
            except TimeoutError:
                closed = False
        assert closed, "a request dripping in is still being read"
        assert time.monotonic() - t0 < REQUEST_SECONDS + 4


def test_one_address_cannot_take_every_worker(limited):
    # 150 connections sending a byte every 0.5 s made health take 5-10 s; 1,000 made it time out.
    _, url, port = limited
    held, count = [], 100
    try:
        for _ in range(count):
            s = socket.create_connection(("127.0.0.1", port), timeout=10)
            s.sendall(b"GET /api/v1/health HTTP/1.1\r\n")
            held.append(s)
            time.sleep(0.005)  # within the listen backlog
        # The ones kept may be slow; they do not slow anyone else: another address (127.0.0.2
        # is one, on the loopback) is answered while they are still held.
        for _ in range(5):
            with socket.create_connection(("127.0.0.1", port), timeout=5, source_address=("127.0.0.2", 0)) as c:
                c.sendall(b"GET /api/v1/health HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")
                assert answer_of(c).startswith(b"HTTP/1.1 200")
        still_held = [s for s in held if not select.select([s], [], [], 0)[0]]
        assert still_held, "the other address was answered only after the held connections were cut off"
        # Over the cap: 503 at once. Within it: held until the request deadline, then closed.
        refused = closed = 0
        waiting, deadline = list(held), time.monotonic() + REQUEST_SECONDS + 4
        while waiting and time.monotonic() < deadline:
            readable, _, _ = select.select(waiting, [], [], 0.2)
            for s in readable:
                waiting.remove(s)
                try:
                    answer = s.recv(4096)
                except ConnectionResetError:
                    answer = b""
                refused += answer.startswith(b"HTTP/1.1 503")
                closed += not answer.startswith(b"HTTP/1.1 503")  # cut off at the deadline
        assert refused >= count - 2 * PER_ADDRESS, (refused, closed)
        assert refused + closed == count, (refused, closed)
    finally:
        for s in held:
            s.close()
    assert served(url)


def test_mjpeg_streams_leave_workers_for_the_rest(limited):
    _, url, _ = limited
    sessions = [requests.post(url + "/api/v1/sessions", json={"dataset": "helix", "width": 64, "height": 48},
                              headers=AUTH, timeout=10).json() for _ in range(MJPEG_STREAMS + 1)]
    streams = []
    try:
        for s in sessions[:MJPEG_STREAMS]:
            r = requests.get(url + s["mjpeg_url"], headers=AUTH, stream=True, timeout=10)
            assert r.status_code == 200
            streams.append(r)
        over = requests.get(url + sessions[-1]["mjpeg_url"], headers=AUTH, stream=True, timeout=10)
        assert over.status_code == 429
        assert "MJPEG" in over.json()["error"]["message"]
        assert served(url)
    finally:
        for r in streams:
            r.close()
        for s in sessions:
            requests.delete(url + f"/api/v1/sessions/{s['id']}", headers=AUTH, timeout=10)
    # Closed streams give their places back.
    deadline = time.monotonic() + 15
    s = requests.post(url + "/api/v1/sessions", json={"dataset": "helix", "width": 64, "height": 48},
                      headers=AUTH, timeout=10).json()
    while True:
        r = requests.get(url + s["mjpeg_url"], headers=AUTH, stream=True, timeout=10)
        status = r.status_code
        r.close()
        if status == 200 or time.monotonic() > deadline:
            break
        time.sleep(0.5)
    requests.delete(url + f"/api/v1/sessions/{s['id']}", headers=AUTH, timeout=10)
    assert status == 200


def big_render(width=1024, height=768, ao=128, accumulate=2):
    return {"dataset": "population", "width": width, "height": height, "shadows": True,
            "ao_samples": ao, "accumulate": accumulate}


def test_a_render_over_the_work_limit_is_refused(limited):
    # "ao_samples": 256 with "accumulate": 1024 held the renderer for minutes.
    _, url, _ = limited
    r = requests.post(url + "/api/v1/render", json=big_render(ao=256, accumulate=1024), headers=AUTH, timeout=10)
    assert r.status_code == 413
    assert r.json()["error"]["field"] == "accumulate"
    assert "rays" in r.json()["error"]["message"]
    r = requests.post(url + "/api/v1/jobs", json={**big_render(ao=256, accumulate=64), "orbit": {"frames": 2}},
                      headers=AUTH, timeout=10)
    assert r.status_code == 413
    s = requests.post(url + "/api/v1/sessions", json={"dataset": "helix", "width": 1600, "height": 1200,
                                                      "ao_samples": 256}, headers=AUTH, timeout=10)
    assert s.status_code == 413
    assert s.json()["error"]["field"] == "ao_samples"


def test_a_render_whose_client_went_away_is_abandoned(limited):
    _, url, _ = limited
    before, done_before = rest_frames(url, "de_frames_abandoned_total"), rest_frames(url, "de_frames_total")
    for _ in range(2):  # two abandoned renders, ~10 s of work each if they ran on
        with pytest.raises(requests.exceptions.ReadTimeout):
            requests.post(url + "/api/v1/render", json=big_render(accumulate=3), headers=AUTH, timeout=0.5)
    # Both are stopped (not finished) once the server notices the closed connections.
    deadline = time.monotonic() + 60
    while rest_frames(url, "de_frames_abandoned_total") < before + 2 and time.monotonic() < deadline:
        time.sleep(0.1)
    assert rest_frames(url, "de_frames_abandoned_total") == before + 2
    assert rest_frames(url, "de_frames_total") == done_before
    r = requests.post(url + "/api/v1/render", json={"dataset": "helix", "width": 64, "height": 48}, headers=AUTH, timeout=60)
    assert r.status_code == 200


def test_session_frames_get_in_between_a_long_render(limited):
    import websocket  # websocket-client

    proc, url, port = limited
    config = requests.get(url + "/api/v1/config", headers=AUTH, timeout=10).json()
    s = requests.post(url + "/api/v1/sessions", json={"dataset": "helix", "width": 160, "height": 120},
                      headers=AUTH, timeout=10).json()
    ws = websocket.create_connection(f"ws://127.0.0.1:{config['websocket_port']}{s['websocket_path']}?token={TOKEN}",
                                     timeout=30)
    try:
        def next_frame():
            while True:
                m = ws.recv()
                if isinstance(m, bytes):
                    return

        ws.recv()  # hello
        next_frame()
        body = big_render(width=1200, height=900, accumulate=2)
        long = threading.Thread(target=lambda: requests.post(url + "/api/v1/render", json=body, headers=AUTH, timeout=120))
        long.start()
        time.sleep(1.0)  # the long render is under way
        # Five frames, each answering a camera sent after the last arrived, all come while the
        # long render goes on: none waited for it to finish.
        for seq in range(1, 6):
            ws.send(json.dumps({"type": "camera", "seq": seq, "camera": orbit_camera(seq)}))
            next_frame()
            assert long.is_alive(), f"frame {seq} came only after the long render had finished"
    finally:
        ws.close()
        requests.delete(url + f"/api/v1/sessions/{s['id']}", headers=AUTH, timeout=10)
    long.join(timeout=120)


def test_picks_get_in_between_a_long_render(limited):
    # Picks run on the render thread, as urgent as a view's frames: a click in the page does not
    # wait for a script's long render to finish.
    _, url, _ = limited
    body = big_render(width=1200, height=900, accumulate=2)
    long = threading.Thread(target=lambda: requests.post(url + "/api/v1/render", json=body, headers=AUTH, timeout=120))
    long.start()
    time.sleep(1.0)  # the long render under way
    for x in (10, 30, 50):
        r = requests.post(url + "/api/v1/pick", json={"dataset": "helix", "width": 64, "height": 48, "x": x, "y": 24},
                          headers=AUTH, timeout=60)
        assert r.status_code == 200, r.text
        assert long.is_alive(), f"the pick at x={x} was answered only after the long render had finished"
    long.join(timeout=120)


def test_sigterm_stops_a_long_render_and_the_server(build_dir, data_dir, tmp_path):
    proc, url, _ = start(build_dir, data_dir, tmp_path / "jobs")
    answers = []
    body = big_render(width=1400, height=1000, accumulate=2)  # about 7 s of work
    waiter = threading.Thread(target=lambda: answers.append(requests.post(url + "/api/v1/render", json=body, headers=AUTH,
                                                                          timeout=120)))
    waiter.start()
    time.sleep(1.5)  # the render under way (were it not yet, it would be refused with 503 as well)
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=20) == 0, proc.stderr.read()
    waiter.join(timeout=10)
    # Stopped, not finished: a finished render would have been answered with its image.
    assert answers and answers[0].status_code == 503, answers


def built_with_asan(build_dir) -> bool:
    import mmap
    with open(build_dir / "bin" / "de-server", "rb") as f, mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) as m:
        return m.find(b"__asan_init") >= 0


def test_the_cache_bound_bounds_the_process(build_dir, tmp_path):
    """--cache-mb 64 while 261 renders of different 5,000-element selections grew the process to
    1.5 GB (the cache said 27 MB): scenes built on many HTTP threads left their freed memory in as
    many malloc arenas. Now the arenas are bounded and a dropped scene's memory is given back."""
    if built_with_asan(build_dir):
        pytest.skip("AddressSanitizer's allocator keeps freed memory in quarantine by design")
    import random
    import subprocess
    from concurrent.futures import ThreadPoolExecutor
    data = tmp_path / "data"
    data.mkdir()
    subprocess.run([str(build_dir / "bin" / "de-scene"), "make", "population", "--count", "20000",
                    "-o", str(data / "big.dee")], check=True, capture_output=True)
    proc, port, _ = start_server(build_dir, data, tmp_path / "jobs", "--token", TOKEN, "--cache-mb", "64")
    url = f"http://127.0.0.1:{port}"
    try:
        ids = requests.get(url + "/api/v1/datasets/big/element-statistics", headers=AUTH, timeout=60).json()["id"]
        rng = random.Random(7)
        selections = [sorted(rng.sample(ids, 5000)) for _ in range(64)]

        def render(selection):
            return requests.post(url + "/api/v1/render", json={"dataset": "big", "elements": selection, "width": 64,
                                                              "height": 48}, headers=AUTH, timeout=120).status_code

        with ThreadPoolExecutor(4) as pool:
            assert set(pool.map(render, selections[:4])) == {200}
            warm = rss_mb(proc.pid)  # the data set's statistics and a full cache
            assert set(pool.map(render, selections[4:])) == {200}
        grown = rss_mb(proc.pid) - warm
        cached = metric(parse_metrics(requests.get(url + "/api/v1/metrics", headers=AUTH, timeout=10).text), "de_scene_cache_bytes")
        assert cached <= 64 * 2 ** 20, cached
        # Before: about 700 MB more after 60 further scenes; now within the cache's own size.
        assert grown < 96, f"the process grew by {grown:.0f} MB over 60 scenes of 27 MB with a 64 MB cache"
    finally:
        assert stop_server(proc) == 0
