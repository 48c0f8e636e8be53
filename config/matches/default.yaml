# The default match: the seed's lab field, two mixed AGILO/Sparrow teams of four.
match:
  name: default
  seed: 2007
  mode: sync
field:
  preset: seed-lab
physics:
  step_s: 0.01              # see docs/simulation.md for why 10 ms
  velocity_iterations: 8
  position_iterations: 3
control:
  cycle_s: 0.05
referee:
  mode: active
  half_duration_s: 60       # a short demo match; the MSL plays 15 min halves
  half_time_break_s: 5
radio:
  latency_s: 0.02
  quality: 1.0
teams:
  - name: AGILO
    color: cyan
    robots:
      - {number: 1, type: agilo}
      - {number: 2, type: agilo}
      - {number: 3, type: agilo}
      - {number: 4, type: sparrow}
  - name: Sparrows
    color: magenta
    robots:
      - {number: 1, type: sparrow}
      - {number: 2, type: sparrow}
      - {number: 3, type: sparrow}
      - {number: 4, type: agilo}
