seed: 42
all:
  drop: 0.01
  bit_error_rate: 1e-5
  delay_ms: 0.5
devices:
  - {id: 7, drop: 1.0}
  - {id: 200, delay_ms: 2}
events:
  - {at: 2.5, servo: 7, error: overload}
  - {at: 3.0, servo: 9, error: [overheat, voltage], duration: 1.5}
  - {at: 5.0, power_cut: true}
