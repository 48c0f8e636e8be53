# The lab of the action-model experiments for the AGILO with rollers (its
# dribbleBall model, Chapter 5's Table 5.1): the seed's training field, one
# robot and nobody else, no referee. The episode runner places the robot,
# its goals and the ball itself.
match:
  name: episodes-agilo-rollers
  seed: 2007
  mode: sync
field:
  preset: seed-lab
physics:
  step_s: 0.01
  velocity_iterations: 8
  position_iterations: 3
control:
  cycle_s: 0.05
referee:
  mode: off
radio:
  latency_s: 0.02
  quality: 1.0
teams:
  - name: Learner
    color: cyan
    robots:
      - {number: 1, type: agilo-rollers, start: [0, 0, 0]}
  - name: Nobody
    color: magenta
    robots: []
