# The match `./midsize match` and `midsize-match` play by default: a mixed
# team (AGILO and Sparrow robots, two labs' bots in one team) against an
# AGILO team, on the seed's lab field, in sync mode.
match:
  name: mixed-vs-agilo
  seed: 2007
  mode: sync
field:
  preset: seed-lab
control:
  cycle_s: 0.05
referee:
  mode: active
  half_duration_s: 120      # two short halves; the MSL plays 15 min halves
  half_time_break_s: 5
radio:
  latency_s: 0.02
  quality: 1.0
# [assumed] the labs' ball detectors: a camera's error grows with the
# distance. 3 cm + 4 cm per metre is the seed's 0.22 m (Ch. 7.4.1, the error
# of its whole state estimate) at 4.75 m; with a flat 0.22 m no bot could take
# a ball into its handler. Every other error keeps the robot types' seed
# figures.
perception:
  ball_sigma_m: 0.03
  ball_sigma_per_m: 0.04
teams:
  - name: Mixed
    color: cyan
    robots:
      - {number: 1, type: agilo}
      - {number: 2, type: sparrow}
      - {number: 3, type: agilo}
      - {number: 4, type: sparrow}
  - name: AGILO
    color: magenta
    robots:
      - {number: 1, type: agilo}
      - {number: 2, type: agilo}
      - {number: 3, type: agilo}
      - {number: 4, type: agilo}
