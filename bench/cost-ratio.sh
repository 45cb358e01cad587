#!/usr/bin/env bash
# The cost of scene A per particle-step relative to scene B, measured fairly on a shared machine.
# Usage: bench/cost-ratio.sh SCENE_A SCENE_B [END_MASS_FRACTION] [HOPPER_A] [HOPPER_B]
#
# Why this way: serial runs drift with the host's load (10-15% between runs minutes apart here),
# and two runs side by side on two cores differ by the cores' speeds (14% measured, swapping which
# run went first). So both runs share one core (taskset), concurrently: the scheduler alternates
# them in slices of a few milliseconds, both see the same machine, and each one's CPU time
# (user + system) divided by its particle-steps is its cost. Each scene ends at END_MASS_FRACTION
# discharged (default 0.3) so that the pair takes minutes, not a quarter of an hour. HOPPER_A/B
# default to build/release/client/hopper (give two builds to compare a change).
set -euo pipefail
cd "$(dirname "$0")/.."
scene_a="$1"
scene_b="$2"
end_fraction="${3:-0.3}"
hopper_a="${4:-build/release/client/hopper}"
hopper_b="${5:-build/release/client/hopper}"
core="${COST_RATIO_CORE:-0}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

for side in a b; do
  scene_var="scene_$side"
  sed -e "s/^\( *end_mass_fraction:\).*/\1 $end_fraction/" "${!scene_var}" > "$tmp/$side.yaml"
  grep -q "end_mass_fraction: $end_fraction" "$tmp/$side.yaml" ||
    { echo "cost-ratio: ${!scene_var} has no discharge.end_mass_fraction line to set" >&2; exit 2; }
done

/usr/bin/time -f "%U %S" -o "$tmp/a.time" taskset -c "$core" "$hopper_a" run "$tmp/a.yaml" --quiet --json > "$tmp/a.json" &
/usr/bin/time -f "%U %S" -o "$tmp/b.time" taskset -c "$core" "$hopper_b" run "$tmp/b.yaml" --quiet --json > "$tmp/b.json" &
wait

python3 - "$tmp" "$scene_a" "$scene_b" <<'EOF'
import json, sys
tmp, name_a, name_b = sys.argv[1:]
cost = {}
for side, name in (("a", name_a), ("b", name_b)):
    run = json.load(open(f"{tmp}/{side}.json"))
    user, system = map(float, open(f"{tmp}/{side}.time").read().split())
    particle_steps = run["particle_steps_per_s"] * run["wall_s"]
    cost[side] = (user + system) / particle_steps
    print(f"{side}: {name}: {run['status']}, {run['steps']} steps, {run['neighbor_rebuilds']} rebuilds, "
          f"CPU {user + system:.1f} s, {1 / cost[side]:.4g} particle-steps per CPU second, "
          f"rate {run['discharge_rate_kg_s']:.5g} kg/s")
print(f"cost ratio a/b per particle-step: {cost['a'] / cost['b']:.3f}")
EOF
