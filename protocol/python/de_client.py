"""A small Python client of de-server: its REST API (protocol/openapi.yaml) over requests, and
its interactive sessions (protocol/session.md) over websocket-client, with frames decoded by Pillow.

    from de_client import DeClient
    c = DeClient("http://127.0.0.1:8080", token="...")
    c.datasets()
    png = c.render("population", width=640, height=480, format="png", shadows=True).image
    job = c.submit_job("helix", orbit={"frames": 36}, format="png")
    c.wait_job(job["id"], progress=lambda j: print(j["frames_done"], "/", j["frames_total"]))

    with c.open_session(dataset="helix", width=640, height=480) as s:
        seq = s.send_camera({"position": [90, 0, 30], "target": [0, 0, 15]})
        for header, image in s.frames():
            if header["seq"] == seq:
                image.save("view.jpg")
                break

Every error of the server becomes a DeError with its HTTP status, the field it names and the
message; a session message it cannot use becomes a SessionError, and the end of a session's socket
a SessionClosed.
"""
from __future__ import annotations

import array
import dataclasses
import io
import json
import sys
import time
from collections.abc import Callable, Iterator
from typing import Any

import requests
import websocket
from PIL import Image


class DeError(Exception):
    """An error answer of the REST API: the HTTP status, the request field it names and why."""

    def __init__(self, status: int, field: str, message: str):
        super().__init__(f"{status}: {message}")
        self.status, self.field, self.message = status, field, message


@dataclasses.dataclass
class RenderResult:
    """The answer of POST /render: the encoded image and what its headers report."""

    image: bytes
    content_type: str
    render_ms: float
    encode_ms: float
    camera: dict
    rays: dict
    color: dict | None = None  # {"by", "lo", "hi"}: what the colour map spans (not for colour by id)


