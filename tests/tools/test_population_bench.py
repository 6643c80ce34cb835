"""tests/bench/population_bench.py: the population benchmark's report, on a small population."""
import json
import os
import pathlib
import subprocess
import sys

REPO = pathlib.Path(__file__).resolve().parents[2]


def test_reports_every_geometry_with_and_without_shadows_and_ao(build_dir, tmp_path):
    # A build folder of its own (its bench/ holds the population and the report), with the
    # programs of the real one.
    (tmp_path / "bin").symlink_to(pathlib.Path(build_dir, "bin").resolve())
    res = subprocess.run([sys.executable, str(REPO / "tests/bench/population_bench.py"), "--count", "150", "--seed", "3",
                          "--warmup", "0", "--frames", "2", "--repeats", "1", "--size", "40x30", "--json"],
                         capture_output=True, text=True, timeout=300, env={**os.environ, "BUILD_DIR": str(tmp_path)})
    assert res.returncode == 0, res.stderr
    printed = json.loads(res.stdout)
    assert printed == json.loads((tmp_path / "bench" / "population-150.json").read_text())
    assert (tmp_path / "bench" / "population150-s3.dee").stat().st_size == printed["file_bytes"] > 0
    assert printed["elements"] == 150 and printed["size"] == [40, 30] and printed["peak_rss_bytes"] > 0
    rows = {r["geometry"]: r for r in printed["rows"]}
    assert list(rows) == ["miter/leaf1", "miter/leaf8", "round curves"]
    one, eight, curves = rows["miter/leaf1"], rows["miter/leaf8"], rows["round curves"]
    assert one["primitives"] == eight["primitives"] == one["leaves"] > eight["leaves"]
    assert curves["ratio_to_curves"] == 1 and curves["plain_ratio_to_curves"] == 1
    for r in (one, eight):
        assert r["ms_per_frame"] > 0 and r["plain_ms_per_frame"] > 0 and r["bytes_per_primitive"] > 0
        assert r["ratio_to_curves"] == r["ms_per_frame"] / curves["ms_per_frame"]
        assert set(r["callbacks_per_ray"]) == {"primary", "shadow", "ao"}
    table = subprocess.run([sys.executable, str(REPO / "tests/bench/population_bench.py"), "--count", "150", "--seed", "3",
                            "--warmup", "0", "--frames", "1", "--repeats", "1", "--size", "40x30"],
                           capture_output=True, text=True, timeout=300, env={**os.environ, "BUILD_DIR": str(tmp_path)})
    assert table.returncode == 0, table.stderr
    assert "| miter/leaf8 |" in table.stdout and "150 elements" in table.stdout
