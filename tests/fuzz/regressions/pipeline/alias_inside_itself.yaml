# an alias of the stage inside itself
name: x
stages:
  - &a {plugin: fixture_source, params: {label: *a}}
