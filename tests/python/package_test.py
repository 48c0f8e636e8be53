"""The Python client package against a real midsize-server on loopback:
refusals, two agents of a team talking on the radio and reporting telemetry,
the control and referee roles, then the example bot playing a match while
the example observer prints the score.
Usage: package_test.py BIN_DIR PYTHON_PACKAGE_DIR EXAMPLES_DIR"""

import csv
import os
import subprocess
import sys
import tempfile

bin_dir, package_dir, examples = sys.argv[1], sys.argv[2], sys.argv[3]
sys.path.insert(0, package_dir)

import midsize  # noqa: E402
from midsize.v1 import team_pb2 as team  # noqa: E402

MATCH = """match: {name: python, seed: 5, mode: sync}
field: {preset: msl}
teams:
  - name: blue
    token: py-blue
    robots: [{number: 2, type: agilo, start: [-4, 1, 0]}, {number: 3, type: sparrow, start: [-4, -1, 0]}]
  - {name: red, token: py-red, robots: []}
"""

failures = 0
checks = 0


def check(ok, what):
    global failures, checks
    checks += 1
    print(("ok   " if ok else "FAIL ") + what, flush=True)
    if not ok:
        failures += 1


def start_server(config, record_dir, *extra):
    args = [os.path.join(bin_dir, "midsize-server"), "--config", config, "--port", "0", "--no-http",
            "--log-level", "warn"] + (["--record-dir", record_dir] if record_dir else ["--no-record"]) + list(extra)
    server = subprocess.Popen(args, stdout=subprocess.PIPE, text=True)
    ready = server.stdout.readline()
    fields = dict(part.split("=", 1) for part in ready.split() if "=" in part)
    return server, fields


with tempfile.TemporaryDirectory() as tmp:
    config = os.path.join(tmp, "match.yaml")
    with open(config, "w") as f:
        f.write(MATCH)

    # addresses and refusals
    try:
        midsize.parse_server("localhost")
        check(False, "HOST without :PORT is refused")
    except ValueError as e:
        check("HOST:PORT" in str(e), "HOST without :PORT is refused: %s" % e)
    check(midsize.parse_server("[::1]:28700") == ("::1", 28700), "an IPv6 address in brackets")

    server, ready = start_server(config, tmp, "--duration", "3")
    address = ready["listen"]
    try:
        try:
            midsize.Agent(address, "blue", 2, "wrong")
            check(False, "a wrong token is refused")
        except midsize.Refused as e:
            check(e.code == "ERROR_CODE_BAD_TOKEN", "a wrong token is refused: %s" % e)

        # two agents of one team: the radio from 2 reaches 3, both report telemetry
        two = midsize.Agent(address, "blue", 2, "py-blue", name="py-two")
        three = midsize.Agent(address, "blue", 3, "py-blue", name="py-three")
        check(two.welcome.number == 2 and three.welcome.number == 3, "both robots claimed")
        control = midsize.Control(address, ready["control_token"])
        referee = midsize.Referee(address, ready["referee_token"])
        heard, cycles = [], 0
        while True:
            p2, p3 = two.next_percept(timeout_s=10), three.next_percept(timeout_s=10)
            if p2 is None or p3 is None:
                break
            heard += [(sender, b.sequence) for sender, b in midsize.read_radio(p3)]
            belief = team.SharedBelief(sender=2, sequence=p2.cycle + 1)
            belief.pose.x_mm = int(p2.own_pose.x * 1000)
            report = team.Telemetry(intention=team.INTENTION_APPROACH_BALL, interceptor=2)
            report.own_pose.x = p2.own_pose.x
            radio = midsize.radio_payload(belief) if p2.cycle % 4 == 0 else b""  # the radio's own rate
            two.command(p2.cycle, v_mps=1.0, radio=radio, telemetry=report)
            three.command(p3.cycle, omega_radps=0.5)
            cycles += 1
            if cycles == 10:
                check(control.pause()[0], "control: pause")
                ok, why = control.step(2)
                check(ok, "control: step 2 (%s)" % why)
                check(control.resume()[0], "control: resume")
                given, what = referee.give("STOP")
                check(given and "STOP" in what, "referee: STOP given (%s)" % what)
                try:
                    referee.give("SUBGOAL", team_index=0)
                    check(False, "a refused referee command raises")
                except midsize.Refused as e:
                    check(e.code == "ERROR_CODE_REFEREE_REFUSED", "a refused referee command: %s" % e)
        check(cycles >= 50, "the agents played the match to its end (%d cycles)" % cycles)
        check(len(heard) > 8 and all(sender == 2 for sender, _ in heard),
              "the radio from 2 reached 3 (%d messages)" % len(heard))
        check(not two.errors, "nothing 2 sent was refused: %s" % [e.message for e in two.errors])
    finally:
        server.wait(timeout=30)
    logs = [f for f in os.listdir(tmp) if f.endswith(".mslog")]
    check(len(logs) == 1, "the match was recorded")
    if logs:
        out = os.path.join(tmp, "tables")
        subprocess.run([os.path.join(bin_dir, "midsize-replay"), "export", os.path.join(tmp, logs[0]), "--csv", out],
                       check=True, stdout=subprocess.DEVNULL)
        with open(os.path.join(out, "telemetry.csv")) as f:
            rows = [r for r in csv.DictReader(f) if r["number"] == "2"]
        check(len(rows) > 20 and all(r["intention"] == "INTENTION_APPROACH_BALL" and r["interceptor"] == "2"
                                     for r in rows), "the telemetry sent is in the recording (%d rows)" % len(rows))

    # the example bot plays a match while the example observer prints the score
    solo = os.path.join(tmp, "solo.yaml")
    with open(solo, "w") as f:
        f.write(MATCH.replace(", {number: 3, type: sparrow, start: [-4, -1, 0]}", ""))
    server, ready = start_server(solo, None, "--duration", "4")
    try:
        env = {**os.environ, "PYTHONPATH": package_dir}
        observer = subprocess.Popen([sys.executable, os.path.join(examples, "observer.py"), "--server", ready["listen"]],
                                    stdout=subprocess.PIPE, text=True, env=env)
        # the bot starts only once the observer is in: a one-robot match starts with its robot
        # and ends 4 sim seconds later, before a slow interpreter could say Hello
        joined = observer.stdout.readline()
        check(joined.startswith("watching match"), "the example observer joined: %r" % joined)
        bot = subprocess.run([sys.executable, os.path.join(examples, "bot.py"), "--server", ready["listen"], "--team",
                              "blue", "--number", "2", "--token", "py-blue"], capture_output=True, text=True,
                             timeout=120, env=env)
        check(bot.returncode == 0 and "played" in bot.stdout, "the example bot played: %s%s" % (bot.stdout, bot.stderr))
        seen = observer.communicate(timeout=60)[0]
        check("final: blue 0 : 0 red" in seen, "the example observer printed the score: %r" % seen)
    finally:
        server.wait(timeout=30)

print("%d passed, %d failed" % (checks - failures, failures))
sys.exit(1 if failures else 0)
