"""The four roles of the midsize protocol over TCP: length-prefixed
protobuf Envelopes (docs/protocol.md), Hello first, then the role's messages."""

import socket
import time

from midsize.v1 import midsize_pb2 as pb
from midsize.v1 import team_pb2 as team

PROTOCOL_VERSION = 1
MAX_FRAME_BYTES = 64 * 1024  # the server's limit for a frame (proto/frame.hpp)


class ProtocolError(Exception):
    """The bytes from the server are not the protocol (a bad length prefix, a frame too large)."""


class Refused(Exception):
    """The server refused the Hello or a request; `code` is the ErrorCode's name."""

    def __init__(self, code, message):
        super().__init__("%s: %s" % (code, message))
        self.code = code
        self.message = message


def parse_server(text):
    """'HOST:PORT' (or '[V6]:PORT') as (host, port); ValueError naming the problem otherwise."""
    host, sep, port = text.rpartition(":")
    if not sep or not host or not port.isdigit() or not 1 <= int(port) <= 65535:
        raise ValueError("the server must be HOST:PORT with a port 1 .. 65535, not %r" % text)
    if host.startswith("[") and host.endswith("]"):
        host = host[1:-1]
    return host, int(port)


def _varint(n):
    out = bytearray()
    while True:
        b = n & 0x7F
        n >>= 7
        if n:
            out.append(b | 0x80)
        else:
            out.append(b)
            return bytes(out)


class Connection:
    """One TCP connection carrying framed Envelopes."""

    def __init__(self, host, port, timeout_s=5.0):
        try:
            self.sock = socket.create_connection((host, port), timeout=timeout_s)
        except OSError as e:
            raise ConnectionError("cannot reach %s:%d: %s" % (host, port, e.strerror or e)) from e
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.buf = b""

    def send(self, envelope):
        body = envelope.SerializeToString()
        self.sock.sendall(_varint(len(body)) + body)

    def _take_frame(self):
        length, shift, i = 0, 0, 0
        while True:
            if i >= len(self.buf):
                return None
            if i == 5:
                raise ProtocolError("a length prefix longer than 5 bytes")
            b = self.buf[i]
            length |= (b & 0x7F) << shift
            shift += 7
            i += 1
            if not b & 0x80:
                break
        if length > MAX_FRAME_BYTES:
            raise ProtocolError("a frame of %d bytes, over the limit of %d" % (length, MAX_FRAME_BYTES))
        if len(self.buf) - i < length:
            return None
        body, self.buf = self.buf[i:i + length], self.buf[i + length:]
        return body

    def receive(self, timeout_s=None):
        """The next Envelope; None when the server closed the connection or
        (with `timeout_s`) nothing came in time."""
        deadline = None if timeout_s is None else time.monotonic() + timeout_s
        while True:
            body = self._take_frame()
            if body is not None:
                env = pb.Envelope()
                env.ParseFromString(body)
                return env
            if deadline is not None:
                left = deadline - time.monotonic()
                if left <= 0:
                    return None
                self.sock.settimeout(left)
            else:
                self.sock.settimeout(None)
            try:
                chunk = self.sock.recv(65536)
            except socket.timeout:
                return None
            if not chunk:
                return None
            self.buf += chunk

    def close(self):
        self.sock.close()


class _Session:
    """Hello, then Welcome or the refusal."""

    def __init__(self, server, role, token="", name="python", **hello_fields):
        host, port = parse_server(server) if isinstance(server, str) else server
        self.conn = Connection(host, port)
        env = pb.Envelope()
        env.hello.protocol_version = PROTOCOL_VERSION
        env.hello.role = role
        env.hello.token = token
        env.hello.client_name = name
        for key, value in hello_fields.items():
            setattr(env.hello, key, value)
        self.conn.send(env)
        reply = self.conn.receive(timeout_s=10.0)
        if reply is None:
            raise ConnectionError("the server closed the connection before its Welcome")
        if reply.HasField("error"):
            raise Refused(pb.ErrorCode.Name(reply.error.code), reply.error.message)
        self.welcome = reply.welcome
        self.events = []  # MatchEvents that arrived between what the caller asked for
        # what the server said was wrong after the Hello (a command it refused, extras it
        # dropped): the session goes on, so these are kept, not raised
        self.errors = []

    def _keep(self, env):
        if env.HasField("event"):
            self.events.append(env.event)
        elif env.HasField("error"):
            self.errors.append(env.error)

    def _next(self, field, timeout_s):
        """The next Envelope's `field` (percept, world); None at the end or when the time ran out."""
        while True:
            env = self.conn.receive(timeout_s)
            if env is None:
                return None
            if env.HasField(field):
                return getattr(env, field)
            self._keep(env)

    def _reply(self, env, what):
        """Sends a request and waits for its ControlReply; a refusal raises Refused."""
        self.conn.send(env)
        while True:
            reply = self.conn.receive(timeout_s=10.0)
            if reply is None:
                raise ConnectionError("no answer to the " + what)
            if reply.HasField("control_reply"):
                return reply.control_reply
            if reply.HasField("error"):  # the request itself refused
                raise Refused(pb.ErrorCode.Name(reply.error.code), reply.error.message)
            self._keep(reply)

    def close(self):
        self.conn.close()


