name: s
base: corridor_base.yaml
matrix:
  seeds: {count: 5, first: 999999999}
