"""Shared fixtures for the API tests: a real de-server started once on free ports over a small
data folder (the built-in helix, straight and population scenes, plus one corrupt file), with low
limits so the limit tests are cheap; stopped with SIGTERM at the end, which must exit 0. The
process helpers are in server_process.py."""
import os
import pathlib
import subprocess

import pytest

from server_process import TOKEN, DeClient, Server, start_server, stop_server


@pytest.fixture(scope="session")
def data_dir(build_dir, tmp_path_factory) -> pathlib.Path:
    data = tmp_path_factory.mktemp("data")
    for scene in ("helix", "straight", "population"):
        subprocess.run([str(build_dir / "bin" / "de-scene"), "make", scene, "-o", str(data / f"{scene}.dee")],
                       check=True, capture_output=True)
    (data / "broken.dee").write_bytes(b"DEE\x00" + os.urandom(200))
    (data / "notes.txt").write_text("not a data set")
    return data


@pytest.fixture(scope="session")
def server(build_dir, data_dir, tmp_path_factory):
    proc, port, ws_port = start_server(build_dir, data_dir, tmp_path_factory.mktemp("jobs"), "--token", TOKEN)
    url = f"http://127.0.0.1:{port}"
    s = Server(proc, url, port, ws_port, TOKEN, data_dir, DeClient(url, TOKEN))
    yield s
    assert stop_server(proc) == 0, proc.stderr.read()


@pytest.fixture()
def client(server) -> DeClient:
    return server.client
