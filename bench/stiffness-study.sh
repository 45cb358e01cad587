#!/usr/bin/env bash
# Discharge rate and cost of a scene (default small-flat) against Young's modulus, four seeds
# each: the evidence behind the softened E of the reference scenes (docs/stiffness.md).
# Usage: bench/stiffness-study.sh [SCENE]
set -euo pipefail
cd "$(dirname "$0")/.."
scene="${1:-scenes/small-flat.yaml}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "label,seed,status,dt_s,rate_kg_s,bulk_density_kg_m3,settled_mean_overlap_fraction,max_overlap_fraction,wall_s,particle_steps_per_s"
for modulus in 1e7 5e7 2e8 1e9; do
  sed -e "s/youngs_modulus_pa: .*/youngs_modulus_pa: $modulus/" "$scene" > "$tmp/E$modulus.yaml"
  bench/replicates.sh "$tmp/E$modulus.yaml" 4 "E=$modulus"
done
