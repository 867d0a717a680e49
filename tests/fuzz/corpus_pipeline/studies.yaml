name: paper
studies: [fixtures_good.yaml, fixtures_sweep_fidelity.yaml]
report:
  title: "t"
  compare:
    - {key: k, paper: 1.5, unit: MPa}
