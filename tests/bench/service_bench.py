"""What the service benchmarks share: a de-server started on free ports over built-in scenes,
and percentiles of measured samples."""
import contextlib
import os
import pathlib
import re
import signal
import statistics
import subprocess
import sys
import tempfile

REPO = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "protocol" / "python"))


def percentile(values, q):
    """The q-quantile (0..1) of values, interpolated between order statistics as numpy and R's
    default (type 7) do; NaN for no values."""
    if not values:
        return float("nan")
    if len(values) == 1:
        return float(values[0])
    cuts = statistics.quantiles(values, n=1000, method="inclusive")  # cut k is the quantile k/1000
    k = round(q * 1000)
    return float(min(values) if k <= 0 else max(values) if k >= 1000 else cuts[k - 1])


@contextlib.contextmanager
def server_under_test(scenes=("helix",), *extra_args):
    """A de-server of BUILD_DIR (build/) on free ports over a fresh folder holding the named
    built-in scenes (a name, or (data set name, [de-scene make arguments])), serving the page;
    yields (process, base URL, token) and stops it with SIGTERM afterwards."""
    build = pathlib.Path(os.environ.get("BUILD_DIR", REPO / "build"))
    token = "b" * 32
    with tempfile.TemporaryDirectory() as tmp:
        data = pathlib.Path(tmp)
        for scene in scenes:
            name, make = (scene, [scene]) if isinstance(scene, str) else scene
            subprocess.run([str(build / "bin" / "de-scene"), "make", *make, "-o", str(data / f"{name}.dee")],
                           check=True, capture_output=True)
        proc = subprocess.Popen([str(build / "bin" / "de-server"), "--data", str(data), "--listen", "127.0.0.1:0",
                                 "--ws-port", "0", "--token", token, "--jobs-dir", str(data / "jobs"),
                                 "--web", str(REPO / "web"), "--vendor", str(build / "web-vendor"), *extra_args],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            url = None
            for line in proc.stdout:
                m = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
                if m:
                    url = f"http://127.0.0.1:{m.group(1)}"
                    break
            if not url:
                sys.exit("de-server did not start: " + proc.stderr.read())
            yield proc, url, token
        finally:
            proc.send_signal(signal.SIGTERM)
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                proc.kill()
