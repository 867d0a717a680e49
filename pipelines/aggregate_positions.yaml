# Random aggregate arrangements at 0.6 MPa (Ye et al. 2020, section 3.5, Figures 10 and 11), and beyond the
# paper an ensemble of 10 arrangements for the spread of the creep curve.
name: aggregate_positions
description: >-
  The same specimen recipe with different random seeds: each seed gives another arrangement of the aggregates
  (and of the mortar and voids). Members 001-003 are the paper's three arrangements; all ten give the spread.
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
  settings.seed: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
report:
  title: "Random distribution of the aggregate"
  paper: "Section 3.5, Figures 10 and 11"
  figures:
    - {id: three_arrangements, title: "Creep curves of three arrangements", paper: "Figure 11", x: time_s, y: strain,
       x_label: "time (s)", y_label: "axial strain", curves: ["001_*", "002_*", "003_*"]}
    - {id: ensemble, title: "Creep curves of ten arrangements", x: time_s, y: strain, x_label: "time (s)",
       y_label: "axial strain", curves: "*"}
  trends:
    - statement: "curves differ between aggregate arrangements"
      paper: "Figure 11"
      over: settings.seed
      metric: creep_strain_end_of_hold
      expect: differs
      tolerance: 0.01
      why_if_disagree: >-
        The arrangements differ by less than 1 % at the end of the hold: at this fidelity the specimen holds enough
        aggregates that their arrangement averages out.
  tables:
    - title: "Results per member"
      columns: [creep_strain_end_of_hold, creep_compliance_end_of_hold_per_mpa, creep_rate_initial_per_s,
                creep_rate_isokinetic_per_s, burgers_fit_r2]