class DeClient:
    """A connection to one de-server: base URL, access token and the timeout of each request."""

    def __init__(self, base_url: str, token: str | None = None, timeout: float = 120):
        self.base = base_url.rstrip("/")
        self.token = token
        self.session = requests.Session()
        if token:
            self.session.headers["Authorization"] = f"Bearer {token}"
        self.timeout = timeout

    # --- plumbing ---
    def _call(self, method: str, path: str, **kw) -> requests.Response:
        r = self.session.request(method, self.base + path, timeout=self.timeout, **kw)
        if r.status_code >= 400:
            try:
                err = r.json()["error"]
                raise DeError(r.status_code, err.get("field", ""), err.get("message", r.text))
            except (ValueError, KeyError, TypeError):
                raise DeError(r.status_code, "", r.text) from None
        return r

    def _json(self, method: str, path: str, **kw) -> Any:
        return self._call(method, path, **kw).json()

    # --- service and data ---
    def health(self) -> dict:
        return self._json("GET", "/api/v1/health")

    def version(self) -> dict:
        return self._json("GET", "/api/v1/version")

    def config(self) -> dict:
        return self._json("GET", "/api/v1/config")

    def metrics(self) -> str:
        return self._call("GET", "/api/v1/metrics").text

    def datasets(self) -> list:
        return self._json("GET", "/api/v1/datasets")["datasets"]

    def dataset(self, name: str) -> dict:
        return self._json("GET", f"/api/v1/datasets/{name}")

    def elements(self, name: str, **query) -> dict:
        """Element statistics: offset, limit, sort, order, min_length, max_length, min/max_scalar_difference,
        box, slab (as element_statistics)."""
        return self._json("GET", f"/api/v1/datasets/{name}/elements", params=query)

    def element_statistics(self, name: str, **query) -> dict:
        """Every element's statistics as columns (id, samples, linear_length, scalar_difference,
        centre_line_length), filtered as elements() is: min_length, max_length, min/max_scalar_difference,
        box ("lo_x,lo_y,lo_z,hi_x,hi_y,hi_z") and slab ("point,normal,thickness", 7 numbers)."""
        return self._json("GET", f"/api/v1/datasets/{name}/element-statistics", params=query)

    def element(self, name: str, element_id: int) -> dict:
        return self._json("GET", f"/api/v1/datasets/{name}/elements/{element_id}")

    # --- rendering ---
    def render(self, dataset: str, **fields) -> RenderResult:
        r = self._call("POST", "/api/v1/render", json={"dataset": dataset, **fields})
        return RenderResult(r.content, r.headers.get("Content-Type", ""), float(r.headers["X-Render-Ms"]),
                            float(r.headers["X-Encode-Ms"]), json.loads(r.headers["X-Camera"]),
                            json.loads(r.headers["X-Rays"]),
                            json.loads(r.headers["X-Color-Range"]) if "X-Color-Range" in r.headers else None)

    def pick(self, dataset: str, x: float, y: float, **fields) -> dict:
        return self._json("POST", "/api/v1/pick", json={"dataset": dataset, "x": x, "y": y, **fields})

    # --- sessions ---
    def create_session(self, **fields) -> dict:
        """Opens a session without connecting to it: its id and links (websocket_url, mjpeg_url, ...)."""
        return self._json("POST", "/api/v1/sessions", json=fields)

    def open_session(self, **fields) -> Session:
        """Opens a session (scene, settings and camera fields) and connects to its WebSocket."""
        return Session(self.create_session(**fields), self.token, self.timeout)

    def close_session(self, session_id: str) -> None:
        self._call("DELETE", f"/api/v1/sessions/{session_id}")

    def send_camera(self, session_id: str, seq: int, camera) -> None:
        """A camera message over REST, for a client that reads the session's MJPEG stream."""
        self._call("POST", f"/api/v1/sessions/{session_id}/camera", json={"seq": seq, "camera": camera})

    # --- jobs ---
    def submit_job(self, dataset: str, **fields) -> dict:
        return self._json("POST", "/api/v1/jobs", json={"dataset": dataset, **fields})

    def job(self, job_id: str) -> dict:
        return self._json("GET", f"/api/v1/jobs/{job_id}")

    def wait_job(self, job_id: str, progress: Callable[[dict], None] | None = None, poll: float = 0.2,
                 timeout: float = 3600) -> dict:
        """Polls until the job is no longer queued or running; returns its final state."""
        deadline = time.monotonic() + timeout
        while True:
            j = self.job(job_id)
            if progress:
                progress(j)
            if j["state"] not in ("queued", "running"):
                return j
            if time.monotonic() > deadline:
                raise TimeoutError(f"job {job_id} still {j['state']} after {timeout} s")
            time.sleep(poll)

    def cancel_job(self, job_id: str) -> dict | None:
        r = self._call("DELETE", f"/api/v1/jobs/{job_id}")
        return r.json() if r.status_code == 200 else None

    def job_frame(self, job_id: str, n: int) -> bytes:
        return self._call("GET", f"/api/v1/jobs/{job_id}/frames/{n}").content

    def job_archive(self, job_id: str) -> bytes:
        return self._call("GET", f"/api/v1/jobs/{job_id}/archive").content


class Frame:
    """One frame of a session: its header (protocol/session.md), its JPEG opened with Pillow
    (size and mode known at once, pixels decoded on first use), and its depth section's values
    (16-bit, row-major: an array of header["depth"]["width"] x ["height"]) when it has one.
    Unpacks as (header, image)."""
    __slots__ = ("header", "image", "depth")

    def __init__(self, header: dict, image: Image.Image, depth: array.array | None = None):
        self.header, self.image, self.depth = header, image, depth

    def __iter__(self):
        return iter((self.header, self.image))


def parse_frame(data: bytes) -> Frame:
    """A binary session message: a 4-byte little-endian header length, the header JSON, the JPEG
    (its `jpeg_bytes`, or to the end from older servers), then the depth section when the header
    has `depth`."""
    n = int.from_bytes(data[:4], "little")
    header = json.loads(data[4:4 + n])
    jpeg_end = 4 + n + header.get("jpeg_bytes", len(data) - 4 - n)
    image = Image.open(io.BytesIO(data[4 + n:jpeg_end]))
    layout, depth = header.get("depth"), None
    if layout:
        section = data[jpeg_end:jpeg_end + layout["bytes"]]
        if len(section) != 2 * layout["width"] * layout["height"] or layout["bytes"] != len(section):
            raise ValueError(f"frame {header.get('frame')}: depth section of {len(section)} bytes for "
                             f"{layout['width']}x{layout['height']} texels")
        depth = array.array("H", section)
        if sys.byteorder == "big":
            depth.byteswap()
    return Frame(header, image, depth)


