"""Starting, stopping and restarting a de-server for the browser tests (fixtures: conftest.py)."""
import pathlib
import re
import signal
import socket
import subprocess
import time

REPO = pathlib.Path(__file__).resolve().parents[2]
TOKEN = "e2e0e2e0e2e0e2e0e2e0e2e0e2e0e2e0"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def helix_folder(build_dir, folder: pathlib.Path) -> pathlib.Path:
    """A new data folder holding the built-in helix, for a server of a test's own."""
    folder.mkdir()
    subprocess.run([str(build_dir / "bin" / "de-scene"), "make", "helix", "-o", str(folder / "helix.dee")], check=True,
                   capture_output=True)
    return folder


class Server:
    def __init__(self, build_dir, data, jobs):
        self.args = [str(build_dir / "bin" / "de-server"), "--data", str(data), "--web", str(REPO / "web"),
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
