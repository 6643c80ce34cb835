"""The ports the tests' daemons listen on lie outside the range outgoing connections take theirs
from, and are distinct (tests/listen_ports.py)."""
import socket

from listen_ports import ephemeral_floor, listen_ports


def test_listen_ports_lie_below_the_ephemeral_range_and_are_free():
    floor = ephemeral_floor()
    for _ in range(50):
        ports = listen_ports(3)
        assert len(set(ports)) == 3
        assert all(1024 <= p < floor for p in ports), ports
        for p in ports:
            with socket.socket() as s:
                s.bind(("127.0.0.1", p))  # free: the choice let go of it


def test_outgoing_connections_never_take_a_listen_port():
    """What bind-and-close got wrong: the kernel hands outgoing connections ports from the
    ephemeral range only, so many connections made after the choice take none of the chosen."""
    ports = set(listen_ports(4))
    with socket.socket() as server:
        server.bind(("127.0.0.1", 0))
        server.listen(256)
        clients = []
        try:
            for _ in range(200):
                c = socket.create_connection(server.getsockname())
                clients.append(c)
                assert c.getsockname()[1] not in ports
                assert c.getsockname()[1] >= ephemeral_floor()
        finally:
            for c in clients:
                c.close()
