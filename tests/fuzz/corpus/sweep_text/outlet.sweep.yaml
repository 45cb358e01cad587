name: fuzz seed
scene: small-flat.yaml
combination: grid
axes:
  hopper.outlet_width_m: [0.008, 0.010]
  seed: [1, 2]
