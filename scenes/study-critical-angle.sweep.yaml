# The critical half-angle with replicates (docs/studies.md): does theta_c fall with cohesion? The
# half-angle study's wedge bin (anand2008-wet-wedge, outlet 11.2 d) dry and at Bo = 7, angles
# 40-90 degrees with 5 degrees at the knee, three seeds: 36 jobs. Seeds vary slowest, so a sweep
# stopped early has whole seeds.
name: study-critical-angle
scene: anand2008-wet-wedge.yaml
combination: grid
axes:
  seed: [1, 2, 3]
  liquid.bond_number: [0, 7]
  hopper.half_angle_deg: [40, 50, 55, 60, 70, 90]
