#!/bin/bash
# A vsrobust sweep on a SLURM cluster: MPI ranks across nodes, OpenMP threads inside each.
# Submit with: sbatch scripts/slurm_sweep.sbatch experiments/order-of-magnitude.json results/oom.h5
# Resume an interrupted or timed-out job by resubmitting with RESUME=1 (same experiment, same file):
#   RESUME=1 sbatch scripts/slurm_sweep.sbatch experiments/order-of-magnitude.json results/oom.h5
#SBATCH --job-name=vsrobust
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=2          # ranks per node: one per socket is a good start
#SBATCH --cpus-per-task=16           # OpenMP threads per rank
#SBATCH --time=04:00:00
#SBATCH --output=vsrobust-%j.log
set -euo pipefail
EXPERIMENT="${1:?experiment file}"
OUTPUT="${2:?results file (on a shared file system: rank 0 writes it)}"
export OMP_NUM_THREADS="${SLURM_CPUS_PER_TASK:-1}"
export OMP_PROC_BIND=close OMP_PLACES=cores
EXTRA=()
[ "${RESUME:-0}" = 1 ] && EXTRA+=(--resume)
# Blocks of 1024 rows: the per-block cost (two HDF5 flushes on rank 0, one message) stays
# far below a block's compute time, and a kill loses at most one block per rank.
srun --cpu-bind=cores build/vsrobust run "$EXPERIMENT" -o "$OUTPUT" --block 1024 --quiet "${EXTRA[@]}"
build/vsrobust summarize "$OUTPUT"
