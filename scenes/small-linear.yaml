# The small hopper with the linear spring-dashpot contact (a linear spring and a viscous dashpot,
# docs/physics.md, Contact). Not the published study's contact: that is Walton and Braun's
# hysteretic spring (loading stiffness k1, unloading k2 = k1/e^2), material.contact_model:
# walton_braun (scenes/small-walton-braun.yaml).
name: small-linear
seed: 1
particles: {count: 1000, diameter_m: 2.24e-3, density_kg_m3: 2500}
material:
  contact_model: linear_spring_dashpot
  normal_stiffness_n_m: 2.0e3
  particle_particle: {restitution: 0.94, friction: 0.2}
  particle_wall: {restitution: 0.90, friction: 0.2}
hopper:
  bin_width_m: 0.0448       # 20 d
  bin_height_m: 0.12
  outlet_width_m: 0.01344   # 6 d
  half_angle_deg: 90
  thickness_m: 5.6e-3       # 2.5 d, periodic
discharge:
  end_mass_fraction: 0.7
