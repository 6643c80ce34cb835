"""The WebSocket port against hostile clients, with the server's default limits: a connection that
never sends its upgrade request is closed after the handshake timeout (10 s), one address may hold
at most 32 connections and all addresses together 256 (the ones over a cap get a 503 at once), a
client that sends messages without reading their answers is closed before its queue can grow the
server (and told why, if it reads at last), and out of descriptors the accept loop waits instead of
spinning. These tests start their own de-server, so that the connections, sessions and memory
they measure are theirs alone. Several loopback addresses (127.0.0.x) stand for several clients."""
import json
import mmap
import os
import resource
import select
import socket
import threading
import time

import pytest
import requests
import websocket

from metrics_text import metric, parse_metrics
from server_process import TOKEN, DeClient, Server, start_server, stop_server

HANDSHAKE_TIMEOUT = 10  # seconds: WebSocketServer::Options' defaults
PER_ADDRESS = 32
TOTAL = 256


@pytest.fixture(scope="module")
def own_server(build_dir, data_dir, tmp_path_factory):
    # Under AddressSanitizer freed memory waits in a quarantine (256 MB by default) that would
    # count as growth; a small one keeps the memory test about the server's own holdings.
    with pytest.MonkeyPatch.context() as env:
        env.setenv("ASAN_OPTIONS", ":".join(filter(None, [os.environ.get("ASAN_OPTIONS"), "quarantine_size_mb=16"])))
        proc, port, ws_port = start_server(build_dir, data_dir, tmp_path_factory.mktemp("jobs"), "--token", TOKEN)
    url = f"http://127.0.0.1:{port}"
    s = Server(proc, url, port, ws_port, TOKEN, data_dir, DeClient(url, TOKEN))
    yield s
    assert stop_server(proc) == 0, proc.stderr.read()


def ws_connections(server) -> float:
    return metric(parse_metrics(server.client.metrics()), "de_websocket_connections")


def wait_for_connections(server, n: int, timeout: float = 15) -> None:
    """Waits until the server counts `n` WebSocket connections (earlier tests' have gone)."""
    deadline = time.monotonic() + timeout
    while ws_connections(server) != n:
        assert time.monotonic() < deadline, f"{ws_connections(server)} WebSocket connections, expected {n}"
        time.sleep(0.1)


def raw_connection(server, source: str = "127.0.0.1", timeout: float = 10) -> socket.socket:
    """A TCP connection to the WebSocket port from the loopback address `source`."""
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    s.bind((source, 0))
    s.settimeout(timeout)
    s.connect(("127.0.0.1", server.ws_port))
    return s


def upgrade_request(server, session_id: str) -> bytes:
    return (f"GET /api/v1/sessions/{session_id}/ws HTTP/1.1\r\nHost: 127.0.0.1:{server.ws_port}\r\n"
            f"Upgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
            f"Sec-WebSocket-Version: 13\r\nAuthorization: Bearer {TOKEN}\r\n\r\n").encode()


def closed_without_data(s: socket.socket) -> bool:
    """Whether the server has closed `s` (end of stream or reset) without sending anything;
    blocks up to the socket's timeout, False when it is still open then."""
    try:
        data = s.recv(65536)
    except TimeoutError:
        return False
    except ConnectionResetError:
        return True
    assert data == b"", f"the server answered {data[:200]!r}"
    return True


def read_answer(s: socket.socket) -> bytes:
    """All the server sends until it closes `s` (a reset after the answer ends it too)."""
    answer = b""
    try:
        while chunk := s.recv(65536):
            answer += chunk
    except ConnectionResetError:
        pass
    return answer


def assert_refused(answer: bytes) -> str:
    """`answer` is an HTTP 503 with a JSON error body; its message."""
    head, _, body = answer.partition(b"\r\n\r\n")
    assert head.startswith(b"HTTP/1.1 503"), answer[:300]
    assert b"application/json" in head.lower(), head
    return json.loads(body)["error"]["message"]


def refused_at_once(sockets: list[socket.socket], wait: float = 3) -> set[int]:
    """The indices of the sockets the server answers (or closes) within `wait` seconds, each
    answer checked to be a 503; the others are left open and unread."""
    refused = set()
    deadline = time.monotonic() + wait
    while (left := deadline - time.monotonic()) > 0:
        pending = [s for i, s in enumerate(sockets) if i not in refused]
        readable, _, _ = select.select(pending, [], [], left)
        for s in readable:
            assert_refused(read_answer(s))
            refused.add(sockets.index(s))
    return refused


def open_session_from(server, source: str):
    """A WebSocket session of its own, connected from the loopback address `source`: (id, socket)."""
    links = server.client.create_session(dataset="straight", width=64, height=48)
    ws = websocket.create_connection(server.ws_url(links["id"]), socket=raw_connection(server, source), timeout=10)
    hello = json.loads(ws.recv())
    assert hello == {"type": "hello", "session": links["id"]}
    return links["id"], ws


