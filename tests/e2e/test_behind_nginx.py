"""The page behind Debian's nginx with TLS, on one port, under an Open OnDemand-style path prefix,
with the nginx configuration of deploy/nginx/ (ports, prefix and certificate substituted) and a
self-signed certificate made here: the data sets load, frames arrive over the WebSocket (wss://
through nginx, not the MJPEG fallback), and the camera follows a drag."""
import os
import pathlib
import re
import subprocess
import time

import pytest

from browser_server import TOKEN, Server, free_port, helix_folder

REPO = pathlib.Path(__file__).resolve().parents[2]
PREFIX = "/rnode/node17/8443"


def nginx_config(tmp, port, http_port, ws_port, cert, key):
    site = (REPO / "deploy" / "nginx" / "de-server.conf").read_text()
    site = (site.replace("listen 443 ssl;", f"listen 127.0.0.1:{port} ssl;")
            .replace("/etc/ssl/certs/de-server.pem", str(cert)).replace("/etc/ssl/private/de-server.key", str(key))
            .replace("^/de(", "^" + PREFIX + "(").replace("location /de/", f"location {PREFIX}/")
            .replace("127.0.0.1:8081", f"127.0.0.1:{ws_port}").replace("127.0.0.1:8080/", f"127.0.0.1:{http_port}/"))
    (tmp / "site.conf").write_text(site)
    temps = "\n".join(f"  {k}_temp_path {tmp / k};" for k in ("client_body", "proxy", "fastcgi", "uwsgi", "scgi"))
    user = "user root;\n" if os.geteuid() == 0 else ""
    (tmp / "nginx.conf").write_text(f"""{user}daemon off;
worker_processes 1;
pid {tmp / 'nginx.pid'};
error_log {tmp / 'error.log'} warn;
events {{}}
http {{
  access_log off;
{temps}
  include {tmp / 'site.conf'};
}}
""")
    return tmp / "nginx.conf"


@pytest.fixture()
def behind_nginx(build_dir, tmp_path):
    data = helix_folder(build_dir, tmp_path / "data")
    cert, key = tmp_path / "cert.pem", tmp_path / "key.pem"
    subprocess.run(["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "1", "-subj", "/CN=127.0.0.1",
                    "-keyout", str(key), "-out", str(cert)], check=True, capture_output=True)
    port = free_port()
    public = f"https://127.0.0.1:{port}{PREFIX}/"
    server = Server(build_dir, data, tmp_path / "jobs")
    server.args += ["--public-url", public]
    server.start()
    conf = nginx_config(tmp_path, port, server.port, server.ws_port, cert, key)
    nginx = subprocess.Popen(["nginx", "-c", str(conf), "-p", str(tmp_path)], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 10
    while not (tmp_path / "nginx.pid").exists() and nginx.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert nginx.poll() is None, nginx.stderr.read().decode() + (tmp_path / "error.log").read_text()
    yield public
    nginx.terminate()
    nginx.wait(timeout=10)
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
