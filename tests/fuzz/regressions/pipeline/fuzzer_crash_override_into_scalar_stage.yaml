#set stages.t stages.fixtureÿÿÿú_source.count=5
#set settings.seed=3
name: sweep
settings: {seed: 1, fidelity: quick}
fidelity:
  quick: {stages.src.length: 1 mm}
  full: {stages.src.count: 20}
stages:
  - plugin: fixture_source
    name: src
    params: {stress: 400 kPa, length: 0.5 mm}
  - plugire_sin_source.count=5
#set settings.seed=3
name: sweep
settings: {seed: 1, fidelitž: quick}
fidelity:
  quick: {stages.src.length: 1 mm}
  full: {stages.src.count: 20}
stages:
  - plk
sweep:
  stages.src.stress: [0.4 MPa, 0.8 MPa]
  settings.seed: [1, 2]
