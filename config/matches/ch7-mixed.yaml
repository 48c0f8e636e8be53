# The coordination experiments of Chapter 7 (docs/experiments.md): one AGILO and one Sparrow field player (the seed's mixed team),
# no goalie, nobody else on the field, no referee. The experiment runner
# places the robots and the ball itself.
#
# [ours] the lab radio: 95 % of the messages arrive, 30 ms + up to 40 ms
# late, one message per robot every 0.1 s (10 Hz).
# [seed] the estimation errors of Ch. 7.4.1 (9 cm own position, 25 cm
# teammates, 22 cm ball) are the robot types' figures; the ball's is the
# seed's flat 22 cm here — these robots never take the ball into a handler
# from their belief (the approach times are measured from the true state).
match:
  name: ch7-mixed
  seed: 2007
  mode: sync
field:
  preset: seed-lab
control:
  cycle_s: 0.05
referee:
  mode: off
radio:
  latency_s: 0.03
  latency_jitter_s: 0.04
  quality: 0.95
  min_interval_s: 0.1
perception:
  ball_sigma_m: 0.03
  ball_sigma_per_m: 0.04
teams:
  - name: Coordinators
    color: cyan
    goalie: none
    robots:
      - {number: 1, type: agilo}
      - {number: 2, type: sparrow}
  - name: Nobody
    color: magenta
    robots: []
