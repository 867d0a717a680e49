# Model criticism on the DEM, third fault (issue: model criticism): creep curves that accelerate late in the
# hold (tertiary creep), which the base DEM (undamaged Burger's contacts) cannot show. The loop should name
# tertiary_damage, calibrate the burgers_damage rate on 0.4 and 0.8 MPa by DEM runs and predict 0.6.
name: discrepancy_damage
description: >-
  The creep_validation DEM specimen against creep curves at 0.4, 0.6 and 0.8 MPa (40 C, 3 h) whose creep
  accelerates late: base simulation, diagnosis, the burgers_damage rate calibrated on 0.4 and 0.8 MPa, a new
  DEM run at 0.6 MPa.
settings: {seed: 1, fidelity: quick}
discrepancy:
  # SYNTHETIC curves with a known fault (EFFECT=damage scripts/make_discrepancy_dataset.sh): the quick DEM
  # specimen with Kachanov damage (damage_rate 6e-5 1/s, r = 2) in its mortar contacts. See datasets/README.md.
  measured: ../datasets/discrepancy_damage_measured.csv
  base: creep_validation.yaml
  calibrate_on: [c04, c08]
  iterations: 5
  tolerance: 0.01
report:
  title: "Model criticism on the DEM: tertiary creep"
  paper: "beyond the paper (the failure stage its Figure 9 lacks)"
  text: >-
    Measured (synthetic, labelled: made by the DEM with damaging contacts) against the base DEM and the
    extended DEM (burgers_damage, its damage rate calibrated on the 0.4 and 0.8 MPa curves only). The 0.6 MPa
    curve is held out and the gain is measured there. The full diagnosis is in diagnosis/report.html.
  figures:
    - {id: heldout, title: "Held-out curve (0.6 MPa): measured, base DEM, extended DEM", x: time_s, y: strain,
       x_label: "time (s)", y_label: "axial strain", curves: ["c06_*"]}
    - {id: calibration, title: "Calibration curves (0.4, 0.8 MPa)", x: time_s, y: strain, x_label: "time (s)",
       y_label: "axial strain", curves: ["c04_*", "c08_*"]}
