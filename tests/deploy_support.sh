# Shared pieces of the deployment tests (tests/slurm/, tests/netns/), sourced by each: their exit
# codes, waiting, the tokens, the sweep they run and the check that every job succeeded once.
# Exit codes: 0 passed, 1 failed, 77 skipped (ctest's SKIP_RETURN_CODE), each saying why.

skip() { echo "SKIPPED: $*"; exit 77; }
fail() { echo "FAILED: $*"; exit 1; }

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

# DIR/tokens (the server's), DIR/client.token and DIR/worker.token, private, tokens named by $2.
write_test_tokens() {
  local dir=$1 name=$2
  (
    umask 077
    echo "client $name-client-token-0123456789" >"$dir/tokens"
    echo "worker $name-worker-token-0123456789" >>"$dir/tokens"
    echo "$name-client-token-0123456789" >"$dir/client.token"
    echo "$name-worker-token-0123456789" >"$dir/worker.token"
  )
}

# Writes a sweep named $2 of seeds 1..$3 of scenes/small-flat.yaml to $1.
write_seed_sweep() {
  local path=$1 name=$2 seeds=$3
  cat >"$path" <<SWEEP
name: $name
scene: $source_dir/scenes/small-flat.yaml
combination: grid
axes:
  seed: [$(seq -s ', ' 1 "$seeds")]
SWEEP
}

# The id of the sweep `hopper ... submit FILE --json` submits; the client's command words first.
submit_sweep() {
  "$@" --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["sweep_id"])'
}

# Every one of $3 jobs succeeded, each with exactly one `running -> succeeded` in the watch log:
# $1 is `hopper results --format json`, $2 the output of `hopper watch`.
expect_each_job_succeeded_once() {
  python3 - "$1" "$2" "$3" <<'PY' || fail "not every job succeeded exactly once"
import collections, json, re, sys
rows = json.load(open(sys.argv[1]))
watch = open(sys.argv[2]).read()
jobs = int(sys.argv[3])
states = collections.Counter(r["state"] for r in rows)
assert len(rows) == jobs and states == {"succeeded": jobs}, f"job states {dict(states)}"
succeeded = collections.Counter(re.findall(r"^job (\d+) \[.*\]: running -> succeeded", watch, re.M))
assert sorted(succeeded.values()) == [1] * jobs, f"succeeded transitions per job {dict(succeeded)}"
PY
}
