#!/usr/bin/env bash
# An array of hopper workers, one per array task, each with the task's CPUs as solver threads:
#
#   export HOPPER_SERVER=server.example.org:50051 HOPPER_TOKEN_FILE=$HOME/.config/hopper/worker.token
#   export HOPPER_TLS_CA=$HOME/.config/hopper/ca.crt      # unless the server is on loopback
#   sbatch --array=0-49 --cpus-per-task=4 --time=12:00:00 deploy/slurm/hopper-workers.sbatch
#
# The server is the queue: a task leases jobs until it is cancelled, preempted or runs out of
# time. Slurm then sends SIGTERM and, KillWait seconds later (30 by default), SIGKILL; the worker
# takes no grace (--grace-s 0): it checkpoints each running job at once, stores the checkpoint and
# hands the job back, and the job's next attempt, on any worker, continues from it. A worker
# killed before that loses only what its job ran since its last periodic checkpoint
# (HOPPER_CHECKPOINT_INTERVAL_S, 300 s by default).
#
# Environment: HOPPER_SERVER, HOPPER_TOKEN_FILE (required), HOPPER_TLS_CA (optional),
# HOPPER_CHECKPOINT_INTERVAL_S (optional), HOPPER_WORKER_BINARY (default: hopper-worker on PATH).
#SBATCH --job-name=hopper-workers
#SBATCH --cpus-per-task=1
#SBATCH --signal=TERM@60
#SBATCH --output=hopper-worker-%A_%a.log
set -euo pipefail
: "${HOPPER_SERVER:?set HOPPER_SERVER=HOST:PORT of the hopper-server}"
: "${HOPPER_TOKEN_FILE:?set HOPPER_TOKEN_FILE to the worker token file}"
worker_id="slurm-${SLURM_ARRAY_JOB_ID:-${SLURM_JOB_ID}}_${SLURM_ARRAY_TASK_ID:-0}-$(hostname -s)"
# exec: the worker is the batch step's process, so Slurm's signals reach it and nothing else.
exec "${HOPPER_WORKER_BINARY:-hopper-worker}" \
  --server "$HOPPER_SERVER" \
  --token-file "$HOPPER_TOKEN_FILE" \
  --threads "${SLURM_CPUS_PER_TASK:-1}" \
  --slots 1 \
  --grace-s 0 \
  --checkpoint-interval-s "${HOPPER_CHECKPOINT_INTERVAL_S:-300}" \
  --worker-id "$worker_id"
