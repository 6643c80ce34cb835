"""Service routes, the OpenAPI spec against the server's own route table, and metrics."""
import re
import subprocess

import requests
import yaml

from metrics_text import metric, metric_type, parse_metrics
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
    out = subprocess.run([str(build_dir / "bin" / "de-server"), "--list-routes"], capture_output=True, text=True, check=True)
    served = {tuple(line.split(" ", 1)) for line in out.stdout.splitlines()}
    assert served == documented, f"only served: {served - documented}; only documented: {documented - served}"
    # The one public route is the one the spec exempts from security.
    public = {p for p, item in spec["paths"].items() for m, op in item.items() if isinstance(op, dict) and op.get("security") == []}
    assert public == {"/api/v1/health"}


def test_unknown_route_is_a_json_404(client, server):
    r = client.session.get(server.url + "/api/v1/nothing-here")
    assert r.status_code == 404 and "no route" in r.json()["error"]["message"]


def test_metrics_are_prometheus_text_and_count_frames(client):
    before = parse_metrics(client.metrics())
    client.render("straight", width=64, height=48)
    after = parse_metrics(client.metrics())

    def grew(name, **labels):
        return metric(after, name, **labels) - metric(before, name, **labels)

    assert grew("de_frames_total", kind="rest") == 1
    assert grew("de_rays_total", kind="primary") >= 64 * 48
    assert grew("de_render_milliseconds_count") == 1
    assert metric_type(after, "de_render_milliseconds") == "histogram"
    assert metric(after, "de_render_milliseconds_bucket", le="+Inf") == metric(after, "de_render_milliseconds_count")
    for gauge in ("de_sessions", "de_scene_cache_bytes", "de_websocket_connections"):
        metric(after, gauge)
    assert metric(after, "de_scene_cache_bytes") > 0


def test_metric_lookup_takes_counts_exported_as_counters():
    # Monotonic counts as prometheus-cpp writes them: counter-typed, the sample name ending in _total
    # (or not, when the counter's own name lacks it).
    families = parse_metrics('# TYPE de_scene_builds_total counter\nde_scene_builds_total 3\n'
                             '# TYPE de_scene_evictions counter\nde_scene_evictions 1\n'
                             '# TYPE de_frames_total counter\nde_frames_total{kind="rest"} 2\n')
    assert metric(families, "de_scene_builds") == 3
    assert metric(families, "de_scene_evictions") == 1
    assert metric(families, "de_frames_total", kind="rest") == 2
    assert metric_type(families, "de_scene_builds") == "counter"
