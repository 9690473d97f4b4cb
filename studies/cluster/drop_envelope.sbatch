#!/bin/bash
# Slurm job array: run the drop envelope study as 8 shards, one per array task.
# Each task takes a contiguous range of case ids (gearsim reads SLURM_ARRAY_TASK_ID and
# SLURM_ARRAY_TASK_COUNT) and writes its own part files under shard=<i>/ of one shared
# results folder. Submit from the repository root:
#     sbatch studies/cluster/drop_envelope.sbatch
# then, when every task has finished:
#     gearsim study verify results/drop_envelope
#     gearsim study envelope studies/drop_envelope.toml --out results/drop_envelope
# A task that was pre-empted or failed can be rerun with the same index: --resume keeps
# the parts it had finished.
#SBATCH --job-name=gearsim-drop-envelope
#SBATCH --array=0-7
#SBATCH --cpus-per-task=8
#SBATCH --time=01:00:00
#SBATCH --output=results/drop_envelope/slurm-%A_%a.out

set -euo pipefail
gearsim study run studies/drop_envelope.toml \
    --out results/drop_envelope \
    --threads "${SLURM_CPUS_PER_TASK}" \
    --resume --quiet
