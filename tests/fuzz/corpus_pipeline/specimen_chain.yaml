name: specimen
settings: {seed: 1, temperature_c: 40}
stages:
  - plugin: gradation
    params:
      sieves: "2.36:100,1.18:78.1,0.6:49.1,0.3:38.3,0.15:27.5,0.075:16.9"
      lx: 12 mm
      ly: 12 mm
      lz: 24 mm
      mortar_diameter: 3 mm
      rho_aggregate: 2.7 g/cm^3
  - plugin: clumps
  - plugin: mortar_fill
    params: {porosity: 0.33, k_n: 1e6 N/m}
  - plugin: contact_assignment
    params:
      eta1: 2.52e6 MPa*s
      mortar_mortar_params: "k_mn=2e6, c_mn=4e9"
      wall_model: linear
  - plugin: weibull
    params: {m: 3, target: mortar}
  - plugin: loading
    params: {stress: 0.7 MPa, duration: 3 h, dt: 0.5 s, ramp_time: 10 s}
  - plugin: postprocess
