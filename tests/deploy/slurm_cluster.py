"""A single-node Slurm (Debian's slurm-wlm with munge) configured and started in a temporary
folder, for the tests of deploy/slurm/: munged on its own socket, slurmctld and slurmd on free
ports below the ephemeral range (tests/listen_ports.py), one partition of this machine's CPUs.
Stopped (daemons killed) afterwards."""
import os
import pathlib
import socket
import subprocess
import time

from listen_ports import listen_ports


class SlurmCluster:
    def __init__(self, folder: pathlib.Path):
        self.dir = folder
        self.conf = folder / "slurm.conf"
        self.env = {**os.environ, "SLURM_CONF": str(self.conf)}
        self.pids = []

    def start(self):
        d, host = self.dir, socket.gethostname().split(".")[0]
        for sub in ("state", "spool"):
            (d / sub).mkdir()
        key = d / "munge.key"
        key.write_bytes(os.urandom(1024))
        key.chmod(0o600)
        subprocess.run(["munged", f"--key-file={key}", f"--socket={d / 'munge.sock'}", f"--pid-file={d / 'munged.pid'}",
                        f"--log-file={d / 'munged.log'}", f"--seed-file={d / 'munge.seed'}", "--force"],
                       check=True, capture_output=True, timeout=30)
        ctld_port, slurmd_port = listen_ports(2)
        self.conf.write_text(f"""ClusterName=detest
SlurmctldHost={host}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket={d / 'munge.sock'}
CredType=cred/munge
SlurmctldPort={ctld_port}
SlurmdPort={slurmd_port}
StateSaveLocation={d / 'state'}
SlurmdSpoolDir={d / 'spool'}
SlurmctldPidFile={d / 'slurmctld.pid'}
SlurmdPidFile={d / 'slurmd.pid'}
SlurmctldLogFile={d / 'slurmctld.log'}
SlurmdLogFile={d / 'slurmd.log'}
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
KillWait=20
SchedulerType=sched/builtin
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName={host} CPUs={os.cpu_count()} State=UNKNOWN
PartitionName=debug Nodes={host} Default=YES MaxTime=INFINITE State=UP
""")
        for daemon in ("slurmctld", "slurmd"):
            subprocess.run([daemon, "-f", str(self.conf)], check=True, capture_output=True, env=self.env, timeout=30)
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            r = subprocess.run(["sinfo", "-h", "-o", "%t"], capture_output=True, text=True, env=self.env)
            if r.returncode == 0 and r.stdout.strip() in ("idle", "mix"):
                return
            time.sleep(0.3)
        raise RuntimeError("slurm did not come up: " + self.log())

    def log(self) -> str:
        return "".join((self.dir / f).read_text(errors="replace")[-2000:] for f in ("slurmctld.log", "slurmd.log")
                       if (self.dir / f).exists())

    def run(self, *command, **kw):
        return subprocess.run(list(command), capture_output=True, text=True, env={**self.env, **kw.pop("env", {})}, timeout=60, **kw)

    def stop(self):
        """SIGTERM to each daemon, then waits (up to 10 s each) until it is gone."""
        for name in ("slurmd.pid", "slurmctld.pid", "munged.pid"):
            path = self.dir / name
            try:
                pid = int(path.read_text().split()[0])
                os.kill(pid, 15)
            except (OSError, ValueError, IndexError):
                continue
            deadline = time.monotonic() + 10
            while time.monotonic() < deadline:
                try:
                    os.kill(pid, 0)
                except OSError:
                    break
                time.sleep(0.1)
