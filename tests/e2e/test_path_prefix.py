"""The page under a path prefix, as Open OnDemand's and JupyterHub's proxies serve it
(/rnode/HOST/PORT/): every URL the page uses is relative, so through a proxy that strips the
prefix the data sets load and frames arrive over the WebSocket. The proxy here is a few lines of
Python for plain HTTP (nginx with TLS in front is the deployment's test)."""
import http.server
import threading
import urllib.error
import urllib.request

import pytest

from browser_server import TOKEN, Server, helix_folder

PREFIX = "/rnode/node17/8080"


class PrefixProxy(http.server.ThreadingHTTPServer):
    """Forwards PREFIX/anything to upstream/anything, whole requests and answers."""

    def __init__(self, port, upstream):
        self.upstream = upstream
        super().__init__(("127.0.0.1", port), ProxyHandler)


class ProxyHandler(http.server.BaseHTTPRequestHandler):
    def forward(self):
        if not self.path.startswith(PREFIX + "/"):
            self.send_error(404, "outside the prefix")
            return
        body = self.rfile.read(int(self.headers.get("Content-Length", 0) or 0)) or None
        headers = {k: v for k, v in self.headers.items() if k.lower() in ("authorization", "content-type", "accept")}
        request = urllib.request.Request(self.server.upstream + self.path[len(PREFIX):], data=body, headers=headers,
                                         method=self.command)
        try:
            with urllib.request.urlopen(request, timeout=30) as answer:
                status, answer_headers, payload = answer.status, answer.headers, answer.read()
        except urllib.error.HTTPError as e:
            status, answer_headers, payload = e.code, e.headers, e.read()
        self.send_response(status)
        for k, v in answer_headers.items():
            if k.lower() in ("content-type", "x-camera"):
                self.send_header(k, v)
        self.send_header("Content-Length", str(len(payload)))
        self.end_headers()
        self.wfile.write(payload)

    do_GET = do_POST = do_DELETE = forward

    def log_message(self, *args):
        pass


@pytest.fixture()
def prefixed(build_dir, tmp_path):
    data = helix_folder(build_dir, tmp_path / "data")
    proxy = PrefixProxy(0, None)  # bound here, to a port of its own
    proxy_port = proxy.server_address[1]
    server = Server(build_dir, data, tmp_path / "jobs")
    server.args += ["--allow-origin", f"http://127.0.0.1:{proxy_port}"]  # the page's origin is the proxy's
    server.start()
    proxy.upstream = server.url
    threading.Thread(target=proxy.serve_forever, daemon=True).start()
    yield f"http://127.0.0.1:{proxy_port}{PREFIX}/"
    proxy.shutdown()
    server.stop()


def test_the_page_works_under_a_path_prefix(page, prefixed):
    page.goto(f"{prefixed}?token={TOKEN}#ds=helix")
    page.wait_for_function("Number(document.querySelector('#view').dataset.frames || 0) > 0", timeout=20000)
    assert "helix" in page.eval_on_selector("#dataset", "s => [...s.options].map(o => o.value).join(',')")
    page.wait_for_function("document.querySelector('#status').innerText.includes('WebSocket')", timeout=10000)
