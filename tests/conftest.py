"""The one fixture every pytest suite here shares: the build folder holding the programs
(DE_BUILD_DIR, or build/ at the repository root)."""
import os
import pathlib

import pytest

REPO = pathlib.Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def build_dir() -> pathlib.Path:
    path = pathlib.Path(os.environ.get("DE_BUILD_DIR", REPO / "build"))
    for program in ("bin/de-scene", "bin/de-server"):
        if not (path / program).exists():
            pytest.fail(f"no {program} in {path}: run deploy/test.sh (or set DE_BUILD_DIR)")
    return path
