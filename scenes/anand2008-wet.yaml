# The base case of Anand et al. (2008) wet with water (docs/physics.md, Reference scenes wet variants): gamma =
# 0.072 N/m on 2.24 mm glass gives Bo = 3.5; V/V_p = 0.01, eta = 1e-3 Pa s, h_min = d/100.
name: anand2008-wet
seed: 1
particles:
  count: 6790
  diameter_m: 2.24e-3
  density_kg_m3: 2500
material:
  contact_model: hertz_mindlin
  youngs_modulus_pa: 5.0e7
  poisson_ratio: 0.3
  particle_particle: {restitution: 0.94, friction: 0.2}
  particle_wall: {restitution: 0.90, friction: 0.2}
hopper:
  bin_width_m: 0.12544      # 56 d
  bin_height_m: 0.16
  outlet_width_m: 0.025088  # 11.2 d
  half_angle_deg: 90        # flat bottom
  thickness_m: 5.6e-3       # 2.5 d
  thickness_boundary: periodic
liquid:
  surface_tension_n_m: 0.072  # water
  contact_angle_deg: 0
  content: 0.01               # V/V_p
  viscosity_pa_s: 1.0e-3
  min_gap_m: 2.24e-5          # d/100
discharge:
  end_mass_fraction: 0.8
