# Audit of the paper's Table 3 (micro parameters for PFC): recomputed from Table 2 by Eq. 1 (mortar-mortar)
# and Eq. 2 (aggregate-mortar), each of the 16 entries side by side with the printed value.
# Run from the repository root (the dataset paths are relative to the working directory):
#   creepdem run pipelines/micro_parameters.yaml --out /tmp/micro_parameters
name: micro_parameters
description: >-
  Table 3 of Ye et al. 2020 recomputed from Table 2 (40 C) by Eq. 1 and Eq. 2 with L = 1 mm, E = 55 GPa,
  nu = 0.5 (mortar, Eq. 1) and 0.25 (aggregate, Eq. 2); every entry compared with the printed value.
settings: {seed: 1, temperature_c: 40}
stages:
  - plugin: micro_parameters
    name: micro_parameters
    params:
      table2: datasets/table2_burgers.csv
      table3: datasets/table3_micro.csv
      temperature_c: 40 C
      nu_mortar: 0.5
      nu_eq2: 0.25
      nu_aggregate: 0.25
      aggregate_modulus: 55 GPa
      L: 1 mm
      tolerance: 0.01
report:
  title: "Table 3 audit: micro parameters from Eq. 1 and Eq. 2"
  text: >-
    Table 3 prints springs in "MPa/m" and dashpots in "MPa", neither a unit of a spring or a dashpot. The
    springs are compared in MN/m (= kN/mm, i.e. Eq. 1 in N/mm divided by 1000); the dashpots in 1e8 N*s/m,
    a scale inferred from c_kn because no named unit fits, so only their mantissas are tested. Entries within
    1 % count as reproduced. The unit-free ratio c_mn/c_kn (Table 3) against eta1/eta2 (Table 2) shows that
    no choice of unit reproduces both dashpot columns. The readings table lists every alternative tried
    (Table 2 column, Poisson's ratio, form of Eq. 2, unit scale).
  compare:
    - {key: micro_mortar_mortar_k_mn_n_per_m, label: "k_mn mortar-mortar (N/m; paper 2.20 x 1e6)", paper: 2.20e6, unit: "N/m", where: "Table 3"}
    - {key: micro_mortar_mortar_k_ms_n_per_m, label: "k_ms mortar-mortar (N/m; paper 0.73 x 1e6)", paper: 0.73e6, unit: "N/m", where: "Table 3"}
    - {key: micro_mortar_mortar_k_kn_n_per_m, label: "k_kn mortar-mortar (N/m; paper 1.42 x 1e6)", paper: 1.42e6, unit: "N/m", where: "Table 3"}
    - {key: micro_mortar_mortar_k_ks_n_per_m, label: "k_ks mortar-mortar (N/m; paper 0.47 x 1e6)", paper: 0.47e6, unit: "N/m", where: "Table 3"}
    - {key: micro_aggregate_mortar_k_mn_n_per_m, label: "k_mn aggregate-mortar (N/m; paper 2.20 x 1e6)", paper: 2.20e6, unit: "N/m", where: "Table 3"}
    - {key: micro_aggregate_mortar_k_ms_n_per_m, label: "k_ms aggregate-mortar (N/m; paper 1.76 x 1e6)", paper: 1.76e6, unit: "N/m", where: "Table 3"}
    - {key: micro_aggregate_mortar_k_kn_n_per_m, label: "k_kn aggregate-mortar (N/m; paper 1.42 x 1e6)", paper: 1.42e6, unit: "N/m", where: "Table 3"}
    - {key: micro_aggregate_mortar_k_ks_n_per_m, label: "k_ks aggregate-mortar (N/m; paper 0.57 x 1e6)", paper: 0.57e6, unit: "N/m", where: "Table 3"}
    - {key: micro_mortar_mortar_c_mn_n_s_per_m, label: "c_mn mortar-mortar (N*s/m; paper 40 x 1e8)", paper: 40e8, unit: "N*s/m", where: "Table 3"}
    - {key: micro_mortar_mortar_c_ms_n_s_per_m, label: "c_ms mortar-mortar (N*s/m; paper 13.3 x 1e8)", paper: 13.3e8, unit: "N*s/m", where: "Table 3"}
    - {key: micro_mortar_mortar_c_kn_n_s_per_m, label: "c_kn mortar-mortar (N*s/m; paper 9.2 x 1e8)", paper: 9.2e8, unit: "N*s/m", where: "Table 3"}
    - {key: micro_mortar_mortar_c_ks_n_s_per_m, label: "c_ks mortar-mortar (N*s/m; paper 13.33 x 1e8)", paper: 13.33e8, unit: "N*s/m", where: "Table 3"}
    - {key: micro_aggregate_mortar_c_mn_n_s_per_m, label: "c_mn aggregate-mortar (N*s/m; paper 40 x 1e8)", paper: 40e8, unit: "N*s/m", where: "Table 3"}
    - {key: micro_aggregate_mortar_c_ms_n_s_per_m, label: "c_ms aggregate-mortar (N*s/m; paper 16 x 1e8)", paper: 16e8, unit: "N*s/m", where: "Table 3"}
    - {key: micro_aggregate_mortar_c_kn_n_s_per_m, label: "c_kn aggregate-mortar (N*s/m; paper 19.2 x 1e8)", paper: 19.2e8, unit: "N*s/m", where: "Table 3"}
    - {key: micro_aggregate_mortar_c_ks_n_s_per_m, label: "c_ks aggregate-mortar (N*s/m; paper 3.68 x 1e8)", paper: 3.68e8, unit: "N*s/m", where: "Table 3"}
    - {key: table3_reproduced_count, label: "Table 3 entries reproduced within 1 % (of 16)", paper: 16, unit: "1", where: "Table 3"}
    - {key: table3_c_mn_over_c_kn_paper, label: "c_mn / c_kn of Table 3 (unit-free), beside eta1 / eta2 of Table 2 at 40 C", paper: 5.514, unit: "1", where: "Table 2 ratio"}
  tables:
    - {title: "Table 3 audit (ours from Eq. 1/2 vs printed)", csv: table3_audit.csv}
    - {title: "Every reading tried (Table 2 column, nu, form of Eq. 2, unit scale)", csv: table3_readings.csv}
