#!/usr/bin/env bash
# Discharge rate and cost of small-flat against Young's modulus, over replicate seeds: the
# evidence behind the softened E of the reference scenes (docs/stiffness.md). Prints one CSV row
# per run. Usage: bench/stiffness-study.sh [SCENE] (default scenes/small-flat.yaml)
set -euo pipefail
cd "$(dirname "$0")/.."
scene="${1:-scenes/small-flat.yaml}"
hopper=build/release/client/hopper
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "youngs_modulus_pa,seed,dt_s,rate_kg_s,bulk_density_kg_m3,settled_mean_overlap_fraction,max_overlap_fraction,wall_s,particle_steps_per_s"
for modulus in 1e7 5e7 2e8 1e9; do
  for seed in 1 2 3 4; do
    sed -e "s/youngs_modulus_pa: .*/youngs_modulus_pa: $modulus/" -e "s/^seed: .*/seed: $seed/" "$scene" > "$tmp/scene.yaml"
    "$hopper" run "$tmp/scene.yaml" --quiet --json | python3 -c "
import json, sys
j = json.load(sys.stdin)
print(','.join(str(x) for x in ['$modulus', $seed, j['dt_s'], j['discharge_rate_kg_s'], j['bulk_density_kg_m3'],
      j['settled_mean_overlap_fraction'], j['max_overlap_fraction'], j['wall_s'], j['particle_steps_per_s']]))"
  done
done
