#!/usr/bin/env bash
# Run the odelab studies as a Slurm job array and merge the shards.
#
#   sbatch --array=1-8 crates/study/scripts/slurm_sweep.sh
#
# Each array task K of N computes the K-th deterministic slice of every
# sweep (`study all --shard K/N`) into shards/K; when the whole array has
# succeeded, a merge job assembles the partial results into reports/ —
# the same files a single `study all` writes (wall-clock timings aside).
# Options for the study (e.g. --quick, --methods rk4,dopri5) go in
# STUDY_ARGS and must be the same for every shard; the merge checks.
#
#SBATCH --job-name=odelab-study
#SBATCH --cpus-per-task=2
#SBATCH --time=00:30:00
#SBATCH --output=shards/slurm-%A_%a.out
set -euo pipefail

cd "${SLURM_SUBMIT_DIR:-$(dirname "$0")/../../..}"
STUDY=${STUDY:-target/release/study}
STUDY_ARGS=${STUDY_ARGS:-}
N=${SLURM_ARRAY_TASK_COUNT:?submit with --array=1-N}
K=${SLURM_ARRAY_TASK_ID:?submit with --array=1-N}

if [ "${1:-}" = "--merge" ]; then
    # The merge job: every shard directory, in order.
    dirs=()
    for k in $(seq 1 "$N"); do dirs+=("shards/$k"); done
    exec "$STUDY" merge "${dirs[@]}" --out reports
fi

test -x "$STUDY" || cargo build --release -p study
mkdir -p shards
# shellcheck disable=SC2086 # STUDY_ARGS is a list of options
"$STUDY" all --shard "$K/$N" --out "shards/$K" $STUDY_ARGS

# The first task submits the merge, to run after every task of the array
# has finished successfully.
if [ "$K" = "${SLURM_ARRAY_TASK_MIN:-1}" ]; then
    sbatch --dependency="afterok:${SLURM_ARRAY_JOB_ID}" \
        --export=ALL,SLURM_ARRAY_TASK_COUNT="$N",SLURM_ARRAY_TASK_ID=0 \
        --job-name=odelab-merge --output=shards/slurm-merge-%j.out \
        "$0" --merge
fi
