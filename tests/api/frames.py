"""What the server sends, checked: session messages (read with de_client's Session) against
protocol/session.schema.json, and images decoded with Pillow."""
import io
import json
import math

import jsonschema
from PIL import Image

from de_client import Frame
from server_process import REPO

SCHEMA = json.loads((REPO / "protocol" / "session.schema.json").read_text())


def check(kind: str, message) -> None:
    """Validates a message against its definition in protocol/session.schema.json."""
    jsonschema.validate(message, {"$ref": f"#/$defs/{kind}", **SCHEMA})


def decoded(data: bytes, image_format: str) -> Image.Image:
    """The image in `data`, fully decoded by Pillow; fails unless it is in `image_format` ("JPEG", "PNG")."""
    image = Image.open(io.BytesIO(data))
    assert image.format == image_format, f"{image.format} image where {image_format} was expected"
    image.load()
    return image


def next_message(session, timeout: float = 30):
    """The session's next message, a Frame (its header valid, its JPEG decodable) or a valid text
    message; de_client.SessionClosed once the server has closed the socket."""
    message = session.receive(timeout)
    if isinstance(message, Frame):
        check("frame_header", message.header)
        assert message.image.format == "JPEG"
        message.image.load()
    else:
        check("server_text", message)
    return message


def next_frame(session, timeout: float = 30) -> Frame:
    """The session's next message, which must be a frame (not an error message, not the close)."""
    message = next_message(session, timeout)
    assert isinstance(message, Frame), f"server message while waiting for a frame: {message}"
    return message


def open_session(client, **fields):
    """A connected de_client.Session whose hello is valid and names it."""
    session = client.open_session(**fields)
    check("server_text", session.hello)
    assert session.hello == {"type": "hello", "session": session.id}
    return session


def orbit_camera(i: int, radius: float = 60.0) -> dict:
    """Camera i of 100 on a circle of `radius` around the origin, 20 above it."""
    a = 2 * math.pi * i / 100
    return {"position": [radius * math.cos(a), radius * math.sin(a), 20.0], "target": [0, 0, 0], "up": [0, 0, 1], "fovy": 45}
