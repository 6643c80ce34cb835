"""Starting, stopping and restarting a de-server for the browser tests (fixtures: conftest.py)."""
import os
import pathlib
import re
import signal
import subprocess
import time

from listen_ports import listen_ports

REPO = pathlib.Path(__file__).resolve().parents[2]
TOKEN = "e2e0e2e0e2e0e2e0e2e0e2e0e2e0e2e0"


def helix_folder(build_dir, folder: pathlib.Path) -> pathlib.Path:
    """A new data folder holding the built-in helix, for a server of a test's own."""
    folder.mkdir()
    subprocess.run([str(build_dir / "bin" / "de-scene"), "make", "helix", "-o", str(folder / "helix.dee")], check=True,
                   capture_output=True)
    return folder


class Server:
    def __init__(self, build_dir, data, jobs):
        self.args = [str(build_dir / "bin" / "de-server"), "--data", str(data), "--web", str(REPO / "web"),
                     "--vendor", str(build_dir / "web-vendor"),
                     "--jobs-dir", str(jobs), "--token", TOKEN, "--threads", "2"]
        # Ports 0 at the first start: the kernel picks free ones and the server prints them; a
        # restart takes the same ones again, so that a page open on it reconnects. (Ports picked
        # here beforehand could be taken by another socket before the server binds them.)
        self.port, self.ws_port = 0, 0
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
            m = re.search(r"http://127\.0\.0\.1:(\d+)/\S* \(WebSocket port (\d+)\)", line)
            if m:
                self.port, self.ws_port = int(m.group(1)), int(m.group(2))
                return
            if self.proc.poll() is not None:
                break
        raise RuntimeError("de-server did not start: " + self.proc.stderr.read())

    def stop(self):
        self.proc.send_signal(signal.SIGTERM)
        assert self.proc.wait(timeout=20) == 0


class NginxFront:
    """Debian's nginx in front of a Server with deploy/nginx/de-server.conf (its ports, the
    prefix and a self-signed certificate made here substituted), TLS on one port of its own."""

    def __init__(self, folder: pathlib.Path, prefix: str):
        self.dir, self.prefix, self.port = folder, prefix, listen_ports(1)[0]
        self.dir.mkdir()
        self.proc = None

    @property
    def public_url(self):
        return f"https://127.0.0.1:{self.port}{self.prefix}/"

    def start(self, server: Server):
        d = self.dir
        cert, key = d / "cert.pem", d / "key.pem"
        subprocess.run(["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "1", "-subj", "/CN=127.0.0.1",
                        "-keyout", str(key), "-out", str(cert)], check=True, capture_output=True)
        site = (REPO / "deploy" / "nginx" / "de-server.conf").read_text()
        site = (site.replace("listen 443 ssl;", f"listen 127.0.0.1:{self.port} ssl;")
                .replace("/etc/ssl/certs/de-server.pem", str(cert)).replace("/etc/ssl/private/de-server.key", str(key))
                .replace("^/de(", "^" + self.prefix + "(").replace("location /de/", f"location {self.prefix}/")
                .replace("127.0.0.1:8081", f"127.0.0.1:{server.ws_port}")
                .replace("127.0.0.1:8080/", f"127.0.0.1:{server.port}/"))
        (d / "site.conf").write_text(site)
        temps = "\n".join(f"  {k}_temp_path {d / k};" for k in ("client_body", "proxy", "fastcgi", "uwsgi", "scgi"))
        user = "user root;\n" if os.geteuid() == 0 else ""
        (d / "nginx.conf").write_text(f"""{user}daemon off;
worker_processes 1;
pid {d / 'nginx.pid'};
error_log {d / 'error.log'} warn;
events {{}}
http {{
  access_log off;
{temps}
  include {d / 'site.conf'};
}}
""")
        self.proc = subprocess.Popen(["nginx", "-c", str(d / "nginx.conf"), "-p", str(d)], stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE)
        deadline = time.monotonic() + 10
        while not (d / "nginx.pid").exists() and self.proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        if self.proc.poll() is not None:
            raise RuntimeError("nginx did not start: " + self.proc.stderr.read().decode() + (d / "error.log").read_text())

    def stop(self):
        self.proc.terminate()
        self.proc.wait(timeout=10)


class ThroughNginx:
    """A Server as the browser tests see it, reached through an NginxFront: url is the public one
    (without the final slash, as Server.url); stop and start are the server's."""

    def __init__(self, server: Server, front: NginxFront):
        self.server, self.front = server, front

    @property
    def url(self):
        return self.front.public_url.rstrip("/")

    def stop(self):
        self.server.stop()

    def start(self):
        self.server.start()
