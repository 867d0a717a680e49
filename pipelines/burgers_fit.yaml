# The Burger's fit of the mortar's bending creep (Ye et al. 2020, section 1.1, Table 2).
# The paper publishes only the fitted parameters, not the measured curves: the curves fitted here are
# RECONSTRUCTED from Table 2 (scripts/make_reconstructed_datasets.py, 0.5 % Gaussian noise, fixed seed), so
# this run checks that the fit recovers Table 2, not that Table 2 fits the authors' measurements.
# Run from the repository root (the dataset paths are relative to the working directory):
#   creepdem run pipelines/burgers_fit.yaml --out /tmp/burgers_fit
name: burgers_fit
description: >-
  Levenberg-Marquardt fit of J(t) = 1/E1 + t/eta1 + (1 - exp(-E2 t/eta2))/E2 to the bending creep curves
  reconstructed from Table 2 at 25, 40 and 60 C, compared with Table 2.
settings: {seed: 1, temperature_c: 40}
stages:
  - plugin: burgers_fit
    name: burgers_fit
    params:
      curves: datasets/bending_creep_reconstructed.csv
      reference: datasets/table2_burgers.csv
      output_file: burgers_fit.csv
report:
  title: "Burger's model of the asphalt mortar: fit of the bending creep curves (Table 2)"
  text: >-
    The paper's bending creep curves are not published; the curves here are reconstructed from Table 2
    (strain = sigma J(t), assumed nominal stress 0.1 MPa, 0.5 % Gaussian noise, seed 20200219; see
    datasets/README.md). Recovering Table 2 within the noise checks the fitting procedure and the data
    pipeline, not the paper's fit itself. R^2 of the paper is for its measured curves.
  figures:
    - id: bending_creep_fit
      title: "Bending creep (reconstructed from Table 2) and Burger's fit"
      x: time_s
      y: strain
      x_label: "time (s)"
      y_label: "strain (reconstructed, at 0.1 MPa)"
      paper: "Table 2 (the measured curves, Figure 1's test, are not published)"
      curves: "*reconstructed_bending_*"
  compare:
    - {key: fit_25C_E1_mpa, label: "E1, 25 C", paper: 1761.43, unit: MPa, where: "Table 2"}
    - {key: fit_25C_E2_mpa, label: "E2, 25 C", paper: 1315.283, unit: MPa, where: "Table 2"}
    - {key: fit_25C_eta1_mpa_s, label: "eta1, 25 C", paper: 4.03e6, unit: "MPa*s", where: "Table 2"}
    - {key: fit_25C_eta2_mpa_s, label: "eta2, 25 C", paper: 5.61e5, unit: "MPa*s", where: "Table 2"}
    # R^2: ours is for the reconstructed curves (0.5 % noise), the paper's for its measured ones.
    - {key: fit_25C_r2, label: "R^2, 25 C", paper: 0.997, unit: "1", where: "Table 2"}
    - {key: fit_40C_E1_mpa, label: "E1, 40 C", paper: 1105.924, unit: MPa, where: "Table 2"}
    - {key: fit_40C_E2_mpa, label: "E2, 40 C", paper: 705.477, unit: MPa, where: "Table 2"}
    - {key: fit_40C_eta1_mpa_s, label: "eta1, 40 C", paper: 2.52e6, unit: "MPa*s", where: "Table 2"}
    - {key: fit_40C_eta2_mpa_s, label: "eta2, 40 C", paper: 4.57e5, unit: "MPa*s", where: "Table 2"}
    - {key: fit_40C_r2, label: "R^2, 40 C", paper: 0.999, unit: "1", where: "Table 2"}
    - {key: fit_60C_E1_mpa, label: "E1, 60 C", paper: 745.94, unit: MPa, where: "Table 2"}
    - {key: fit_60C_E2_mpa, label: "E2, 60 C", paper: 480.807, unit: MPa, where: "Table 2"}
    - {key: fit_60C_eta1_mpa_s, label: "eta1, 60 C", paper: 1.94e6, unit: "MPa*s", where: "Table 2"}
    - {key: fit_60C_eta2_mpa_s, label: "eta2, 60 C", paper: 3.24e5, unit: "MPa*s", where: "Table 2"}
    - {key: fit_60C_r2, label: "R^2, 60 C", paper: 0.997, unit: "1", where: "Table 2"}
  tables:
    - {title: "Burger's parameters fitted to the reconstructed curves vs Table 2", csv: burgers_fit.csv}
