# The AGILO with rollers over its kicker plate: an active ball handler
# (docs/simulation.md#ball-handler), everything else the AGILO's. Chapter 5's
# approachBall -> dribbleBall sequence needs a dribble that can turn, which
# the passive rail cannot (docs/learning.md, dribbleBall); the bots in matches
# still play the passive AGILO (docs/experiments.md, Chapter 5).
name: agilo-rollers
base: agilo
description: the AGILO with rollers that grip the ball in the V guide rail
handler:
  grip_mps2: 2.5      # [assumed] the dribble keeps the ball's acceleration within 60 % of this
