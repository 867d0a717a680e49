# a fidelity override walks the stages; the first entry is a scalar: s["name"] throws YAML::BadSubscript
settings: {fidelity: quick}
fidelity:
  quick: {stages.src.length: 1 mm}
stages:
  - just a scalar
  - {plugin: fixture_source, name: src}
