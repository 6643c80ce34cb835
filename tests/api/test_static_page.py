"""The REST port serves the web page folder (--web): the files without the token (they hold no
data), the API behind it."""
import requests

from server_process import TOKEN, start_server, stop_server


def test_page_files_are_public_and_the_api_is_not(build_dir, data_dir, tmp_path):
    web = tmp_path / "web"
    web.mkdir()
    (web / "index.html").write_text("<!doctype html><title>de</title>")
    (web / "app.js").write_text("export const x = 1;")
    proc, port, _ = start_server(build_dir, data_dir, tmp_path / "jobs", "--token", TOKEN, "--web", str(web))
    try:
        base = f"http://127.0.0.1:{port}"
        r = requests.get(base + "/")
        assert r.status_code == 200 and "<title>de</title>" in r.text
        r = requests.get(base + "/app.js")
        assert r.status_code == 200 and "javascript" in r.headers["Content-Type"]
        assert requests.get(base + "/missing.js").status_code == 404
        assert requests.get(base + "/api/v1/datasets").status_code == 401
    finally:
        assert stop_server(proc) == 0


def test_the_page_names_an_icon_that_is_served(build_dir, data_dir, tmp_path):
    """The page asked for /favicon.ico and got 404: a console error on every load. It names its
    icon, which is served as SVG."""
    import pathlib
    import re
    web = pathlib.Path(__file__).resolve().parents[2] / "web"
    proc, port, _ = start_server(build_dir, data_dir, tmp_path / "jobs", "--token", TOKEN, "--web", str(web))
    try:
        base = f"http://127.0.0.1:{port}"
        page = requests.get(base + "/").text
        link = re.search(r'<link rel="icon" href="([^"]+)" type="image/svg\+xml">', page)
        assert link, "index.html names no icon"
        r = requests.get(base + "/" + link.group(1))
        assert r.status_code == 200 and r.headers["Content-Type"].startswith("image/svg+xml"), r.headers
        assert r.text.lstrip().startswith("<svg")
    finally:
        assert stop_server(proc) == 0
