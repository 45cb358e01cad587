# The small hopper with water bridges (Bo = 3.5 on these beads, V/V_p = 0.01, docs/physics.md, Reference scenes
# wet variants): for tests and a first try of the wet physics.
name: small-wet
seed: 1
particles: {count: 1000, diameter_m: 2.24e-3, density_kg_m3: 2500}
material:
  contact_model: hertz_mindlin
  youngs_modulus_pa: 5.0e7
  particle_particle: {restitution: 0.94, friction: 0.2}
  particle_wall: {restitution: 0.90, friction: 0.2}
hopper:
  bin_width_m: 0.0448       # 20 d
  bin_height_m: 0.12
  outlet_width_m: 0.01344   # 6 d
  half_angle_deg: 90
  thickness_m: 5.6e-3       # 2.5 d, periodic
liquid:
  surface_tension_n_m: 0.072  # water
  contact_angle_deg: 0
  content: 0.01               # V/V_p
  viscosity_pa_s: 1.0e-3
  min_gap_m: 2.24e-5          # d/100
discharge:
  end_mass_fraction: 0.7
