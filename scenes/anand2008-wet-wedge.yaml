# The wet base case (anand2008-wet: water, Bo = 3.5, V/V_p = 0.01) in a bin tall enough for a
# 20-degree wedge: the base of the half-angle study (scenes/study-half-angle.sweep.yaml).
name: anand2008-wet-wedge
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
  bin_height_m: 0.34        # room for a 20-degree wedge (0.14 m) and the bed above it
  outlet_width_m: 0.025088  # 11.2 d
  half_angle_deg: 30        # the angle sweep varies it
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
