# Model criticism on the DEM, second fault (issue: model criticism): creep curves whose compliance grows with
# the load, which the base DEM (linear Burger's contacts) cannot show. The loop should name
# stress_nonlinearity, calibrate the burgers_powerlaw exponent on 0.4 and 0.8 MPa by DEM runs and predict 0.6.
name: discrepancy_stress
description: >-
  The creep_validation DEM specimen against creep curves at 0.4, 0.6 and 0.8 MPa (40 C, 3 h) with a
  stress-dependent compliance: base simulation, diagnosis, the burgers_powerlaw exponent calibrated on 0.4 and
  0.8 MPa, a new DEM run at 0.6 MPa.
settings: {seed: 1, fidelity: quick}
discrepancy:
  # SYNTHETIC curves with a known fault (EFFECT=stress scripts/make_discrepancy_dataset.sh): the quick DEM
  # specimen with Norton dashpots of exponent 2 in its mortar contacts. See datasets/README.md.
  measured: ../datasets/discrepancy_stress_measured.csv
  base: creep_validation.yaml
  calibrate_on: [c04, c08]
  iterations: 4
  tolerance: 0.01
report:
  title: "Model criticism on the DEM: a stress-dependent compliance"
  paper: "beyond the paper (the paper's Figure 12 b trend, which linear contacts cannot give)"
  text: >-
    Measured (synthetic, labelled: made by the DEM with power-law dashpots of exponent 2) against the base DEM
    and the extended DEM (burgers_powerlaw, its exponent calibrated on the 0.4 and 0.8 MPa curves only). The
    0.6 MPa curve is held out and the gain is measured there. The full diagnosis is in diagnosis/report.html.
  figures:
    - {id: heldout, title: "Held-out curve (0.6 MPa): measured, base DEM, extended DEM", x: time_s, y: strain,
       x_label: "time (s)", y_label: "axial strain", curves: ["c06_*"]}
    - {id: calibration, title: "Calibration curves (0.4, 0.8 MPa)", x: time_s, y: strain, x_label: "time (s)",
       y_label: "axial strain", curves: ["c04_*", "c08_*"]}
