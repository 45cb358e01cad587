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
skip() { echo "SKIPPED: $*"; exit 77; }
fail() { echo "FAILED: $*"; exit 1; }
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

# Waits up to $1 seconds for the command after it to succeed.
wait_for() {
  local limit=$1
  shift
  local end=$((SECONDS + limit))
  until "$@"; do
    [ $SECONDS -lt $end ] || return 1
    sleep 0.2
  done
}

eval "export $("$source_dir/deploy/slurm/single-node-cluster" start "$work/slurm")"

umask 077
echo "client slurm-test-client-token-0123456789" >"$work/tokens"
echo "worker slurm-test-worker-token-0123456789" >>"$work/tokens"
echo "slurm-test-client-token-0123456789" >"$work/client.token"
echo "slurm-test-worker-token-0123456789" >"$work/worker.token"
"$build/server/hopper-server" --db "$work/jobs.db" --listen 127.0.0.1:0 \
  --port-file "$work/port" --tokens "$work/tokens" >"$work/server.log" 2>&1 &
server_pid=$!
wait_for 20 test -s "$work/port" || fail "the server did not start: $(cat "$work/server.log")"
export HOPPER_SERVER="127.0.0.1:$(cat "$work/port")"
export HOPPER_TOKEN_FILE="$work/worker.token"
export HOPPER_WORKER_BINARY="$build/worker/hopper-worker"
export HOPPER_CHECKPOINT_INTERVAL_S=0.5
client=("$build/client/hopper" --server "$HOPPER_SERVER" --token-file "$work/client.token")

cat >"$work/seeds.sweep.yaml" <<SWEEP
name: slurm-seeds
scene: $source_dir/scenes/small-flat.yaml
combination: grid
axes:
  seed: [1, 2, 3, 4]
SWEEP
sweep_id=$("${client[@]}" submit "$work/seeds.sweep.yaml" --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["sweep_id"])')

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
python3 - "$work/results.json" "$work/watch.log" <<'PY'
import collections, json, re, sys
rows = json.load(open(sys.argv[1]))
watch = open(sys.argv[2]).read()
states = collections.Counter(r["state"] for r in rows)
assert len(rows) == 4 and states == {"succeeded": 4}, f"job states {dict(states)}"
succeeded = collections.Counter(re.findall(r"^job (\d+) \[.*\]: running -> succeeded", watch, re.M))
assert sorted(succeeded.values()) == [1, 1, 1, 1], f"succeeded transitions per job {dict(succeeded)}"
resumed = re.findall(r"^job (\d+) .*resumed from the checkpoint at discharge", watch, re.M)
assert len(resumed) == 1, f"{len(resumed)} resumed jobs"
print(f"passed: 4 jobs succeeded once each; job {resumed[0]} resumed from its checkpoint")
PY
