"""Shared fixtures for the command-line tool tests: running the built programs (the build
folder itself is tests/conftest.py's)."""
import subprocess

import pytest


@pytest.fixture(scope="session")
def run(build_dir):
    """Runs a built program; returns the CompletedProcess (never raises on a non-zero exit)."""

    def _run(program: str, *args, timeout: float = 300):
        return subprocess.run([str(path_of(program)), *map(str, args)], capture_output=True, text=True, timeout=timeout)

    def path_of(program: str):
        exe = {"de-scene": build_dir / "bin" / "de-scene",
               "de-render": build_dir / "bin" / "de-render",
               "de-export": build_dir / "bin" / "de-export",
               "de-synth": build_dir / "bin" / "de-synth",
               "de-extract": build_dir / "bin" / "de-extract",
               "de-approx": build_dir / "bin" / "de-approx",
               "de-bench-stability": build_dir / "bin" / "de-bench-stability",
               "de-bench-dns": build_dir / "bin" / "de-bench-dns"}[program]
        return exe

    _run.path_of = path_of
    return _run
