hopper:
  bin_width_m: 0.06
  bin_height_m: 0.12
  outlet_width_m: 0.012
  half_angle_deg: 90
particles:
  count: 300
  diameter_m: 0.002
  density_kg_m3: 2500
