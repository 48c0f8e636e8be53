#!/usr/bin/python3
"""A whole midsize bot in Python: it runs at the ball it sees and kicks.
  bot.py --server 127.0.0.1:28700 --team NAME --number N --token T"""
import argparse
import math

import midsize

args = argparse.ArgumentParser(description=__doc__)
for option in ("--server", "--team", "--token"):
    args.add_argument(option, required=True)
args.add_argument("--number", type=int, required=True)
a = args.parse_args()

agent = midsize.Agent(a.server, a.team, a.number, a.token, name="bot.py")
cycles = 0
while (p := agent.next_percept()) is not None:
    v = omega = kick = 0.0
    if p.ball_seen:
        dx, dy = p.ball_position.x - p.own_pose.x, p.ball_position.y - p.own_pose.y
        turn = math.remainder(math.atan2(dy, dx) - p.own_pose.theta, 2 * math.pi)
        omega = 2.0 * turn
        v = 1.0 if abs(turn) < 0.5 else 0.0
        kick = 3.0 if math.hypot(dx, dy) < 0.4 else 0.0  # the referee may forbid it
    else:
        omega = 1.0  # turn to look for it
    agent.command(p.cycle, v_mps=v, omega_radps=omega, kick_speed_mps=kick)
    cycles += 1
print("bot.py: %s #%d played %d cycles" % (a.team, a.number, cycles))
