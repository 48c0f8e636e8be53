"""Scenario: a real midsize-server and the Python client on loopback.
Usage: agent_test.py SERVER_BINARY GENERATED_PYTHON_DIR"""

import os
import subprocess
import sys
import tempfile

sys.path.insert(0, sys.argv[2])
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from midsize_client import Agent  # noqa: E402

MATCH = """match: {name: python, seed: 5, duration_s: 600}
field: {preset: msl}
teams:
  - {name: blue, token: py-blue, robots: [{number: 3, type: sparrow, start: [-4, 0, 0]}]}
  - {name: red, token: py-red, robots: []}
perception: {own_position_sigma_m: 0.02}
"""

failures = 0


def check(ok, what):
    global failures
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures += 1


with tempfile.TemporaryDirectory() as tmp:
    path = os.path.join(tmp, "match.yaml")
    with open(path, "w") as f:
        f.write(MATCH)
    server = subprocess.Popen([sys.argv[1], "--config", path, "--port", "0", "--refbox-port0", "0",
                               "--refbox-port1", "0", "--no-record", "--log-level", "warn"],
                              stdout=subprocess.PIPE, text=True)
    try:
        ready = server.stdout.readline()
        port = int(ready.split("listen=")[1].split()[0].rsplit(":", 1)[1])
        try:
            Agent("127.0.0.1", port, "blue", 3, "wrong")
            check(False, "a wrong token is refused")
        except ConnectionError as e:
            check("ERROR_CODE_BAD_TOKEN" in str(e), "a wrong token is refused: " + str(e))
        agent = Agent("127.0.0.1", port, "blue", 3, "py-blue")
        check(agent.welcome.number == 3 and agent.welcome.match.robots[0].type == "sparrow",
              "welcome names the robot and its type")
        first = None
        cycles = []
        for _ in range(40):
            p = agent.next_percept()
            if p is None:
                break
            if first is None:
                first = p.own_pose.x
            cycles.append(p.cycle)
            agent.command(p.cycle, v_mps=1.5)
        check(cycles == list(range(40)), "percepts for cycles 0..39, one each")
        check(p is not None and p.own_pose.x - first > 1.0,
              "the robot drove forward (%.2f m)" % (p.own_pose.x - first if p else 0))
    finally:
        server.terminate()
        server.wait(timeout=10)

print("%d passed, %d failed" % (4 - failures, failures))
sys.exit(1 if failures else 0)
