"""A small Python client of de-server's REST API (protocol/openapi.yaml), over requests.

    from de_client import DeClient
    c = DeClient("http://127.0.0.1:8080", token="...")
    c.datasets()
    png = c.render("population", width=640, height=480, format="png", shadows=True).image
    job = c.submit_job("helix", orbit={"frames": 36}, format="png")
    c.wait_job(job["id"], progress=lambda j: print(j["frames_done"], "/", j["frames_total"]))

Every error of the server becomes a DeError with its HTTP status, the field it names and the
message.
"""
from __future__ import annotations

import dataclasses
import json
import time
from typing import Any, Callable, Optional

import requests


class DeError(Exception):
    def __init__(self, status: int, field: str, message: str):
        super().__init__(f"{status}: {message}")
        self.status, self.field, self.message = status, field, message


@dataclasses.dataclass
class RenderResult:
    image: bytes
    content_type: str
    render_ms: float
    encode_ms: float
    camera: dict
    rays: dict


class DeClient:
    def __init__(self, base_url: str, token: Optional[str] = None, timeout: float = 120):
        self.base = base_url.rstrip("/")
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
        """Element statistics: offset, limit, sort, order, min_length, max_length, min/max_scalar_difference."""
        return self._json("GET", f"/api/v1/datasets/{name}/elements", params=query)

    def element(self, name: str, element_id: int) -> dict:
        return self._json("GET", f"/api/v1/datasets/{name}/elements/{element_id}")

    # --- rendering ---
    def render(self, dataset: str, **fields) -> RenderResult:
        r = self._call("POST", "/api/v1/render", json={"dataset": dataset, **fields})
        return RenderResult(r.content, r.headers.get("Content-Type", ""), float(r.headers["X-Render-Ms"]),
                            float(r.headers["X-Encode-Ms"]), json.loads(r.headers["X-Camera"]),
                            json.loads(r.headers["X-Rays"]))

    def pick(self, dataset: str, x: float, y: float, **fields) -> dict:
        return self._json("POST", "/api/v1/pick", json={"dataset": dataset, "x": x, "y": y, **fields})

    # --- sessions ---
    def create_session(self, **fields) -> dict:
        return self._json("POST", "/api/v1/sessions", json=fields)

    def close_session(self, session_id: str) -> None:
        self._call("DELETE", f"/api/v1/sessions/{session_id}")

    def send_camera(self, session_id: str, seq: int, camera) -> None:
        self._call("POST", f"/api/v1/sessions/{session_id}/camera", json={"seq": seq, "camera": camera})

    # --- jobs ---
    def submit_job(self, dataset: str, **fields) -> dict:
        return self._json("POST", "/api/v1/jobs", json={"dataset": dataset, **fields})

    def job(self, job_id: str) -> dict:
        return self._json("GET", f"/api/v1/jobs/{job_id}")

    def wait_job(self, job_id: str, progress: Optional[Callable[[dict], None]] = None, poll: float = 0.2,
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

    def cancel_job(self, job_id: str) -> Optional[dict]:
        r = self._call("DELETE", f"/api/v1/jobs/{job_id}")
        return r.json() if r.status_code == 200 else None

    def job_frame(self, job_id: str, n: int) -> bytes:
        return self._call("GET", f"/api/v1/jobs/{job_id}/frames/{n}").content

    def job_archive(self, job_id: str) -> bytes:
        return self._call("GET", f"/api/v1/jobs/{job_id}/archive").content
