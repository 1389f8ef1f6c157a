name: s
matrix:
  scenario: {z: /dev/zero}
  seeds: [1]
