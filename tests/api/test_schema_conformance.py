"""Schema-driven requests (schemathesis) against a server of its own: every operation of
protocol/openapi.yaml (but the never-ending MJPEG stream) with 50 generated requests, checking
that no response is a server error, that every status is documented, and that each response
matches its schema. Its --max-pixels is small, so that generated renders stay cheap."""
import pathlib
import subprocess
import sys

from server_process import TOKEN, start_server, stop_server

SCHEMATHESIS = pathlib.Path(sys.executable).parent / "schemathesis"


def test_every_operation_conforms_to_the_spec(build_dir, data_dir, tmp_path):
    proc, port, _ = start_server(build_dir, data_dir, tmp_path / "jobs", "--token", TOKEN, max_pixels=20000)
    url = f"http://127.0.0.1:{port}"
    try:
        res = subprocess.run(
            [str(SCHEMATHESIS), "run", f"{url}/api/v1/openapi.yaml", "--url", url,
             "-H", f"Authorization: Bearer {TOKEN}", "--max-examples", "50", "--seed", "20261215",
             "--checks", "not_a_server_error,status_code_conformance,response_schema_conformance",
             "--continue-on-failure", "--report-dir", str(tmp_path / "report"),
             # An MJPEG stream does not end while its session lives: a stateful sequence that
             # creates a session (camera positions are bounded in the spec, so it does) and
             # opens its stream would wait for ever. test_sessions.py drives the streams.
             "--exclude-path-regex", "mjpeg$", "--request-timeout", "60"],
            capture_output=True, text=True, timeout=900, cwd=tmp_path)
    finally:
        assert stop_server(proc) == 0
    failures = res.stdout[res.stdout.find("FAILURES"):] if "FAILURES" in res.stdout else res.stdout[-3000:]
    assert res.returncode == 0, failures