def test_connections_that_never_upgrade_are_closed_after_the_handshake_timeout(own_server):
    # Such connections were kept forever: enough of them used up the server's descriptors.
    wait_for_connections(own_server, 0)
    quiet = raw_connection(own_server, timeout=HANDSHAKE_TIMEOUT + 5)
    slow = raw_connection(own_server, timeout=HANDSHAKE_TIMEOUT + 5)
    stop = threading.Event()

    def trickle():  # a request that never ends: one byte of a header every half second
        try:
            slow.sendall(b"GET /api/v1/sessions/0/ws HTTP/1.1\r\nX-Slow: ")
            while not stop.wait(0.5):
                slow.sendall(b"a")
        except OSError:  # closed by the server
            pass

    writer = threading.Thread(target=trickle)
    writer.start()
    try:
        start = time.monotonic()
        assert closed_without_data(quiet), "a connection that sends nothing is still open"
        quiet_s = time.monotonic() - start
        assert closed_without_data(slow), "a connection that trickles its request is still open"
        slow_s = time.monotonic() - start
    finally:
        stop.set()
        writer.join()
        quiet.close()
        slow.close()
    for seconds in (quiet_s, slow_s):
        assert HANDSHAKE_TIMEOUT - 2 < seconds < HANDSHAKE_TIMEOUT + 3, f"closed after {seconds:.1f} s"
    wait_for_connections(own_server, 0)


def test_one_address_cannot_hold_every_connection(own_server):
    wait_for_connections(own_server, 0)
    held = [raw_connection(own_server) for _ in range(PER_ADDRESS + 8)]
    session_id, ws = None, None
    try:
        # The ones over the per-address cap are answered at once; the others wait for their request.
        assert refused_at_once(held) == set(range(PER_ADDRESS, PER_ADDRESS + 8))
        assert ws_connections(own_server) == PER_ADDRESS
        # That address cannot open a session now, but another one can.
        links = own_server.client.create_session(dataset="straight", width=64, height=48)
        with pytest.raises(websocket.WebSocketBadStatusException) as refused:
            websocket.create_connection(own_server.ws_url(links["id"]), timeout=10)
        assert refused.value.status_code == 503
        own_server.client.close_session(links["id"])
        session_id, ws = open_session_from(own_server, "127.0.0.2")
        assert ws_connections(own_server) == PER_ADDRESS + 1
    finally:
        for s in held:
            s.close()
        if ws:
            ws.close()
        if session_id:
            own_server.client.close_session(session_id)
    wait_for_connections(own_server, 0)


def test_all_addresses_together_are_capped(own_server):
    wait_for_connections(own_server, 0)
    held = [raw_connection(own_server, f"127.0.0.{2 + i // PER_ADDRESS}") for i in range(TOTAL)]
    try:
        assert refused_at_once(held, wait=1) == set()
        assert ws_connections(own_server) == TOTAL
        held.append(raw_connection(own_server, "127.0.0.100"))
        assert refused_at_once(held[TOTAL:]) == {0}
    finally:
        for s in held:
            s.close()
    wait_for_connections(own_server, 0)
    session_id, ws = open_session_from(own_server, "127.0.0.100")  # room again once they are gone
    ws.close()
    own_server.client.close_session(session_id)


def masked_text_frame(payload: bytes) -> bytes:
    """One client-to-server WebSocket text frame (FIN, masked, up to 64 KiB) carrying `payload`."""
    assert len(payload) < 65536
    mask = os.urandom(4)
    key = (mask * (len(payload) // 4 + 1))[:len(payload)]
    masked = (int.from_bytes(payload, "big") ^ int.from_bytes(key, "big")).to_bytes(len(payload), "big")
    return bytes([0x81, 0x80 | 126]) + len(payload).to_bytes(2, "big") + mask + masked


def rss_bytes(proc) -> int:
    for line in (open(f"/proc/{proc.pid}/status").read()).splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) * 1024
    raise AssertionError("no VmRSS")


def test_a_client_that_does_not_read_is_closed_before_it_can_grow_the_server(own_server):
    # Each bad message is answered with an error quoting it; a client that sends them and never
    # reads grew the server by gigabytes within a minute.
    wait_for_connections(own_server, 0)
    growth_bound = 200 * 1024 * 1024
    links = own_server.client.create_session(dataset="straight", width=64, height=48)
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)  # before connecting: a small window
    s.settimeout(10)
    s.connect(("127.0.0.1", own_server.ws_port))
    try:
        s.sendall(upgrade_request(own_server, links["id"]))
        answer = b""
        while b"\r\n\r\n" not in answer:
            answer += s.recv(1)  # byte by byte: read nothing past the upgrade answer
        assert answer.startswith(b"HTTP/1.1 101"), answer
        frame = masked_text_frame(json.dumps({"type": "x" * 60000}).encode())
        base = peak = rss_bytes(own_server.proc)
        closed, sent = False, 0
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and peak - base < growth_bound:
            try:
                s.sendall(frame)
            except (BrokenPipeError, ConnectionResetError):
                closed = True
                break
            sent += 1
            if sent % 16 == 0:
                peak = max(peak, rss_bytes(own_server.proc))
        peak = max(peak, rss_bytes(own_server.proc))
        assert peak - base < growth_bound, f"the server grew by {(peak - base) >> 20} MiB ({sent} messages sent)"
        assert closed, f"still connected after {sent} messages"
    finally:
        s.close()
    assert requests.get(own_server.url + "/api/v1/health", timeout=10).status_code == 200
    wait_for_connections(own_server, 0)  # and the connection is gone
    own_server.client.close_session(links["id"])


