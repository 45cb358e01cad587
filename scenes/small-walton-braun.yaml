# The small hopper with the published study's contact: Walton and Braun's hysteretic linear spring
# (docs/physics.md, Contact), loading on k1 = material.normal_stiffness_n_m and unloading on
# k2 = k1/e^2, so that each pair's restitution is e = sqrt(k1/k2); no dashpot. The tangential
# spring is linear, (2/7) k1, capped by Coulomb friction (the study's Walton tangential law without
# its partial-slip softening).
name: small-walton-braun
seed: 1
particles: {count: 1000, diameter_m: 2.24e-3, density_kg_m3: 2500}
material:
  contact_model: walton_braun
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
