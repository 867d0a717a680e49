# a list where text belongs: as<std::string>() throws YAML::BadConversion
name: [a, b]
stages: []
