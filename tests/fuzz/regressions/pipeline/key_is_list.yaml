# a list as a key: check_keys calls as<std::string>() on it, YAML::BadConversion
name: x
[a, b]: 1
stages: []
