"""Browser tests: a real de-server on the free ports it was given first (a restart keeps them) serving web/,
and Playwright driving Debian's chromium. Every test that takes `server` runs twice: against the
server directly, and through Debian's nginx with TLS under an Open OnDemand-style path prefix
(deploy/nginx/de-server.conf; the server told its --public-url). Screenshots of the main states
go to BUILD_DIR/e2e-screenshots for review."""
import pathlib
import subprocess

import pytest
from playwright.sync_api import sync_playwright

from browser_server import NginxFront, Server, ThroughNginx


@pytest.fixture(scope="session")
def shots(build_dir) -> pathlib.Path:
    d = build_dir / "e2e-screenshots"
    d.mkdir(exist_ok=True)
    return d


@pytest.fixture(scope="session", params=["direct", "nginx"])
def server(request, build_dir, tmp_path_factory):
    data = tmp_path_factory.mktemp("data")
    for scene in ("helix", "straight", "population"):
        subprocess.run([str(build_dir / "bin" / "de-scene"), "make", scene, "-o", str(data / f"{scene}.dee")],
                       check=True, capture_output=True)
    s = Server(build_dir, data, tmp_path_factory.mktemp("jobs"))
    if request.param == "direct":
        s.start()
        yield s
        s.stop()
        return
    front = NginxFront(tmp_path_factory.mktemp("nginx") / "front", "/rnode/node17/8443")
    s.args += ["--public-url", front.public_url]
    s.start()
    front.start(s)
    yield ThroughNginx(s, front)
    front.stop()
    s.stop()


@pytest.fixture(scope="session")
def browser():
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path="/usr/bin/chromium", headless=True, args=["--no-sandbox"])
        yield b
        b.close()


@pytest.fixture()
def page(browser):
    context = browser.new_context(viewport={"width": 1460, "height": 700}, ignore_https_errors=True)  # the view 770 px wide between the panels
    p = context.new_page()
    # Console lines show in the test's output (-rA, or on failure); an uncaught error, a broken
    # import among them, fails the test even where the page still looks alive.
    uncaught, missing = [], []
    p.on("console", lambda m: print(f"console.{m.type}: {m.text} ({m.location.get('url', '')})"))
    p.on("pageerror", lambda e: uncaught.append(str(e)))
    # A file of the page's own that is not there (the icon once was: a 404 on every load) fails
    # the test too; the API's 404s are answers to what the user asked.
    p.on("response", lambda r: missing.append(r.url) if r.status == 404 and "/api/" not in r.url else None)
    yield p
    context.close()
    assert not uncaught, f"uncaught errors in the page: {uncaught}"
    assert not missing, f"the page asked for files that are not served: {missing}"
