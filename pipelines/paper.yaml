# Every study of Ye et al. (2020), in the paper's order. `creepdem run pipelines/paper.yaml` runs them all into one
# folder with one report; settings given on the command line (--fidelity, --seed) apply to every study.
name: paper
description: Every study of "Study on creep behavior of asphalt mixture based on discrete element method" (2020).
settings: {fidelity: default}
studies:
  - burgers_fit.yaml
  - micro_parameters.yaml
  - creep_validation.yaml
  - aggregate_positions.yaml
  - stress_levels.yaml
  - aggregate_homogeneity.yaml
  - mortar_homogeneity.yaml
  - temperature.yaml
report:
  title: "Ye et al. (2020) reproduced with creepdem"
