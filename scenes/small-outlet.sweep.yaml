# Discharge rate of the small flat hopper against the outlet width, two seeds each: a sweep that
# runs in about a minute on two workers (docs/sweeps.md).
name: small-outlet
scene: small-flat.yaml
combination: grid
axes:
  hopper.outlet_width_m: [0.0112, 0.01344, 0.01568]   # 5, 6 and 7 d
  seed: [1, 2]
