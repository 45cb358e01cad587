# Bridges to the outlet's lips (docs/studies.md): the outlet-width study at Bo = 7 with sharp lips,
# which hold no bridge (liquid.outlet_lip_radius_m: 0), against study-outlet-lip-plane.sweep.yaml,
# whose lips bridge as the walls' faces do (the default). 10 jobs of 2 to 3 minutes each.
name: study-outlet-lip-sharp
scene: anand2008-wet.yaml
combination: grid
axes:
  liquid.bond_number: [7]
  liquid.outlet_lip_radius_m: [0]
  hopper.outlet_width_m: [0.01344, 0.01792, 0.0224, 0.02688, 0.03136]   # 6, 8, 10, 12, 14 d
  seed: [1, 2]
