#!/usr/bin/python3
"""Watches a midsize match and prints the score whenever it changes, and at the end.
  observer.py --server 127.0.0.1:28700"""
import argparse

import midsize

args = argparse.ArgumentParser(description=__doc__)
args.add_argument("--server", default="127.0.0.1:28700")
a = args.parse_args()

watch = midsize.Observer(a.server, name="observer.py")
teams = [t.name for t in watch.welcome.match.teams]
print("watching match '%s': %s against %s" % (watch.welcome.match.name, teams[0], teams[1]), flush=True)
score = None
while (frame := watch.next_frame()) is not None:
    now = (frame.referee.score_team0, frame.referee.score_team1)
    if now != score:
        score = now
        print("%6.1f s  %s %d : %d %s" % (frame.sim_time_s, teams[0], now[0], now[1], teams[1]), flush=True)
print("final: %s %d : %d %s" % (teams[0], score[0], score[1], teams[1]) if score else "no frame seen")
