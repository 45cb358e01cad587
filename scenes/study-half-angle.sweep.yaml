# The study's hopper-angle figure (docs/physics.md, Correlations): discharge rate against the half-angle of
# the wedge at three Bond numbers (0 is dry), outlet 11.2 d: 24 jobs. The critical angle, below
# which the rate rises above its high-angle plateau, falls as Bo rises.
name: study-half-angle
scene: anand2008-wet-wedge.yaml
combination: grid
axes:
  liquid.bond_number: [0, 3.51, 7]
  hopper.half_angle_deg: [20, 30, 40, 50, 60, 70, 80, 90]
