# a unit exponent past int: 2 * 2000000000 overflows in parse_factor (UBSan: signed integer overflow)
name: x
stages:
  - plugin: fixture_source
    params: {length: 1 J^2000000000}
