#!/usr/bin/env bash
# Does a new solver discharge at the old one's rate? Runs SCENE for seeds FIRST..FIRST+COUNT-1 with
# both binaries (two runs at a time, one per core), then compares the two samples of rates: each
# mean with its 95% interval, and Welch's two-sample t interval of the difference (new - old).
# Usage: bench/solver-comparison.sh SCENE OLD_HOPPER NEW_HOPPER [COUNT] [FIRST]
set -euo pipefail
cd "$(dirname "$0")/.."
scene="$1"
old="$2"
new="$3"
count="${4:-6}"
first="${5:-1}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
jobs=()
for seed in $(seq "$first" $((first + count - 1))); do
  sed -e "s/^seed: .*//" "$scene" > "$tmp/seed-$seed.yaml"
  echo "seed: $seed" >> "$tmp/seed-$seed.yaml"
  jobs+=("old $seed" "new $seed")
done
printf '%s\n' "${jobs[@]}" | xargs -P 2 -L 1 sh -c '
  hopper=$([ "$0" = old ] && echo "'"$old"'" || echo "'"$new"'")
  "$hopper" run "'"$tmp"'/seed-$1.yaml" --quiet --json > "'"$tmp"'/$0-$1.json"'
python3 - "$tmp" "$first" "$count" <<'PY'
import json, math, statistics, sys
tmp, first, count = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
# Two-sided 95% quantiles of Student's t for 1..30 degrees of freedom.
T95 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
       2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
       2.052, 2.048, 2.045, 2.042]
def t95(dof):
    return T95[min(max(int(dof), 1), 30) - 1]
rates = {}
for side in ("old", "new"):
    rates[side] = []
    for seed in range(first, first + count):
        run = json.load(open(f"{tmp}/{side}-{seed}.json"))
        rates[side].append(run["discharge_rate_kg_s"])
        print(f"{side} seed {seed}: {run['status']}, rate {run['discharge_rate_kg_s']:.5f} kg/s, "
              f"{run['steps']} steps, wall {run['wall_s']:.1f} s")
for side in ("old", "new"):
    r = rates[side]
    mean, sd = statistics.mean(r), statistics.stdev(r)
    print(f"{side}: mean {mean:.5f} kg/s, sd {sd:.5f}, 95% interval of the mean ±{t95(len(r) - 1) * sd / math.sqrt(len(r)):.5f}")
a, b = rates["new"], rates["old"]
va, vb = statistics.variance(a) / len(a), statistics.variance(b) / len(b)
diff = statistics.mean(a) - statistics.mean(b)
dof = (va + vb) ** 2 / (va ** 2 / (len(a) - 1) + vb ** 2 / (len(b) - 1))
half = t95(dof) * math.sqrt(va + vb)
verdict = "the same within the 95% interval" if abs(diff) <= half else "DIFFERENT at 95%"
print(f"new - old: {diff:+.5f} kg/s ({100 * diff / statistics.mean(b):+.2f}%), 95% interval "
      f"±{half:.5f} (Welch, {dof:.1f} dof): {verdict}")
PY
