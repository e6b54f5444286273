"""The cyberglove node's settings: its ROS parameters, checked in one pass with every problem named."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

from bento_common.validation import FLAG, NAME, NON_NEGATIVE, POSITIVE, POSITIVE_INT, Problem, check

LAB_SERVER = "10.0.1.120"  # the glove laptop's address in the lab

SCHEMA = {
    "type": "object",
    "properties": {
        "source": {"enum": ["bridge", "serial"]},
        "host": NAME,
        "port": {"type": "integer", "minimum": 0, "maximum": 65535,  # 0: the port is in port_file
                 "message": "{value!r} is not a TCP port number (1-65535, or 0 with a port_file)"},
        "port_file": {"type": "string"},
        "duration": NON_NEGATIVE,
        "serial_port": {"type": "string"},
        "baud_rate": POSITIVE_INT,
        "glove_rate": {"type": "number", "minimum": 0.1, "maximum": 1000},
        "glove_mode": {"enum": ["stream", "poll"]},
        "status_byte": FLAG,
        "calibration": {"type": "string"},
        "prefix": NAME,
        "frame_id": {"type": "string"},
        "diagnostics_period": POSITIVE,
        "expected_rate": POSITIVE,
        "stale_timeout": POSITIVE,
        "sample_error_window": POSITIVE,
        "receive_timeout": {"type": "number", "exclusiveMinimum": 1},
        "retry_max": POSITIVE,
    },
    "additionalProperties": False,
}


def _serial_needs_port_and_calibration(data: Any):
    if isinstance(data, Mapping) and data.get("port") == 0 and not data.get("port_file"):
        yield Problem(("port",), "0 needs a port_file to read the server's port from")
    if isinstance(data, Mapping) and data.get("source") == "serial":
        for key in ("serial_port", "calibration"):
            if not data.get(key):
                yield Problem((key,), "is required when source is 'serial'")


@dataclass(frozen=True)
class NodeSettings:
    source: str = "bridge"
    host: str = LAB_SERVER
    port: int = 5050
    port_file: str = ""
    duration: float = 0.0
    serial_port: str = ""
    baud_rate: int = 115200
    glove_rate: float = 100.0
    glove_mode: str = "stream"
    status_byte: bool = True
    calibration: str = ""
    prefix: str = "/cyberglove"
    frame_id: str = "cyberglove"
    diagnostics_period: float = 1.0
    expected_rate: float = 25.0  # [Hz] below 80 % of this, diagnostics warn
    stale_timeout: float = 0.5  # [s] no sample for this long is stale
    sample_error_window: float = 10.0  # [s] sample errors warn this long, are logged at most this often
    receive_timeout: float = 3.0
    retry_max: float = 5.0


def node_settings(params: Mapping[str, Any], source: str = "parameters") -> NodeSettings:
    """NodeSettings from the node's private parameters; a ConfigError lists every bad one."""
    data = dict(params)
    check(data, SCHEMA, [_serial_needs_port_and_calibration], source, "cyberglove settings")
    return NodeSettings(**data)
