name: x
scene: ../scenes/small-flat.yaml
combination: grid
axes: {seed: [1]}
