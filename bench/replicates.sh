#!/usr/bin/env bash
# Runs a scene for seeds 1..COUNT and prints one CSV row per run (the replicate scatter behind the
# regression tolerances and the stiffness study). Usage: bench/replicates.sh SCENE [COUNT] [LABEL]
set -euo pipefail
cd "$(dirname "$0")/.."
scene="$1"
count="${2:-6}"
label="${3:-$(basename "$scene" .yaml)}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for seed in $(seq 1 "$count"); do
  sed -e "s/^seed: .*//" "$scene" > "$tmp/scene.yaml"
  echo "seed: $seed" >> "$tmp/scene.yaml"
  build/release/client/hopper run "$tmp/scene.yaml" --quiet --json | python3 -c "
import json, sys
j = json.load(sys.stdin)
print(','.join(str(x) for x in ['$label', $seed, j['status'].removeprefix('RUN_STATUS_').lower(), j['dt_s'], j.get('discharge_rate_kg_s'),
      j['bulk_density_kg_m3'], j['settled_mean_overlap_fraction'], j['max_overlap_fraction'],
      j['wall_s'], j['particle_steps_per_s']]))"
done
