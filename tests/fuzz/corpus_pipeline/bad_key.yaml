name: x
stages:
  - plugin: fixture_source
    params:
      stres: 1 MPa
      length: [1, 2]