class SessionError(Exception):
    """An error message of a session: the server could not use a message (the field it names, why)."""

    def __init__(self, field: str, message: str):
        super().__init__(f"{field or 'message'}: {message}")
        self.field, self.message = field, message


class SessionClosed(Exception):
    """The server closed a session's socket: the close code (1001 with the session) and the reason."""

    def __init__(self, code: int | None, reason: str):
        super().__init__(f"session closed ({code}: {reason})")
        self.code, self.reason = code, reason


class Session:
    """A live view: one session's WebSocket, which takes camera, scene and settings messages and
    sends frames and text messages (protocol/session.md). `hello` is the server's first message."""

    def __init__(self, links: dict, token: str | None, timeout: float):
        self.id, self.links, self.timeout = links["id"], links, timeout
        auth = [f"Authorization: Bearer {token}"] if token else []
        self.ws = websocket.create_connection(links["websocket_url"], header=auth, timeout=timeout)
        self.seq = 0
        self.closed: SessionClosed | None = None
        self.hello = self.receive()

    def __enter__(self) -> Session:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def send(self, message: dict) -> None:
        """Sends one client message as JSON."""
        self.ws.send(json.dumps(message))

    def send_camera(self, camera, seq: int | None = None) -> int:
        """Sends a camera ("fit" or {position, target, up, fovy}) with `seq`, by default one more
        than the last; returns the seq sent, which the frames answering it carry."""
        self.seq = self.seq + 1 if seq is None else seq
        self.send({"type": "camera", "seq": self.seq, "camera": camera})
        return self.seq

    def send_scene(self, dataset: str, **fields) -> None:
        """What to show: the data set and any of elements, joints ("gap", "miter", "round"),
        ends ("closed", "open")."""
        self.send({"type": "scene", "dataset": dataset, **fields})

    def send_settings(self, **fields) -> None:
        """Any of width, height, shadows, ao_samples, ..., moving_scale, moving_budget_ms; the rest keep their values."""
        self.send({"type": "settings", **fields})

    def receive(self, timeout: float | None = None) -> Frame | dict:
        """The next message from the server: a Frame, or a text message as a dict. Raises
        SessionClosed once the socket is closed, TimeoutError when nothing comes in time."""
        if self.closed:
            raise SessionClosed(self.closed.code, self.closed.reason)
        self.ws.settimeout(self.timeout if timeout is None else timeout)
        try:
            opcode, data = self.ws.recv_data()
        except websocket.WebSocketTimeoutException:
            raise TimeoutError(f"session {self.id}: nothing received in time") from None
        if opcode == websocket.ABNF.OPCODE_BINARY:
            return parse_frame(data)
        if opcode == websocket.ABNF.OPCODE_CLOSE:
            code = int.from_bytes(data[:2], "big") if len(data) >= 2 else None
            self.closed = SessionClosed(code, data[2:].decode(errors="replace"))
            raise self.closed
        return json.loads(data)

    def frames(self, timeout: float | None = None) -> Iterator[Frame]:
        """The frames as they come, each a (header, image) Frame, until the server closes the
        socket; an error message raises SessionError."""
        while True:
            try:
                message = self.receive(timeout)
            except SessionClosed:
                return
            if isinstance(message, Frame):
                yield message
            elif message.get("type") == "error":
                raise SessionError(message.get("field", ""), message.get("message", ""))

    def close(self) -> None:
        """Closes the session: a close message, after which the server closes the socket and the
        session; frames still on the way are dropped. Nothing to send if the socket is closed."""
        try:
            if not self.closed:
                self.send({"type": "close"})
                while True:
                    self.receive()
        except SessionClosed:
            pass
        finally:
            self.ws.close()
