particles: {count: 300, diameter_m: 0.002}
liquid:
  bond_number: nan
  liquid_fraction: -1
seed: 1.5
