# The base case of Anand et al. (2008) in a bed 20 d thick instead of 2.5 d (periodic), with 8 times
# the particles (54 320): a scene for several threads (`hopper run --threads N`, bench/README.md).
name: anand2008-thick
seed: 1
particles:
  count: 54320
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
  thickness_m: 4.48e-2      # 20 d
  thickness_boundary: periodic
discharge:
  end_mass_fraction: 0.8
