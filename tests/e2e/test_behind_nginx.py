"""The page behind Debian's nginx with TLS, on one port, under an Open OnDemand-style path prefix,
with the nginx configuration of deploy/nginx/ (ports, prefix and certificate substituted) and a
self-signed certificate made here: the data sets load, frames arrive over the WebSocket (wss://
through nginx, not the MJPEG fallback), and the camera follows a drag."""
import re

import pytest

from browser_server import TOKEN, NginxFront, Server, helix_folder

PREFIX = "/rnode/node17/8443"


@pytest.fixture()
def behind_nginx(build_dir, tmp_path):
    server = Server(build_dir, helix_folder(build_dir, tmp_path / "data"), tmp_path / "jobs")
    front = NginxFront(tmp_path / "nginx", PREFIX)
    server.args += ["--public-url", front.public_url]
    server.start()
    front.start(server)
    yield front.public_url
    front.stop()
    server.stop()


def test_frames_over_wss_through_nginx_under_a_prefix(browser, behind_nginx, shots):
    context = browser.new_context(viewport={"width": 1100, "height": 700}, ignore_https_errors=True)
    page = context.new_page()
    sockets = []
    page.on("websocket", lambda ws: sockets.append(ws.url))
    page.goto(f"{behind_nginx}?token={TOKEN}#ds=helix")
    page.wait_for_function("Number(document.querySelector('#view').dataset.frames || 0) > 0", timeout=20000)
    page.wait_for_function("document.querySelector('#status').innerText.includes('WebSocket')", timeout=10000)
    assert sockets and all(re.match(rf"wss://127\.0\.0\.1:\d+{PREFIX}/api/v1/sessions/[0-9a-f]+/ws", u) for u in sockets), sockets
    n = int(page.eval_on_selector("#view", "c => Number(c.dataset.frames)"))
    box = page.locator("#view").bounding_box()
    page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    page.mouse.down()
    for i in range(10):
        page.mouse.move(box["x"] + box["width"] / 2 + 15 * i, box["y"] + box["height"] / 2)
    page.mouse.up()
    page.wait_for_function(f"Number(document.querySelector('#view').dataset.frames) > {n}", timeout=10000)
    page.screenshot(path=str(shots / "behind-nginx.png"))
    context.close()
