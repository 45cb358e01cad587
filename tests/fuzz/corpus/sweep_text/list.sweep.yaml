name: list seed
scene: small-wet.yaml
combination: list
axes:
  liquid.bond_number: [0, 3.5]
  hopper.thickness_boundary: [periodic, walls]
