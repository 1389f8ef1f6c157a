name: '..'
base: corridor_base.yaml
matrix:
  seeds: [1]
