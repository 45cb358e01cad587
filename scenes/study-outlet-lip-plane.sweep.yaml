# Bridges to the outlet's lips (docs/studies.md): the outlet-width study at Bo = 7 with lips that
# bridge as the walls' faces do (the default: no liquid.outlet_lip_radius_m), the reference for
# study-outlet-lip-sharp.sweep.yaml. The same jobs as study-outlet-width's at Bo = 7.
name: study-outlet-lip-plane
scene: anand2008-wet.yaml
combination: grid
axes:
  liquid.bond_number: [7]
  hopper.outlet_width_m: [0.01344, 0.01792, 0.0224, 0.02688, 0.03136]   # 6, 8, 10, 12, 14 d
  seed: [1, 2]
