# Weibull homogeneity of the mortar viscoelastic (Ye et al. 2020, section 4.2, Figure 15).
name: mortar_homogeneity
description: >-
  Micro-parameters of the mortar viscoelastic drawn from a Weibull distribution (Eq. 3) with homogeneity m and the mean kept at
  the nominal value; m = inf is the uniform specimen.
settings: {seed: 1, temperature_c: 40, fidelity: default}
fidelity:
  # quick: a 12 x 12 x 24 mm specimen (the paper's shape, 2.7% of its volume) with 2.5 mm mortar spheres, for the
  # tests (~5 s a creep test on one core); default: 20 x 20 x 40 mm (1/8 of the volume) with 3 mm mortar spheres
  # (~25 s on two cores); full: the paper's 40 x 40 x 80 mm with L = 1 mm.
  quick:
    stages.gradation.lx: 12 mm
    stages.gradation.ly: 12 mm
    stages.gradation.lz: 24 mm
    stages.gradation.mortar_diameter: 2.5 mm
  default:
    stages.gradation.lx: 20 mm
    stages.gradation.ly: 20 mm
    stages.gradation.lz: 40 mm
    stages.gradation.mortar_diameter: 3 mm
  full:
    stages.gradation.mortar_diameter: 1 mm
stages:
  - plugin: gradation
  - plugin: clumps
  - plugin: mortar_fill
  - plugin: air_voids
  - plugin: contact_assignment
  - plugin: weibull
    params: {target: mortar, m: inf}
  - plugin: loading
    params: {stress: 0.6 MPa, duration: 3 h}
  - plugin: postprocess
sweep:
  stages.weibull.m: [1.5, 3, 5, 10, inf]
report:
  title: "Homogeneity of the asphalt mortar"
  paper: "Section 4.2, Figure 15"
  figures:
    - {id: strain, title: "Axial strain vs time", paper: "Figure 15", x: time_s, y: strain, x_label: "time (s)",
       y_label: "axial strain", curves: "*"}
    - {id: compliance, title: "Creep compliance vs time", paper: "Figure 15", x: time_s, y: compliance,
       x_label: "time (s)", y_label: "creep compliance (1/MPa)", curves: "*"}
  trends:
    - statement: "creep strain falls as the homogeneity m rises"
      paper: "Figure 15"
      over: stages.weibull.m
      metric: creep_strain_end_of_hold
      expect: decreasing
      tolerance: 0.005
      why_if_disagree: >-
        With the mean of each parameter kept at its nominal value, scattering the mortar viscoelastic parameters changes the
        mean of their inverse (compliance-like terms) only at second order, and the network averages over
        thousands of contacts: our strain changes by less than the tolerance, or in the other direction.
  tables:
    - title: "Results per member"
      columns: [creep_strain_end_of_hold, creep_compliance_end_of_hold_per_mpa, creep_rate_initial_per_s,
                creep_rate_isokinetic_per_s, burgers_fit_r2]
