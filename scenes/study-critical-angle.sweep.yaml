# The critical half-angle with replicates (docs/studies.md): does theta_c fall with cohesion? The
# half-angle study's wedge bin (anand2008-wet-wedge, outlet 11.2 d) dry, at Bo = 3.51 and 7, and
# at a stronger cohesion, Bo = 10; angles 40-90 degrees with 5 degrees at the knee, three seeds:
# 72 jobs. Seeds vary slowest, so a sweep stopped early has whole seeds.
name: study-critical-angle
scene: anand2008-wet-wedge.yaml
combination: grid
axes:
  seed: [1, 2, 3]
  liquid.bond_number: [0, 3.51, 7, 10]
  hopper.half_angle_deg: [40, 50, 55, 60, 70, 90]
