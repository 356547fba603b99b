seed: 7
devices:
  - {id: 200, bit_error_rate: 1}
