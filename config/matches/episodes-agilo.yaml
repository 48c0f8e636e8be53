# The lab of the action-model experiments (docs/learning.md): the seed's
# training field, one agilo robot and nobody else, no referee. The episode
# runner places the robot, its goals and the ball itself.
match:
  name: episodes-agilo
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
      - {number: 1, type: agilo, start: [0, 0, 0]}
  - name: Nobody
    color: magenta
    robots: []