class Agent(_Session):
    """Plays one robot: a percept every cycle, a command in answer."""

    def __init__(self, server, team_name, number, token, name="python", robot_type=""):
        super().__init__(server, pb.ROLE_AGENT, token, name, team=team_name, player_number=number,
                         robot_type=robot_type)

    def next_percept(self, timeout_s=None):
        """The next Percept; None when the match is over (the server closed) or the time ran out."""
        return self._next("percept", timeout_s)

    def command(self, cycle, v_mps=0.0, omega_radps=0.0, kick_speed_mps=0.0, pan_rad=0.0, radio=b"",
                telemetry=None):
        """Answers the percept of `cycle`. `radio`: a payload for the team
        (radio_payload()); `telemetry`: a team_pb2.Telemetry or its bytes."""
        env = pb.Envelope()
        c = env.command
        c.cycle = cycle
        c.v_mps, c.omega_radps, c.kick_speed_mps, c.pan_rad = v_mps, omega_radps, kick_speed_mps, pan_rad
        if radio:
            c.radio_payload = radio
        if telemetry is not None:
            c.telemetry = telemetry_bytes(telemetry)
        self.conn.send(env)


class Observer(_Session):
    """Watches: a world frame every cycle, the match's events."""

    def __init__(self, server, name="python"):
        super().__init__(server, pb.ROLE_OBSERVER, "", name)

    def next_frame(self, timeout_s=None):
        """The next WorldFrame; None when the match is over or the time ran out."""
        return self._next("world", timeout_s)


class Control(_Session):
    """The control role (the server's control token): pause, step, resume, speed, seek, place."""

    def __init__(self, server, token, name="python"):
        super().__init__(server, pb.ROLE_CONTROL, token, name)

    def _request(self, fill):
        env = pb.Envelope()
        fill(env.control)
        reply = self._reply(env, "control request")
        return reply.ok, reply.message

    def pause(self):
        return self._request(lambda r: setattr(r, "pause", True))

    def resume(self):
        return self._request(lambda r: setattr(r, "resume", True))

    def step(self, cycles=1):
        return self._request(lambda r: setattr(r, "step_cycles", cycles))

    def speed(self, factor):
        return self._request(lambda r: setattr(r, "speed", factor))

    def seek(self, sim_time_s):
        return self._request(lambda r: setattr(r, "seek_s", sim_time_s))

    def place_ball(self, x_m, y_m):
        def fill(r):
            r.place_ball.position.x, r.place_ball.position.y = x_m, y_m
        return self._request(fill)

    def place_robot(self, team_index, number, x_m, y_m, theta_rad):
        def fill(r):
            r.place_robot.team, r.place_robot.number = team_index, number
            r.place_robot.pose.x, r.place_robot.pose.y, r.place_robot.pose.theta = x_m, y_m, theta_rad
        return self._request(fill)


class Referee(_Session):
    """The manual referee role (the server's referee token)."""

    def __init__(self, server, token, name="python"):
        super().__init__(server, pb.ROLE_REFEREE, token, name)

    def give(self, command, team_index=None):
        """A RefereeCommand by name ('STOP', 'KICKOFF', …): (True, what was given) or Refused."""
        env = pb.Envelope()
        req = env.referee_request
        req.command = pb.RefereeCommand.Value("REFEREE_COMMAND_" + command.upper())
        req.for_both_teams = team_index is None
        if team_index is not None:
            req.team = team_index
        return True, self._reply(env, "referee command").message


def radio_payload(belief):
    """A team_pb2.SharedBelief as the bytes a Command carries on the team radio."""
    return belief.SerializeToString()


def read_radio(percept):
    """The radio messages a percept delivered, as (sender number, SharedBelief);
    a payload that is not a SharedBelief is skipped."""
    out = []
    for message in percept.radio:
        belief = team.SharedBelief()
        try:
            belief.ParseFromString(message.payload)
        except Exception:  # noqa: BLE001 — protobuf raises DecodeError subclasses by version
            continue
        out.append((message.sender_number, belief))
    return out


def telemetry_bytes(telemetry):
    """A team_pb2.Telemetry (or bytes already) as a Command's telemetry field."""
    return telemetry if isinstance(telemetry, (bytes, bytearray)) else telemetry.SerializeToString()
