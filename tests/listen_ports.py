"""Ports for the tests' own daemons to listen on (Slurm's, nginx's): free when chosen, distinct,
and below the kernel's ephemeral range, from which every outgoing connection on this machine
takes its local port. A port found free by binding port 0 lies in that range, and an outgoing
connection (the daemons' own among them) could take it before the daemon bound it: slurmd once
failed with "Address already in use" that way. Importable from every suite (tests/ is on the
path of the root conftest)."""
import pathlib
import random
import socket

# The share of the ports below the ephemeral range the choice draws from.
SPAN = 10000


def ephemeral_floor() -> int:
    """The lowest port the kernel gives outgoing connections (32768 where it cannot be read)."""
    try:
        return int(pathlib.Path("/proc/sys/net/ipv4/ip_local_port_range").read_text().split()[0])
    except (OSError, ValueError, IndexError):
        return 32768


def listen_ports(count: int) -> list[int]:
    """COUNT distinct ports, each free on 127.0.0.1 when chosen, below the ephemeral range."""
    floor = ephemeral_floor()
    lo = max(1024, floor - SPAN)
    if floor - lo < 10 * count:
        raise RuntimeError(f"too few ports below the ephemeral range ({floor}) to choose {count}")
    chosen, held = [], []
    rng = random.SystemRandom()
    try:
        while len(chosen) < count:
            port = rng.randrange(lo, floor)
            if port in chosen:
                continue
            s = socket.socket()
            try:
                s.bind(("127.0.0.1", port))
            except OSError:
                s.close()
                continue
            held.append(s)  # held until all are chosen: no port twice
            chosen.append(port)
    finally:
        for s in held:
            s.close()
    return chosen
