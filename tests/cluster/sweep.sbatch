#!/bin/bash
# A sweep as a Slurm job array: each task runs one shard (docs/cluster.md). Submitted by
# tests/cluster/slurm_local.sh with SWEEP and OUT in the environment; from the repository's root
# after `cargo build --release -p xtask`.
#SBATCH --job-name=visuomotor-sweep
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
set -euo pipefail
target/release/xtask sweep "${SWEEP}" \
    --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}" \
    --jobs "${SLURM_CPUS_PER_TASK:-1}" \
    --out "${OUT}/shard${SLURM_ARRAY_TASK_ID}"
