#!/usr/bin/env bash
#SBATCH --job-name=de-server
#SBATCH --time=04:00:00
#SBATCH --cpus-per-task=4
#SBATCH --signal=B:TERM@60
#SBATCH --output=de-server-%j.out
#
# de-server on the node Slurm allocates: free ports, a fresh token, the URL and the exact
# `ssh -L` command in the job's output and in a small JSON file beside it, and a graceful stop
# when the job ends (Slurm's SIGTERM, 60 s before the time limit with the --signal above, or
# scancel): running batch jobs are left interrupted, sessions closed with a reason.
#
#   DE_DATA=/path/to/dee-files sbatch deploy/slurm/de-server.sbatch
#
# Settings (environment):
#   DE_DATA      the folder of .dee files (required)
#   DE_REPO      the repository (default: the submit folder, when it is the repository)
#   DE_SERVER    the de-server program (default: BUILD_DIR/bin/de-server beside this script)
#   DE_VENDOR    the page's third-party modules (default: BUILD_DIR/web-vendor, from deploy/setup.sh)
#   DE_THREADS   render threads (default: the allocated CPUs)
#   DE_CACHE_MB  the scene cache's memory bound (default 1024)
#   DE_INFO      the JSON file with url, ssh command, ports and token (default: de-server-JOBID.json
#                in the submit folder)
#   DE_JOBS_DIR  where batch jobs write their frames (default: de-server-JOBID-jobs in the
#                submit folder, so that finished ones survive the job)
# The token is in the output and the JSON file, which only you can read (umask 077).
set -euo pipefail
umask 077

# Slurm runs a copy of the script from its spool folder: the repository is DE_REPO, or the
# folder it was submitted from when that is the repository, or this script's own.
script_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=${DE_REPO:-${SLURM_SUBMIT_DIR:-$script_dir/../..}}
[ -f "$repo/deploy/slurm/de-server.sbatch" ] || repo=$script_dir/../..
job=${SLURM_JOB_ID:-$$}
submit_dir=${SLURM_SUBMIT_DIR:-$PWD}
server=${DE_SERVER:-$repo/${BUILD_DIR:-build}/bin/de-server}
vendor=${DE_VENDOR:-$repo/${BUILD_DIR:-build}/web-vendor}
data=${DE_DATA:?set DE_DATA to the folder of .dee files}
threads=${DE_THREADS:-${SLURM_CPUS_PER_TASK:-${SLURM_CPUS_ON_NODE:-0}}}
cache_mb=${DE_CACHE_MB:-1024}
info=${DE_INFO:-$submit_dir/de-server-$job.json}
jobs_dir=${DE_JOBS_DIR:-$submit_dir/de-server-$job-jobs}
node=$(hostname -s)
login=${SLURM_SUBMIT_HOST:-login}

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
head -c 16 /dev/urandom | od -An -tx1 | tr -d ' \n' > "$work/token"
mkdir -p "$jobs_dir"

# Two free ports, the token from a file (not argv, which ps shows); the server writes to the
# job's output itself, so that its last lines are there whatever Slurm signals.
read -r port ws_port < <(python3 -c '
import socket
socks = [socket.socket() for _ in range(2)]
for s in socks: s.bind(("0.0.0.0", 0))
print(*(s.getsockname()[1] for s in socks))')
"$server" --data "$data" --listen "0.0.0.0:$port" --ws-port "$ws_port" --token-file "$work/token" \
  --threads "$threads" --cache-mb "$cache_mb" --jobs-dir "$jobs_dir" --web "$repo/web" --vendor "$vendor" &
pid=$!
stop() {
  echo "de-server.sbatch: job ending, stopping de-server (pid $pid)"
  kill -TERM "$pid" 2>/dev/null || true
}
trap stop TERM INT

# Wait until it answers.
for _ in $(seq 1 300); do
  python3 -c "import urllib.request; urllib.request.urlopen('http://127.0.0.1:$port/api/v1/health', timeout=1)" \
    2>/dev/null && break
  if ! kill -0 "$pid" 2>/dev/null; then echo "de-server.sbatch: de-server did not start"; exit 1; fi
  sleep 0.1
done
token=$(cat "$work/token")
# The same port numbers on your machine: the page asks the server for its WebSocket port.
url="http://127.0.0.1:$port/?token=$token"
ssh_cmd="ssh -L $port:$node:$port -L $ws_port:$node:$ws_port ${USER:-$(id -un)}@$login"
python3 - "$info.tmp" "$job" "$node" "$port" "$ws_port" "$token" "$url" "$ssh_cmd" <<'PY'
import json, sys
path, job, node, port, ws_port, token, url, ssh = sys.argv[1:]
json.dump({"job": job, "node": node, "port": int(port), "websocket_port": int(ws_port), "token": token,
           "url": url, "ssh": ssh, "note": "run the ssh command on your machine, then open the url"},
          open(path, "w"), indent=2)
PY
mv "$info.tmp" "$info"
cat <<EOF2
de-server.sbatch: de-server runs on $node, ports $port (page, REST) and $ws_port (WebSocket)
de-server.sbatch: on your machine run
    $ssh_cmd
de-server.sbatch: then open
    $url
de-server.sbatch: (also in $info)
EOF2

# Waits for the server (a trapped TERM interrupts the wait, runs stop, and the loop waits on).
status=0
while kill -0 "$pid" 2>/dev/null; do wait "$pid" && status=0 || status=$?; done
echo "de-server.sbatch: de-server exited ($status)"
