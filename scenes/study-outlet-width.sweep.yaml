# The study's first figure (docs/physics.md, Correlations): discharge rate against outlet width at four Bond
# numbers (0 is dry), two seeds each, on the base hopper: 40 jobs of 2 to 3 minutes each.
# `hopper fit` gives the Beverloo C and k per Bond number and C(Bo).
name: study-outlet-width
scene: anand2008-wet.yaml
combination: grid
axes:
  liquid.bond_number: [0, 1, 3.51, 7]
  hopper.outlet_width_m: [0.01344, 0.01792, 0.0224, 0.02688, 0.03136]   # 6, 8, 10, 12, 14 d
  seed: [1, 2]
