# Stress levels 0.4, 0.6 and 0.8 MPa (Ye et al. 2020, section 4.1, Figure 12 a and b).
name: stress_levels
description: The creep test of creep_validation at three stress levels, same specimen (same seed).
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
  stages.loading.stress: [0.4 MPa, 0.6 MPa, 0.8 MPa]
report:
  title: "Influence of the stress level"
  paper: "Section 4.1, Figure 12"
  figures:
    - {id: strain, title: "Axial strain vs time", paper: "Figure 12", x: time_s, y: strain, x_label: "time (s)",
       y_label: "axial strain", curves: "*"}
    - {id: compliance, title: "Creep compliance vs time", paper: "Figure 12", x: time_s, y: compliance,
       x_label: "time (s)", y_label: "creep compliance (1/MPa)", curves: "*"}
  trends:
    - statement: "creep strain rises with stress level"
      paper: "Figure 12a"
      over: stages.loading.stress
      metric: creep_strain_end_of_hold
      expect: increasing
      why_if_disagree: "Our strain does not rise with the stress: see the creep-compliance trend below."
    - statement: "creep compliance rises with stress level"
      paper: "Figure 12b"
      over: stages.loading.stress
      metric: creep_compliance_end_of_hold_per_mpa
      expect: increasing
      tolerance: 0.01
      why_if_disagree: >-
        Our contacts are linear viscoelastic (Burger's) and bonded, and the specimen deforms by a fraction of a
        percent: the response is then linear in the load, so strain scales with stress and the compliance
        (strain / stress) cannot depend on it. Only slip at the friction limit (0.7), contacts opening, or a
        stress-dependent contact law (e.g. the burgers_powerlaw plugin) would make it rise, as the paper's does.
      why_if_agree: "The rise comes from frictional slip and contacts opening, the model's only nonlinearities."
  tables:
    - title: "Results per member"
      columns: [creep_strain_end_of_hold, creep_compliance_end_of_hold_per_mpa, creep_rate_initial_per_s,
                creep_rate_isokinetic_per_s, burgers_fit_r2]
