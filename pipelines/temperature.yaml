# Temperature 25, 40 and 60 C with the Table 2 parameters (Ye et al. 2020, section 4.3, Figure 16).
name: temperature
description: The creep test at 0.6 MPa with the Burger's parameters of Table 2 at each temperature.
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
  - plugin: loading
    params: {stress: 0.6 MPa, duration: 3 h}
  - plugin: postprocess
sweep:
  settings.temperature_c: [25, 40, 60]
report:
  title: "Influence of temperature"
  paper: "Section 4.3, Figure 16"
  figures:
    - {id: strain, title: "Axial strain vs time", paper: "Figure 16", x: time_s, y: strain, x_label: "time (s)",
       y_label: "axial strain", curves: "*"}
    - {id: compliance, title: "Creep compliance vs time", paper: "Figure 16", x: time_s, y: compliance,
       x_label: "time (s)", y_label: "creep compliance (1/MPa)", curves: "*"}
  trends:
    - statement: "creep compliance rises with temperature"
      paper: "Figure 16"
      over: settings.temperature_c
      metric: creep_compliance_end_of_hold_per_mpa
      expect: increasing
      why_if_disagree: "Table 2's moduli and viscosities all fall with temperature, so this should agree: a finding."
  tables:
    - title: "Results per member"
      columns: [creep_strain_end_of_hold, creep_compliance_end_of_hold_per_mpa, creep_rate_initial_per_s,
                creep_rate_isokinetic_per_s, burgers_fit_r2]
