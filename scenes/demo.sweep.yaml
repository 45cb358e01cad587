# The demo's sweep (`hopper demo`): the small hopper's discharge rate against the outlet width,
# dry and with water bridges at Bo = 3.5, two seeds each. 16 jobs of about 10 s on one core.
name: demo-outlet-width-two-bond-numbers
scene: small-wet.yaml
combination: grid
axes:
  liquid.bond_number: [0, 3.5]
  hopper.outlet_width_m: [0.0112, 0.01344, 0.01568, 0.01792]   # 5, 6, 7 and 8 d
  seed: [1, 2]
