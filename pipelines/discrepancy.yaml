# Model criticism on the DEM (issue: model criticism): creepdem finds what its simulation gets wrong against
# measured creep curves, names the cause, extends the model, calibrates the extension by DEM runs on part of
# the curves and measures the gain on the curves held out (core/include/creepdem/discrepancy.hpp).
name: discrepancy
description: >-
  The creep_validation DEM specimen against creep curves at 0.4, 0.6 and 0.8 MPa (40 C, 3 h):
  base simulation, diagnosis, the extension calibrated on 0.4 and 0.8 MPa, a new DEM run at 0.6 MPa.
settings: {seed: 1, fidelity: quick}
discrepancy:
  # SYNTHETIC curves with a known fault (scripts/make_discrepancy_dataset.sh): no measured curve of the paper's
  # mixture is published. See datasets/README.md.
  measured: ../datasets/discrepancy_measured.csv
  base: creep_validation.yaml
  calibrate_on: [c04, c08]
  iterations: 3
report:
  title: "Model criticism on the DEM: diagnosis, extension, held-out gain"
  paper: "beyond the paper"
  text: >-
    Measured (synthetic, labelled) against the base DEM and the extended DEM. The extension is calibrated on
    the 0.4 and 0.8 MPa curves only; the 0.6 MPa curve is held out and the gain is measured there. The full
    diagnosis (causes, scores, residuals, the macro extended model) is in diagnosis/report.html.
  figures:
    - {id: heldout, title: "Held-out curve (0.6 MPa): measured, base DEM, extended DEM", x: time_s, y: strain,
       x_label: "time (s)", y_label: "axial strain", curves: ["c06_*"]}
    - {id: calibration, title: "Calibration curves (0.4, 0.8 MPa)", x: time_s, y: strain, x_label: "time (s)",
       y_label: "axial strain", curves: ["c04_*", "c08_*"]}
