# scenes/anand2008-base.yaml with the published study's contact, Walton and Braun's hysteretic
# spring (docs/physics.md, Contact), in place of the softened Hertz-Mindlin contact. The study does
# not publish k1; 2.0e3 N/m is the Hertz-Mindlin contact's secant stiffness F/delta under the
# settled bed's weight at the bin floor (about 7e-3 N per contact, delta = 4e-6 m), so that the
# bed's overlaps match. docs/studies.md compares the rates.
name: anand2008-base-walton-braun
seed: 1
particles:
  count: 6790
  diameter_m: 2.24e-3
  density_kg_m3: 2500
material:
  contact_model: walton_braun
  normal_stiffness_n_m: 2.0e3
  particle_particle: {restitution: 0.94, friction: 0.2}
  particle_wall: {restitution: 0.90, friction: 0.2}
hopper:
  bin_width_m: 0.12544      # 56 d
  bin_height_m: 0.16
  outlet_width_m: 0.025088  # 11.2 d
  half_angle_deg: 90        # flat bottom
  thickness_m: 5.6e-3       # 2.5 d
  thickness_boundary: periodic
discharge:
  end_mass_fraction: 0.8
