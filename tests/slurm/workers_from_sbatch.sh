#!/usr/bin/env bash
# Workers that only Slurm starts: a single-node slurmctld + slurmd (deploy/slurm/single-node-cluster)
# runs deploy/slurm/hopper-workers.sbatch as a two-task array against a real hopper-server on
# loopback. One task is cancelled with scancel while its job runs (after the job has stored a
# checkpoint in its discharge): it must checkpoint, hand the job back and exit, and the other task
# must resume that job from the checkpoint and finish the sweep. Every job succeeds exactly once.
#
#   tests/slurm/workers_from_sbatch.sh BUILD_DIR
# Exit 0 passed, 1 failed, 77 skipped (not root, or Slurm or munge missing), saying why.
set -euo pipefail
build=$(realpath "$1")
source_dir=$(cd "$(dirname "$0")/../.." && pwd)
source "$source_dir/tests/deploy_support.sh"
[ "$(id -u)" -eq 0 ] || skip "the single-node Slurm cluster needs root (slurmd runs jobs as their user)"
for tool in slurmctld slurmd munged sbatch scancel squeue; do
  command -v "$tool" >/dev/null || skip "$tool is not installed (scripts/install-deps installs slurm-wlm and munge)"
done

work=$(mktemp -d /tmp/hopper-slurm-test-XXXXXX)
server_pid=""
cleanup() {
  local status=$?
  if [ -n "${SLURM_CONF:-}" ]; then
    scancel --quiet --user="$(id -un)" 2>/dev/null || true
    # slurmd must outlive its jobs' steps: stopped before them, it leaves their slurmstepd behind.
    for _ in $(seq 150); do
      [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
      sleep 0.2
    done
  fi
  "$source_dir/deploy/slurm/single-node-cluster" stop "$work/slurm" || true
  [ -n "$server_pid" ] && kill "$server_pid" 2>/dev/null && wait "$server_pid" 2>/dev/null
  if [ "$status" -eq 0 ]; then rm -rf "$work"; else echo "kept for inspection: $work"; fi
}
trap cleanup EXIT

eval "export $("$source_dir/deploy/slurm/single-node-cluster" start "$work/slurm")"

write_test_tokens "$work" slurm-test
"$build/server/hopper-server" --db "$work/jobs.db" --listen 127.0.0.1:0 \
  --port-file "$work/port" --tokens "$work/tokens" >"$work/server.log" 2>&1 &
server_pid=$!
wait_for 20 test -s "$work/port" || fail "the server did not start: $(cat "$work/server.log")"
export HOPPER_SERVER="127.0.0.1:$(cat "$work/port")"
export HOPPER_TOKEN_FILE="$work/worker.token"
export HOPPER_WORKER_BINARY="$build/worker/hopper-worker"
export HOPPER_CHECKPOINT_INTERVAL_S=0.5
client=("$build/client/hopper" --server "$HOPPER_SERVER" --token-file "$work/client.token")

write_seed_sweep "$work/seeds.sweep.yaml" slurm-seeds 4
sweep_id=$(submit_sweep "${client[@]}" submit "$work/seeds.sweep.yaml")

array=$(sbatch --parsable --array=0-1 --cpus-per-task=1 --output="$work/worker-%a.log" \
  "$source_dir/deploy/slurm/hopper-workers.sbatch")
echo "sweep $sweep_id, worker array $array"
wait_for 120 grep -qs "checkpoint stored at discharge" "$work/worker-0.log" ||
  fail "task 0 stored no checkpoint in a discharge: $(cat "$work/worker-0.log")"
scancel "${array}_0"
task_ended() { ! squeue -h -j "${array}_0" -o %i 2>/dev/null | grep -q .; }
wait_for 30 task_ended || fail "task 0 did not end within 30 s of scancel"
grep -q "Terminated: no new leases" "$work/worker-0.log" || fail "task 0 saw no SIGTERM: $(cat "$work/worker-0.log")"
grep -q "handed back" "$work/worker-0.log" || fail "task 0 handed no job back: $(cat "$work/worker-0.log")"
grep -q "stopped" "$work/worker-0.log" || fail "task 0 did not stop by itself: $(cat "$work/worker-0.log")"

timeout 300 "${client[@]}" watch "$sweep_id" >"$work/watch.log" 2>&1 || fail "the sweep did not finish: $(tail -20 "$work/watch.log")"
"${client[@]}" results "$sweep_id" --format json >"$work/results.json"
expect_each_job_succeeded_once "$work/results.json" "$work/watch.log" 4
resumed=$(grep -cE '^job [0-9]+ .*resumed from the checkpoint at discharge' "$work/watch.log" || true)
[ "$resumed" -eq 1 ] || fail "$resumed jobs resumed from a checkpoint, expected 1"
echo "passed: 4 jobs succeeded once each; the cancelled task's job resumed from its checkpoint"
