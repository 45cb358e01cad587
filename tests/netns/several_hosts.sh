#!/usr/bin/env bash
# Several hosts for real: Linux network namespaces stand for three machines. The server runs in
# one, a worker in each of two others, joined to the server's by veth pairs on addresses of
# 198.18.0.0/15 (set aside for benchmarks, RFC 2544) that the test assigns itself; TLS from a CA
# the test makes. Mid-sweep, one worker's link is cut for longer than the lease, then restored:
# its job goes to the other worker (resumed from its checkpoint), the cut worker's late reports
# are refused, and every job succeeds exactly once. Nothing leaves the machine: the namespaces have
# no route but their veth pairs, and they are deleted at the end.
#
#   tests/netns/several_hosts.sh BUILD_DIR
# Exit 0 passed, 1 failed, 77 skipped (not root, or no ip / openssl), saying why.
set -euo pipefail
build=$(realpath "$1")
source_dir=$(cd "$(dirname "$0")/../.." && pwd)
source "$source_dir/tests/deploy_support.sh"
[ "$(id -u)" -eq 0 ] || skip "network namespaces need root"
command -v ip >/dev/null || skip "ip (iproute2) is not installed"
command -v openssl >/dev/null || skip "openssl is not installed"

tag="hopper$$"
server_ns="$tag-server" worker_ns=("$tag-w1" "$tag-w2")
work=$(mktemp -d /tmp/hopper-netns-test-XXXXXX)
pids=()
cleanup() {
  local status=$?
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
  for ns in "$server_ns" "${worker_ns[@]}"; do ip netns delete "$ns" 2>/dev/null || true; done
  if [ "$status" -eq 0 ]; then rm -rf "$work"; else echo "kept for inspection: $work"; fi
}
trap cleanup EXIT

ip netns add "$server_ns" || skip "cannot create network namespaces here"
ip -n "$server_ns" link set lo up
for k in 0 1; do
  ns=${worker_ns[$k]}
  ip netns add "$ns"
  ip -n "$ns" link set lo up
  # Worker k reaches the server at 198.18.$((k+1)).1 over its own veth pair.
  ip link add "h$$s$k" netns "$server_ns" type veth peer name "h$$w$k" netns "$ns"
  ip -n "$server_ns" addr add "198.18.$((k + 1)).1/30" dev "h$$s$k"
  ip -n "$ns" addr add "198.18.$((k + 1)).2/30" dev "h$$w$k"
  ip -n "$server_ns" link set "h$$s$k" up
  ip -n "$ns" link set "h$$w$k" up
done

umask 077
name=hopper-netns-test
openssl req -x509 -newkey rsa:2048 -nodes -days 2 -subj "/CN=hopper-test-ca" \
  -keyout "$work/ca.key" -out "$work/ca.crt" 2>/dev/null
openssl req -newkey rsa:2048 -nodes -subj "/CN=$name" -keyout "$work/server.key" \
  -out "$work/server.csr" 2>/dev/null
openssl x509 -req -in "$work/server.csr" -CA "$work/ca.crt" -CAkey "$work/ca.key" \
  -CAcreateserial -days 2 -extfile <(echo "subjectAltName=DNS:$name") -out "$work/server.crt" 2>/dev/null
write_test_tokens "$work" netns-test

ip netns exec "$server_ns" "$build/server/hopper-server" --db "$work/jobs.db" --listen 0.0.0.0:0 \
  --port-file "$work/port" --tokens "$work/tokens" --tls-cert "$work/server.crt" \
  --tls-key "$work/server.key" --lease-s 3 >"$work/server.log" 2>&1 &
pids+=($!)
wait_for 20 test -s "$work/port" || fail "the server did not start: $(cat "$work/server.log")"
port=$(cat "$work/port")
reaches() { ip netns exec "$1" timeout 2 bash -c "</dev/tcp/$2/$port" 2>/dev/null; }
reaches "${worker_ns[0]}" 198.18.1.1 || fail "worker 1's namespace cannot reach the server"
reaches "${worker_ns[1]}" 198.18.2.1 || fail "worker 2's namespace cannot reach the server"
reaches "${worker_ns[1]}" 198.18.1.1 && fail "worker 2 reaches worker 1's link: the hosts are not separate"
tls=(--tls-ca "$work/ca.crt" --tls-server-name "$name")
for k in 0 1; do
  ip netns exec "${worker_ns[$k]}" "$build/worker/hopper-worker" \
    --server "198.18.$((k + 1)).1:$port" "${tls[@]}" --token-file "$work/worker.token" \
    --worker-id "host$((k + 1))" --checkpoint-interval-s 0.5 >"$work/worker$((k + 1)).log" 2>&1 &
  pids+=($!)
done
client=(ip netns exec "$server_ns" "$build/client/hopper" --server "127.0.0.1:$port" "${tls[@]}"
  --token-file "$work/client.token")

write_seed_sweep "$work/seeds.sweep.yaml" netns-seeds 6
sweep_id=$(submit_sweep "${client[@]}" submit "$work/seeds.sweep.yaml")
wait_for 120 grep -qs "checkpoint stored at discharge" "$work/worker1.log" ||
  fail "worker 1 stored no checkpoint: $(cat "$work/worker1.log")"
# The cut outlasts the lease (3 s): the server expires it and leases the job again.
ip -n "${worker_ns[0]}" link set "h$$w0" down
sleep 6
ip -n "${worker_ns[0]}" link set "h$$w0" up

timeout 300 "${client[@]}" watch "$sweep_id" >"$work/watch.log" 2>&1 ||
  fail "the sweep did not finish: $(tail -20 "$work/watch.log")"
"${client[@]}" results "$sweep_id" --format json >"$work/results.json"
grep -q "lease lost" "$work/worker1.log" || fail "worker 1 never learned that its lease was lost: $(cat "$work/worker1.log")"
expect_each_job_succeeded_once "$work/results.json" "$work/watch.log" 6
python3 - "$work/watch.log" <<'PY' || fail "a job whose lease expired with the cut link did not resume"
import re, sys
watch = open(sys.argv[1]).read()
expired = re.findall(r"^job (\d+) .*running -> queued.*expired", watch, re.M)
assert expired, "no lease expired while the link was down"
resumed = re.findall(r"^job (\d+) .*resumed from the checkpoint", watch, re.M)
assert set(resumed) >= set(expired), f"expired {expired}, resumed {resumed}"
print(f"passed: 6 jobs succeeded once each across two worker hosts; job(s) {', '.join(expired)} lost their lease with the cut link and resumed from a checkpoint")
PY
