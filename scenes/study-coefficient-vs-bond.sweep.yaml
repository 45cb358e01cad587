# C(Bo) over six Bond numbers (docs/studies.md): the base hopper wet at Bo = 0 (dry) to 7, three
# outlet widths each, one seed: 18 jobs of 2 to 3 minutes. `hopper fit` fits C at the dry k per
# Bond number and scores the three C(Bo) forms by AIC; with six Bond numbers the AIC has a chance
# to tell them apart, which sweep study-outlet-width's four could not.
name: study-coefficient-vs-bond
scene: anand2008-wet.yaml
combination: grid
axes:
  liquid.bond_number: [0, 1, 2, 3.51, 5, 7]
  hopper.outlet_width_m: [0.01792, 0.0224, 0.02688]   # 8, 10, 12 d
