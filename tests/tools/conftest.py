"""Shared fixtures for the command-line tool tests: where the built programs are."""
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def build_dir() -> pathlib.Path:
    path = pathlib.Path(os.environ.get("DE_BUILD_DIR", REPO / "build"))
    if not (path / "core" / "de-scene").exists():
        pytest.fail(f"no build in {path}: run deploy/test.sh (or set DE_BUILD_DIR)")
    return path


@pytest.fixture(scope="session")
def run(build_dir):
    """Runs a built program; returns the CompletedProcess (never raises on a non-zero exit)."""

    def _run(program: str, *args, timeout: float = 300):
        return subprocess.run([str(path_of(program)), *map(str, args)], capture_output=True, text=True, timeout=timeout)

    def path_of(program: str):
        exe = {"de-scene": build_dir / "core" / "de-scene",
               "de-render": build_dir / "core" / "de-render",
               "de-synth": build_dir / "approx" / "de-synth",
               "de-extract": build_dir / "approx" / "de-extract",
               "de-approx": build_dir / "approx" / "de-approx",
               "de-bench-stability": build_dir / "tests" / "de-bench-stability"}[program]
        return exe

    _run.path_of = path_of
    return _run
