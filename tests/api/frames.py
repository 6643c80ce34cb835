"""Reading the server's binary session frames (protocol/session.md) and image headers."""
import json
import pathlib
import struct

import jsonschema
import websocket

SCHEMA = json.loads((pathlib.Path(__file__).resolve().parents[2] / "protocol" / "session.schema.json").read_text())


def check(kind: str, message) -> None:
    """Validates a message against its definition in protocol/session.schema.json."""
    jsonschema.validate(message, {"$ref": f"#/$defs/{kind}", **SCHEMA})


def parse_frame(data: bytes):
    """4-byte little-endian header length, header JSON, JPEG → (header dict, jpeg bytes)."""
    (n,) = struct.unpack_from("<I", data, 0)
    header = json.loads(data[4:4 + n].decode())
    return header, data[4 + n:]


def jpeg_size(data: bytes):
    """(width, height) from a JPEG's SOF marker."""
    assert data[:2] == b"\xff\xd8", "not a JPEG"
    i = 2
    while i < len(data):
        marker, length = data[i + 1], struct.unpack(">H", data[i + 2:i + 4])[0]
        if marker in (0xC0, 0xC1, 0xC2):
            h, w = struct.unpack(">HH", data[i + 5:i + 9])
            return w, h
        i += 2 + length
    raise AssertionError("no SOF marker")


def png_size(data: bytes):
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    return struct.unpack(">II", data[16:24])


def next_message(ws, timeout=30):
    """The next data message: ('frame', header, jpeg) or ('text', dict); ('close', code, reason) at the end."""
    ws.settimeout(timeout)
    while True:
        opcode, data = ws.recv_data(control_frame=True)
        if opcode == websocket.ABNF.OPCODE_BINARY:
            header, jpeg = parse_frame(data)
            check("frame_header", header)
            return "frame", header, jpeg
        if opcode == websocket.ABNF.OPCODE_TEXT:
            text = json.loads(data.decode())
            check("server_text", text)
            return "text", text, None
        if opcode == websocket.ABNF.OPCODE_CLOSE:
            code = struct.unpack(">H", data[:2])[0] if len(data) >= 2 else None
            return "close", code, data[2:].decode(errors="replace")


def next_frame(ws, timeout=30):
    while True:
        kind, a, b = next_message(ws, timeout)
        if kind == "frame":
            return a, b
        if kind == "close":
            raise AssertionError(f"socket closed ({a}: {b}) while waiting for a frame")
        if a.get("type") == "error":
            raise AssertionError(f"server error while waiting for a frame: {a}")


def orbit_camera(i: int, radius: float = 60.0):
    import math
    a = 2 * math.pi * i / 100
    return {"position": [radius * math.cos(a), radius * math.sin(a), 20.0], "target": [0, 0, 0], "up": [0, 0, 1], "fovy": 45}
