# a mapping as the plugin name: YAML::BadConversion
name: x
stages:
  - plugin: {fixture_source: 1}
