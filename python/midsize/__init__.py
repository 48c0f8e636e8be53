"""midsize's Python client: the agent, observer, control and referee roles
over the midsize.v1 protocol (docs/protocol.md), the team radio's shared
belief and the bots' telemetry (proto/midsize/v1/team.proto).

Runs on Debian's python3 with python3-protobuf; the generated messages are in
midsize.v1 (midsize_pb2, team_pb2, log_pb2). docs/python.md"""

from midsize.client import (  # noqa: F401
    Agent,
    Connection,
    Control,
    Observer,
    ProtocolError,
    Referee,
    Refused,
    parse_server,
    radio_payload,
    read_radio,
    telemetry_bytes,
)
from midsize.v1 import midsize_pb2, team_pb2  # noqa: F401

__version__ = "@MIDSIZE_VERSION@"
