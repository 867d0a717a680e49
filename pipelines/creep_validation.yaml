# Uniaxial compression creep at 0.6 MPa and 40 C (Ye et al. 2020, sections 2.3 and 3.4, Figures 6 and 9).
name: creep_validation
description: >-
  The digital specimen (coarse aggregate clumps from Table 1, mortar spheres, 4 % air voids) under a constant
  0.6 MPa for 3 h at 40 C, with Burger's contacts from Table 2 through Eq. 1 and Eq. 2.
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
    # Each safe point inside the loading stage drops the solver's preconditioner (bit-identical resume); at
    # this size that was a 7-10 minute factorisation before the multigrid solver (now a 2-7 s set-up). Kept at
    # none inside the stage, as in the measured full run of 2026-12-18 (datasets/README.md).
    stages.loading.safe_point_samples: 1000000
stages:
  - plugin: gradation
  - plugin: clumps
  - plugin: mortar_fill
  - plugin: air_voids
  - plugin: contact_assignment
  - plugin: loading
    params: {stress: 0.6 MPa, duration: 3 h}
  - plugin: postprocess
report:
  title: "Creep validation: uniaxial creep at 0.6 MPa, 40 C"
  paper: "Sections 2.3 and 3.4, Figures 6 and 9"
  text: >-
    The paper's laboratory curve (Figure 6) is not published as data; the text gives its initial and isokinetic
    creep rates, which are compared here with ours.
    Fidelity (seed 1, --fidelity quick / default measured on 2026-12-20, at any thread count; full on
    2026-12-18 at two threads, when a run's numbers still depended on its thread count): strain at the end of
    the 3 h hold 1.05e-3 (quick, 12 x 12 x 24 mm, 2.5 mm mortar spheres, 1,701 particles), 1.02e-3
    (default, 20 x 20 x 40 mm, 3 mm, 7,859 particles) and 2.33e-3 (full, the paper's 40 x 40 x 80 mm with
    L = 1 mm, 169,157 particles, 435,826 bonded contacts); initial creep rate 4.47e-7, 4.29e-7 and
    9.12e-7 1/s; isokinetic 5.64e-8, 5.63e-8 and 1.39e-7 1/s. The full specimen is 1.9 times as compliant
    as the default one at the end of the loading ramp and 2.3 times at the end of the hold: the
    Eq. 1 / Eq. 2 conversion, which sets every contact's stiffness from the sphere size, does not give the same
    macro stiffness at every sphere size, so the coarse fidelities are stiffer than the paper's specimen. At full
    fidelity the isokinetic rate (1.39e-7 1/s) is within 2% of the paper's 1.37e-7; the initial rate (9.12e-7)
    is a quarter of its 3.67e-6 (our rate is the slope over the first samples of the hold; the paper does not
    say over what time it measured). The dashed curve is the full run's
    (datasets/creep_validation_full_fidelity.csv; 72 min of loading on two cores).
  figures:
    - {id: strain, title: "Axial strain vs time", paper: "Figure 9: simulated and laboratory creep at 0.6 MPa, 40 C", x: time_s, y: strain, x_label: "time (s)",
       y_label: "axial strain", curves: "*",
       reference: {csv: ../datasets/creep_validation_full_fidelity.csv, label: "full fidelity, seed 1 (measured here)", curves: "*"}}
    - {id: compliance, title: "Creep compliance vs time", paper: "Figure 9: simulated and laboratory creep at 0.6 MPa, 40 C", x: time_s, y: compliance,
       x_label: "time (s)", y_label: "creep compliance (1/MPa)", curves: "*",
       reference: {csv: ../datasets/creep_validation_full_fidelity.csv, label: "full fidelity, seed 1 (measured here)", curves: "*"}}
  compare:
    - {key: creep_rate_initial_per_s, label: "initial creep rate", paper: 3.67e-6, unit: "1/s", where: "Section 2.3"}
    - {key: creep_rate_isokinetic_per_s, label: "isokinetic creep rate", paper: 1.37e-7, unit: "1/s", where: "Section 2.3"}
