"""Browser tests: a real de-server on fixed free ports (so a restart keeps them) serving web/,
and Playwright driving Debian's chromium. Screenshots of the main states go to
BUILD_DIR/e2e-screenshots for review."""
import os
import pathlib
import re
import signal
import socket
import subprocess
import time

import pytest
from playwright.sync_api import sync_playwright

REPO = pathlib.Path(__file__).resolve().parents[2]
TOKEN = "e2e0e2e0e2e0e2e0e2e0e2e0e2e0e2e0"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="session")
def build_dir() -> pathlib.Path:
    path = pathlib.Path(os.environ.get("DE_BUILD_DIR", REPO / "build"))
    if not (path / "server" / "de-server").exists():
        pytest.fail(f"no de-server in {path}: run deploy/test.sh (or set DE_BUILD_DIR)")
    return path


@pytest.fixture(scope="session")
def shots(build_dir) -> pathlib.Path:
    d = build_dir / "e2e-screenshots"
    d.mkdir(exist_ok=True)
    return d


class Server:
    def __init__(self, build_dir, data, jobs):
        self.args = [str(build_dir / "server" / "de-server"), "--data", str(data), "--web", str(REPO / "web"),
                     "--jobs-dir", str(jobs), "--token", TOKEN, "--threads", "2"]
        self.port, self.ws_port = free_port(), free_port()
        self.proc = None

    @property
    def url(self):
        return f"http://127.0.0.1:{self.port}"

    def start(self):
        self.proc = subprocess.Popen(self.args + ["--listen", f"127.0.0.1:{self.port}", "--ws-port", str(self.ws_port)],
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            line = self.proc.stdout.readline()
            if re.search(r"http://127\.0\.0\.1:\d+/", line):
                return
            if self.proc.poll() is not None:
                break
        raise RuntimeError("de-server did not start: " + self.proc.stderr.read())

    def stop(self):
        self.proc.send_signal(signal.SIGTERM)
        assert self.proc.wait(timeout=20) == 0


@pytest.fixture(scope="session")
def server(build_dir, tmp_path_factory):
    data = tmp_path_factory.mktemp("data")
    for scene in ("helix", "straight", "population"):
        subprocess.run([str(build_dir / "core" / "de-scene"), "make", scene, "-o", str(data / f"{scene}.dee")],
                       check=True, capture_output=True)
    s = Server(build_dir, data, tmp_path_factory.mktemp("jobs"))
    s.start()
    yield s
    s.stop()


@pytest.fixture(scope="session")
def browser():
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path="/usr/bin/chromium", headless=True, args=["--no-sandbox"])
        yield b
        b.close()


@pytest.fixture()
def page(browser):
    context = browser.new_context(viewport={"width": 1100, "height": 700})
    p = context.new_page()
    yield p
    context.close()
