#!/usr/bin/env bash
#SBATCH --job-name=de-extract
#SBATCH --ntasks=4
#SBATCH --cpus-per-task=1
#SBATCH --time=04:00:00
#SBATCH --output=de-extract-%j.out
#
# DE extraction and approximation over the allocation's tasks: de-extract, then de-approx at
# each δ_e, each run by srun as one MPI rank per task (approx/extract/slab_decomposition.h).
# Every rank reads only its slab of the field; the files are those one process writes.
#
#   sbatch [-n TASKS] [-c CPUS] deploy/slurm/de-extract.sbatch FIELD OUTPUT [DELTAS]
#
#   FIELD    the scalar field (.h5, or raw with a .json sidecar)
#   OUTPUT   the prefix of what is written: OUTPUT.h5 (trajectories) and OUTPUT-d{δ_e}.dee
#   DELTAS   δ_e in cells, comma separated (default 5)
#
# Settings (environment):
#   DE_REPO          the repository (default: the submit folder, when it is the repository)
#   DE_BIN           the folder of de-extract and de-approx (default: BUILD_DIR/bin in the repository)
#   DE_EXTRACT_ARGS  more options for de-extract (say "--merge-levels 3 --store-stride 4")
#   DE_APPROX_ARGS   more options for de-approx (say "--metrics")
#   DE_SRUN_MPI      srun's --mpi plugin (default pmix, which Debian's OpenMPI speaks)
# A failure of either step ends the job with its message in the output and a non-zero status;
# neither leaves a half-written file.
set -euo pipefail

# Slurm runs a copy of the script from its spool folder: the repository is DE_REPO, or the
# folder it was submitted from when that is the repository, or this script's own.
script_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=${DE_REPO:-${SLURM_SUBMIT_DIR:-$script_dir/../..}}
[ -f "$repo/deploy/slurm/de-extract.sbatch" ] || repo=$script_dir/../..
bin=${DE_BIN:-$repo/${BUILD_DIR:-build}/bin}
if [ $# -lt 2 ] || [ $# -gt 3 ]; then
  echo "usage: sbatch [-n TASKS] deploy/slurm/de-extract.sbatch FIELD OUTPUT [DELTAS]" >&2
  exit 2
fi
field=$1 output=$2 deltas=${3:-5}
threads=${SLURM_CPUS_PER_TASK:-1}
tasks=${SLURM_NTASKS:-1}
read -r -a extract_args <<< "${DE_EXTRACT_ARGS:-}"
read -r -a approx_args <<< "${DE_APPROX_ARGS:-}"
run() { srun --mpi="${DE_SRUN_MPI:-pmix}" --ntasks="$tasks" --cpus-per-task="$threads" "$@"; }

echo "de-extract.sbatch: $field over $tasks tasks of $threads threads"
run "$bin/de-extract" "$field" -o "$output.h5" --threads "$threads" --json "${extract_args[@]}"
run "$bin/de-approx" "$output.h5" --delta "$deltas" -o "$output-d{delta}.dee" --threads "$threads" --json "${approx_args[@]}"
echo "de-extract.sbatch: done: $output.h5 and $output-d{$deltas}.dee"
