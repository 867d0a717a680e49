name: good
description: two fixture stages
settings: {seed: 7, temperature_c: 40, fidelity: default}
stages:
  - plugin: fixture_source
    params:
      stress: 0.6 MPa
      length: 2 mm
      count: 4
      label: simulated
  - plugin: fixture_sink
    params: {fail: 0}
