# The base case (anand2008-base.yaml) in a wedge hopper of half-angle 60 deg (docs/physics.md, Reference scenes).
name: anand2008-wedge-60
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
  bin_height_m: 0.19
  outlet_width_m: 0.025088  # 11.2 d
  half_angle_deg: 60
  thickness_m: 5.6e-3       # 2.5 d
  thickness_boundary: periodic
discharge:
  end_mass_fraction: 0.8
