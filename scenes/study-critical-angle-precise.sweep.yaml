# The critical half-angle with replicates by precision (docs/studies.md): the critical-angle study
# (study-critical-angle.sweep.yaml) with 65 degrees added, so that the knee near 63 degrees is
# sampled every 5 degrees from 55 to 70, and with each point's seeds run until the 95% interval of
# its mean rate is within 2% (at least 3 seeds, at most 8). Resubmitted beside the first study it
# reuses its 72 runs (seeds 1-3).
name: study-critical-angle-precise
scene: anand2008-wet-wedge.yaml
combination: grid
seeds: {until_relative_ci: 0.02, min: 3, max: 8}
axes:
  liquid.bond_number: [0, 3.51, 7, 10]
  hopper.half_angle_deg: [40, 50, 55, 60, 65, 70, 90]
