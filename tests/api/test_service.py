"""Service routes, the OpenAPI spec against the server's own route table, and metrics."""
import re
import subprocess

import requests
import yaml

from server_process import REPO


def test_health_needs_no_token(server):
    r = requests.get(server.url + "/api/v1/health")
    assert r.status_code == 200 and r.json() == {"status": "ok"}


def test_version_and_config(client, server):
    v = client.version()
    assert v["name"] == "de-server" and v["api"] == "v1" and re.fullmatch(r"\d+\.\d+\.\d+", v["version"])
    c = client.config()
    assert c["websocket_port"] == server.ws_port
    assert c["websocket_path"] == "/api/v1/sessions/{id}/ws"
    assert c["limits"]["max_pixels"] == 2_000_000 and c["limits"]["max_sessions"] == 6


def test_served_spec_is_the_protocol_file(client, server):
    r = client.session.get(server.url + "/api/v1/openapi.yaml")
    assert r.status_code == 200
    assert r.text == (REPO / "protocol" / "openapi.yaml").read_text()


def test_the_spec_is_valid_openapi():
    from openapi_spec_validator import validate
    validate(yaml.safe_load((REPO / "protocol" / "openapi.yaml").read_text()))


def test_every_route_is_in_the_spec_and_every_spec_route_is_served(build_dir):
    spec = yaml.safe_load((REPO / "protocol" / "openapi.yaml").read_text())
    documented = {(m.upper(), p) for p, item in spec["paths"].items() for m in item if m in ("get", "post", "delete", "put", "patch")}
    out = subprocess.run([str(build_dir / "server" / "de-server"), "--list-routes"], capture_output=True, text=True, check=True)
    served = {tuple(line.split(" ", 1)) for line in out.stdout.splitlines()}
    assert served == documented, f"only served: {served - documented}; only documented: {documented - served}"
    # The one public route is the one the spec exempts from security.
    public = {p for p, item in spec["paths"].items() for m, op in item.items() if isinstance(op, dict) and op.get("security") == []}
    assert public == {"/api/v1/health"}


def test_unknown_route_is_a_json_404(client, server):
    r = client.session.get(server.url + "/api/v1/nothing-here")
    assert r.status_code == 404 and "no route" in r.json()["error"]["message"]


def test_metrics_are_prometheus_text_and_count_frames(client):
    before = client.metrics()
    client.render("straight", width=64, height=48)
    after = client.metrics()

    def value(text, name):
        m = re.search(rf"^{re.escape(name)} (\S+)$", text, re.M)
        assert m, f"{name} missing"
        return float(m.group(1))

    assert value(after, 'de_frames_total{kind="rest"}') == value(before, 'de_frames_total{kind="rest"}') + 1
    assert value(after, 'de_rays_total{kind="primary"}') >= value(before, 'de_rays_total{kind="primary"}') + 64 * 48
    assert value(after, "de_render_milliseconds_count") == value(before, "de_render_milliseconds_count") + 1
    assert value(after, 'de_render_milliseconds_bucket{le="+Inf"}') == value(after, "de_render_milliseconds_count")
    for gauge in ("de_sessions", "de_scene_cache_bytes", "de_websocket_connections"):
        value(after, gauge)
    assert value(after, "de_scene_cache_bytes") > 0
    for line in after.splitlines():  # every line is a comment or "name{labels} number"
        assert line.startswith("# ") or re.fullmatch(r"[a-z_]+(\{[^}]*\})? [-+0-9.eE]+|[a-z_]+(\{[^}]*\})? \+?Inf", line), line
