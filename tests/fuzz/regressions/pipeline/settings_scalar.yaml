# settings as a scalar: root["settings"]["fidelity"] throws YAML::BadSubscript (internal error)
name: x
settings: 5
stages: []
