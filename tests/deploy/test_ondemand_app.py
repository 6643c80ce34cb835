"""deploy/ondemand/: the Open OnDemand batch-connect app. Its YAML parses and its form names
what it uses; its ERB templates render (Ruby's erb) with sample form values into scripts that
pass bash -n; run as OnDemand's basic template runs them on a node (before.sh, then script.sh,
with stand-ins for OnDemand's find_port and create_passwd), they start de-server with the token
and the portal's /rnode/ URLs for the page and the WebSocket; the view links to the page."""
import json
import os
import pathlib
import re
import signal
import subprocess
import time

import requests
import yaml

REPO = pathlib.Path(__file__).resolve().parents[2]
APP = REPO / "deploy" / "ondemand"

RENDER = r'''
require "erb"
require "json"
require "ostruct"
vars = JSON.parse(ARGV[1])
b = binding
b.local_variable_set(:context, OpenStruct.new(vars))
vars.each { |k, v| b.local_variable_set(k.to_sym, v) }
print ERB.new(File.read(ARGV[0]), trim_mode: "-").result(b)
'''


def render(template, **values):
    r = subprocess.run(["ruby", "-e", RENDER, str(APP / template), json.dumps(values)], capture_output=True, text=True,
                       timeout=30)
    assert r.returncode == 0, r.stderr
    return r.stdout


def test_manifest_form_and_submit():
    manifest = yaml.safe_load((APP / "manifest.yml").read_text())
    assert manifest["role"] == "batch_connect"
    form = yaml.safe_load((APP / "form.yml").read_text())
    assert set(form["form"]) <= set(form["attributes"]) | {"bc_num_hours"}
    submit = yaml.safe_load(render("submit.yml.erb", num_cores="3"))
    assert submit["batch_connect"]["template"] == "basic" and "ws_port" in submit["batch_connect"]["conn_params"]
    assert submit["script"]["native"] == ["--cpus-per-task=3"]


def test_view_links_to_the_page_through_the_portal():
    view = render("view.html.erb", host="node17", port="43210", password="abc123")
    assert 'action="/rnode/node17/43210/"' in view and 'name="token" value="abc123"' in view


def test_before_script_never_gives_both_listeners_one_port(tmp_path):
    """OnDemand's find_port may hand out the same free port twice in a row: before.sh asks again."""
    before = tmp_path / "before.sh"
    before.write_text(render("template/before.sh.erb", data_folder="/d", de_server="/s", de_web="/w", de_vendor="/v",
                             ondemand_host="h", num_cores="2"))
    probe = tmp_path / "probe.sh"
    # A find_port that answers 5000 three times, then 5001.
    probe.write_text(f"""set -euo pipefail
export host=127.0.0.1
find_port() {{ n=$(cat {tmp_path}/calls 2>/dev/null || echo 0); echo $((n + 1)) > {tmp_path}/calls;
  if [ "$n" -lt 3 ]; then echo 5000; else echo 5001; fi; }}
create_passwd() {{ printf '%0*d' "$1" 0; }}
source {before}
echo "$port $ws_port"
""")
    out = subprocess.run(["bash", str(probe)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["5000", "5001"]


def test_scripts_start_the_server_behind_the_portal(build_dir, data_dir, tmp_path):
    values = {"data_folder": str(data_dir), "de_server": str(build_dir / "bin" / "de-server"), "de_web": str(REPO / "web"),
              "de_vendor": str(build_dir / "web-vendor"),
              "ondemand_host": "ood.example.org", "num_cores": "2"}
    before, script = tmp_path / "before.sh", tmp_path / "script.sh"
    before.write_text(render("template/before.sh.erb", **values))
    script.write_text(render("template/script.sh.erb", **values))
    for f in (before, script):
        assert subprocess.run(["bash", "-n", str(f)], capture_output=True).returncode == 0, f.read_text()
    # OnDemand's basic template, as far as these scripts need it.
    wrapper = tmp_path / "job.sh"
    wrapper.write_text(f"""set -euo pipefail
export host=127.0.0.1
find_port() {{ python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }}
create_passwd() {{ head -c 64 /dev/urandom | od -An -tx1 | tr -d ' \\n' | head -c "$1"; }}
source {before}
echo "PORT=$port WS_PORT=$ws_port PASSWORD=$password"
exec bash {script}
""")
    proc = subprocess.Popen(["bash", str(wrapper)], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            cwd=tmp_path, env={**os.environ, "SLURM_CPUS_PER_TASK": "2"})
    try:
        first = proc.stdout.readline()
        m = re.match(r"PORT=(\d+) WS_PORT=(\d+) PASSWORD=(\w{32})", first)
        assert m, first + proc.stdout.read()
        port, ws_port, token = int(m.group(1)), int(m.group(2)), m.group(3)
        headers = {"Authorization": "Bearer " + token}
        deadline = time.monotonic() + 30
        config = None
        while time.monotonic() < deadline and proc.poll() is None:
            try:
                config = requests.get(f"http://127.0.0.1:{port}/api/v1/config", headers=headers, timeout=2)
                break
            except requests.ConnectionError:
                time.sleep(0.1)
        assert config is not None, f"de-server did not answer on {port} (ws {ws_port}): " + (
            proc.stdout.read() if proc.poll() is not None else "still running")
        assert config.status_code == 200
        assert config.json()["public_url"] == f"https://ood.example.org/rnode/127.0.0.1/{port}/"
        assert config.json()["websocket_port"] == ws_port
        links = requests.post(f"http://127.0.0.1:{port}/api/v1/sessions", json={}, headers=headers, timeout=10).json()
        assert links["websocket_url"] == f"wss://ood.example.org/rnode/127.0.0.1/{ws_port}/api/v1/sessions/{links['id']}/ws"
        assert (tmp_path / "de-server.token").stat().st_mode & 0o077 == 0
    finally:
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=30) == 0
