# The study's liquid-content figure (docs/physics.md, Correlations): discharge rate against the bridge volume
# V/V_p at Bo = 3.5 (water), two seeds each: 10 jobs. The rate falls as the content rises.
name: study-liquid-content
scene: anand2008-wet.yaml
combination: grid
axes:
  liquid.content: [0.001, 0.005, 0.01, 0.02, 0.05]
  seed: [1, 2]
