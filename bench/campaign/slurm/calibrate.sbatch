#!/bin/bash
# A calibration campaign on a Slurm cluster: `calbench calibrate` on MPI ranks. Rank 0 keeps
# the campaign folder, its lock and its SQLite database and runs no simulation; each other rank runs
# one lab-test run at a time with the campaign file's `threads` OpenMP threads, so a job of T tasks
# runs T - 1 simulations at once. Runs differ in cost, so they are handed out one by one as ranks
# become free.
#
#   sbatch bench/campaign/slurm/calibrate.sbatch campaigns/cotton_stalk_repose.toml $HOME/repose-campaign
#
# The campaign folder (second argument) must be on a file system every node sees (home or project
# space, not node-local /tmp): the workers write their runs' folders there. After a time limit, a
# node failure or scancel, submit the same line again: runs already done are kept, the interrupted
# ones are run again, then the fit, the optimum and the verification runs follow.
#
# Set --cpus-per-task to the campaign's `threads` (1 in the embedded campaigns). Set CALBENCH to the
# program's path if it is not on PATH (e.g. CALBENCH=$HOME/calbench/build/release/bench/calbench).
#SBATCH --job-name=calbench-calibrate
#SBATCH --nodes=2
#SBATCH --ntasks-per-node=16
#SBATCH --cpus-per-task=1
#SBATCH --time=12:00:00
#SBATCH --output=calbench-calibrate-%j.log
set -euo pipefail

campaign=${1:?usage: sbatch calibrate.sbatch CAMPAIGN.toml|CAMPAIGN_DIR [OUT_DIR]}
out=${2:-}
calbench=${CALBENCH:-calbench}

export OMP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
args=(calibrate "$campaign" --json)
[ -n "$out" ] && args+=(--out "$out")

echo "calbench calibrate: job ${SLURM_JOB_ID:-?}, ${SLURM_NTASKS:-?} tasks on ${SLURM_JOB_NUM_NODES:-?} nodes," \
     "$((${SLURM_NTASKS:-2} - 1)) simulations at once, started $(date -u +%FT%TZ)"
# srun starts the ranks itself when Slurm has PMIx (Open MPI 4 talks to it); otherwise Open MPI's
# mpirun reads the allocation from Slurm's environment.
if srun --mpi=list 2>&1 | grep -q pmix; then
  srun --mpi=pmix --cpus-per-task="$OMP_NUM_THREADS" "$calbench" "${args[@]}" > "calbench-calibrate-${SLURM_JOB_ID:-0}.json"
else
  mpirun --bind-to none "$calbench" "${args[@]}" > "calbench-calibrate-${SLURM_JOB_ID:-0}.json"
fi
echo "calbench calibrate: finished $(date -u +%FT%TZ); summary in calbench-calibrate-${SLURM_JOB_ID:-0}.json"
