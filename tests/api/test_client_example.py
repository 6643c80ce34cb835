"""The Python client's example: an orbit of one element to numbered PNGs through a batch job."""
import subprocess
import sys

from frames import decoded
from server_process import REPO


def test_render_orbit_example_writes_numbered_pngs(server, tmp_path):
    out = tmp_path / "orbit"
    r = subprocess.run([sys.executable, str(REPO / "protocol" / "examples" / "render_orbit.py"), "--url", server.url,
                        "--token", server.token, "--dataset", "helix", "--element", "1", "--frames", "4",
                        "--size", "64x48", "--out", str(out)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    files = sorted(p.name for p in out.iterdir())
    assert files == [f"frame_{n:05d}.png" for n in range(4)]
    assert all(decoded((out / f).read_bytes(), "PNG").size == (64, 48) for f in files)


def test_render_orbit_example_reports_server_errors(server, tmp_path):
    r = subprocess.run([sys.executable, str(REPO / "protocol" / "examples" / "render_orbit.py"), "--url", server.url,
                        "--token", server.token, "--dataset", "nope", "--out", str(tmp_path / "x")],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 1 and "no data set named 'nope'" in r.stderr and "field: dataset" in r.stderr