def test_a_client_that_reads_late_is_told_why_it_was_closed(own_server):
    # The same client, but it reads once it has sent everything: after the answers already on
    # their way comes the close frame, with the reason.
    wait_for_connections(own_server, 0)
    links = own_server.client.create_session(dataset="straight", width=64, height=48)
    ws = websocket.create_connection(own_server.ws_url(links["id"]), timeout=10,
                                     sockopt=[(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)])
    try:
        assert json.loads(ws.recv())["type"] == "hello"
        bad = json.dumps({"type": "x" * 60000})
        sent = 1000  # 60 MB: more than the queue's 256 messages and the sockets' buffers hold
        for _ in range(sent):
            ws.send(bad)
        answered = 0
        while True:
            opcode, data = ws.recv_data(control_frame=True)
            if opcode == websocket.ABNF.OPCODE_CLOSE:
                break
            if opcode == websocket.ABNF.OPCODE_TEXT:
                assert json.loads(data)["type"] == "error"
                answered += 1
        assert int.from_bytes(data[:2], "big") == 1001
        assert data[2:].decode() == "the client does not read its messages"
        assert answered < sent
    finally:
        ws.shutdown()  # websocket-client answered the close already; its close() would do nothing
    own_server.client.close_session(links["id"])
    wait_for_connections(own_server, 0)


def cpu_seconds(proc) -> float:
    """User and system time the process has used so far."""
    fields = open(f"/proc/{proc.pid}/stat").read().rpartition(")")[2].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def checks_dynamic_types(program) -> bool:
    """Whether `program` was built with UndefinedBehaviorSanitizer's check of objects' types."""
    with open(program, "rb") as f, mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) as image:
        return image.find(b"__ubsan_handle_dynamic_type_cache_miss") >= 0


def test_the_accept_loop_waits_when_out_of_descriptors(build_dir, data_dir, tmp_path_factory):
    # At the descriptor limit every accept failed at once and was retried at once: the I/O thread
    # spun. A server of its own, its limit set just above the descriptors it has open.
    if checks_dynamic_types(build_dir / "bin" / "de-server"):
        pytest.skip("out of descriptors, UndefinedBehaviorSanitizer cannot probe memory (it uses a pipe), "
                    "reports objects of the right type as of a wrong one, and stops the server")
    proc, port, ws_port = start_server(build_dir, data_dir, tmp_path_factory.mktemp("jobs"), "--token", TOKEN)
    url = f"http://127.0.0.1:{port}"
    server = Server(proc, url, port, ws_port, TOKEN, data_dir, DeClient(url, TOKEN))
    limit = resource.prlimit(proc.pid, resource.RLIMIT_NOFILE)
    held = []
    try:
        # Once it serves: its HTTP thread starts after the line start_server waits for, and does
        # not start at the limit.
        assert requests.get(url + "/api/v1/health", timeout=10).status_code == 200
        highest = max(int(fd) for fd in os.listdir(f"/proc/{proc.pid}/fd"))
        resource.prlimit(proc.pid, resource.RLIMIT_NOFILE, (highest + 9, limit[1]))
        # Under the caps (3 addresses, 32 each), over the descriptors: the rest wait in the backlog.
        held = [raw_connection(server, f"127.0.0.{2 + i // PER_ADDRESS}") for i in range(3 * PER_ADDRESS)]
        time.sleep(0.5)
        before = cpu_seconds(proc)
        time.sleep(2)
        used = cpu_seconds(proc) - before
        assert used < 0.3, f"{used:.2f} s of CPU in 2 s while out of descriptors"
    finally:
        for s in held:
            s.close()
        resource.prlimit(proc.pid, resource.RLIMIT_NOFILE, limit)
    try:
        wait_for_connections(server, 0)
        session_id, ws = open_session_from(server, "127.0.0.2")  # accepting again
        ws.close()
        server.client.close_session(session_id)
    finally:
        assert stop_server(proc) == 0, proc.stderr.read()
