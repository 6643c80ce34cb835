"""deploy/systemd/de-server.service: systemd's own check passes (with the unit's paths pointed at
this build), the hardening is there, the token is not on the command line, and the unit's
ExecStart, run as systemd would run it (credentials and state folders given), serves with the
token from the credential file."""
import pathlib
import re
import shlex
import subprocess

import requests

from server_process import stop_server

UNIT = pathlib.Path(__file__).resolve().parents[2] / "deploy" / "systemd" / "de-server.service"


def exec_start(text):
    """The ExecStart command line, its continuation lines joined."""
    m = re.search(r"^ExecStart=(.*?)(?<!\\)$", text.replace("\\\n", " "), re.M)
    return m.group(1)


def test_the_unit_is_hardened_and_reads_its_token_from_a_credential():
    text = UNIT.read_text()
    for setting in ("DynamicUser=yes", "ReadOnlyPaths=/srv/de-data", "PrivateTmp=yes", "NoNewPrivileges=yes",
                    "ProtectSystem=strict", "LoadCredential=token:/etc/de-server/token"):
        assert re.search(rf"^{re.escape(setting)}$", text, re.M), setting
    command = exec_start(text)
    assert "--token-file ${CREDENTIALS_DIRECTORY}/token" in command
    assert "--token " not in command and "--no-auth" not in command


def test_systemd_analyze_verify_passes(build_dir, tmp_path):
    unit = tmp_path / "de-server.service"
    unit.write_text(UNIT.read_text().replace("/opt/de-server/bin/de-server", str(build_dir / "bin" / "de-server")))
    r = subprocess.run(["systemd-analyze", "verify", str(unit)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert "de-server.service" not in r.stderr, r.stderr  # no warning about the unit


def test_the_units_command_serves_with_the_credential_token(build_dir, data_dir, tmp_path):
    credentials, state = tmp_path / "credentials", tmp_path / "state"
    credentials.mkdir()
    state.mkdir()
    (credentials / "token").write_text("c" * 32 + "\n")
    command = exec_start(UNIT.read_text())
    command = (command.replace("${CREDENTIALS_DIRECTORY}", str(credentials)).replace("${STATE_DIRECTORY}", str(state))
               .replace("/opt/de-server/bin/de-server", str(build_dir / "bin" / "de-server"))
               .replace("/opt/de-server/web", str(pathlib.Path(__file__).resolve().parents[2] / "web"))
               .replace("/srv/de-data", str(data_dir))
               .replace("0.0.0.0:8080", "127.0.0.1:0").replace("--ws-port 8081", "--ws-port 0"))
    proc = subprocess.Popen(shlex.split(command), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        port = None
        for line in proc.stdout:
            m = re.search(r"http://[^:]+:(\d+)/\?token=(\w+)", line)
            if m:
                port = int(m.group(1))
                assert m.group(2) == "c" * 32
                break
        assert port, proc.stderr.read()
        url = f"http://127.0.0.1:{port}/api/v1/datasets"
        assert requests.get(url, headers={"Authorization": "Bearer " + "c" * 32}).status_code == 200
        assert requests.get(url).status_code == 401
    finally:
        assert stop_server(proc) == 0
