#!/usr/bin/env bash
# Particle-steps per second of the discharge phase of a scene (default anand2008-base), one
# thread, from the run's own JSON summary. Usage: bench/discharge.sh [SCENE]
set -euo pipefail
cd "$(dirname "$0")/.."
scene="${1:-scenes/anand2008-base.yaml}"
build/release/client/hopper run "$scene" --json --quiet | python3 -c "
import json, sys
j = json.load(sys.stdin)
for key in ['particles', 'dt_s', 'fill_steps', 'discharge_steps', 'neighbor_rebuilds', 'wall_s',
            'discharge_time_s',
            'particle_steps_per_s', 'discharge_particle_steps_per_s', 'discharge_rate_kg_s',
            'bulk_density_kg_m3', 'max_overlap_fraction']:
    print(f'{key:32s} {j.get(key)}')  # no rate: the key is absent"
