"""A minimal midsize client in Python, written from docs/protocol.md and
proto/midsize/v1/midsize.proto alone: frames, Hello/Welcome, percepts and
commands. Needs Debian's python3-protobuf and the generated midsize_pb2."""

import socket

from midsize.v1 import midsize_pb2 as pb

MAX_FRAME = 64 * 1024


def encode_varint(n):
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
    def __init__(self, host, port, timeout_s=5.0):
        self.sock = socket.create_connection((host, port), timeout=timeout_s)
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.buf = b""

    def send(self, envelope):
        body = envelope.SerializeToString()
        self.sock.sendall(encode_varint(len(body)) + body)

    def _take_frame(self):
        length, shift, i = 0, 0, 0
        while True:
            if i >= len(self.buf):
                return None
            if i == 5:
                raise ValueError("bad length prefix")
            b = self.buf[i]
            length |= (b & 0x7F) << shift
            shift += 7
            i += 1
            if not b & 0x80:
                break
        if length > MAX_FRAME:
            raise ValueError("frame too large")
        if len(self.buf) - i < length:
            return None
        body, self.buf = self.buf[i:i + length], self.buf[i + length:]
        return body

    def receive(self):
        """The next Envelope, or None when the server closed the connection."""
        while True:
            body = self._take_frame()
            if body is not None:
                env = pb.Envelope()
                env.ParseFromString(body)
                return env
            chunk = self.sock.recv(65536)
            if not chunk:
                return None
            self.buf += chunk

    def close(self):
        self.sock.close()


class Agent:
    """Joins one robot; then answer every percept with a command."""

    def __init__(self, host, port, team, number, token, name="python"):
        self.conn = Connection(host, port)
        hello = pb.Envelope()
        hello.hello.protocol_version = 1
        hello.hello.role = pb.ROLE_AGENT
        hello.hello.team = team
        hello.hello.player_number = number
        hello.hello.token = token
        hello.hello.client_name = name
        self.conn.send(hello)
        reply = self.conn.receive()
        if reply is None:
            raise ConnectionError("server closed the connection")
        if reply.HasField("error"):
            raise ConnectionError(pb.ErrorCode.Name(reply.error.code) + ": " + reply.error.message)
        self.welcome = reply.welcome

    def next_percept(self):
        while True:
            env = self.conn.receive()
            if env is None:
                return None
            if env.HasField("percept"):
                return env.percept

    def command(self, cycle, v_mps=0.0, omega_radps=0.0, kick_speed_mps=0.0):
        env = pb.Envelope()
        env.command.cycle = cycle
        env.command.v_mps = v_mps
        env.command.omega_radps = omega_radps
        env.command.kick_speed_mps = kick_speed_mps
        self.conn.send(env)
