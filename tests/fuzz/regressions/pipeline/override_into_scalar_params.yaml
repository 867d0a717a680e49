#set stages.fixture_source.count=2
# --set into a stage whose params is a scalar: s["params"][param] throws YAML::BadSubscript
name: x
stages:
  - plugin: fixture_source
    params: 7
