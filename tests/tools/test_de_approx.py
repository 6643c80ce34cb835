"""de-approx: trajectory files to .dee files, one per δ_e, with metrics; usage errors."""
import json

import pytest


@pytest.fixture(scope="module")
def trajectories(run, tmp_path_factory):
    d = tmp_path_factory.mktemp("approx")
    field = d / "grf.h5"
    assert run("de-synth", "grf", "--n", 32, "--k0", 0.25, "--eta", 1.2, "--seed", 5, "-o", field).returncode == 0
    des = d / "des.h5"
    assert run("de-extract", field, "-o", des).returncode == 0
    return des


def test_several_deltas_in_one_pass_with_metrics(run, trajectories, tmp_path):
    pattern = tmp_path / "d{delta}.dee"
    res = run("de-approx", trajectories, "--delta", "0.5,2,8", "-o", pattern, "--metrics", "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert out["skipped"] == 0 and out["elements"] > 10
    rows = {o["delta_e"]: o for o in out["outputs"]}
    assert set(rows) == {0.5, 2.0, 8.0}
    assert rows[0.5]["ellipses"] >= rows[2.0]["ellipses"] >= rows[8.0]["ellipses"] >= 5 * out["elements"]
    for o in rows.values():
        assert o["ratio_to_full"] > 10
        assert 0 <= o["coverage"] <= 1 and o["surface_distance_p95_cells"] >= o["surface_distance_p50_cells"]
        inspect = run("de-scene", "inspect", o["file"])
        assert inspect.returncode == 0 and "valid" in inspect.stdout
        assert f"{out['elements']} elements" in inspect.stdout
    assert rows[0.5]["centre_error_mean_cells"] <= rows[8.0]["centre_error_mean_cells"]


def test_per_element_metrics_csv(run, trajectories, tmp_path):
    csv = tmp_path / "m.csv"
    res = run("de-approx", trajectories, "--delta", "1,4", "-o", tmp_path / "d{delta}.dee", "--metrics",
              "--metrics-csv", csv, "--json")
    assert res.returncode == 0, res.stderr
    elements = json.loads(res.stdout)["elements"]
    lines = csv.read_text().splitlines()
    assert lines[0].startswith("element_id,delta_e,ellipses,centre_error_max_cells")
    assert len(lines) == 1 + 2 * elements
    assert all(float(row.split(",")[5]) <= 1 for row in lines[1:])  # coverage
    assert run("de-approx", trajectories, "-o", tmp_path / "x.dee", "--metrics-csv", csv).returncode == 2


def test_strict_and_options_change_the_result(run, trajectories, tmp_path):
    plain = json.loads(run("de-approx", trajectories, "--delta", 1, "-o", tmp_path / "p.dee", "--json",
                           "--metrics").stdout)["outputs"][0]
    strict = json.loads(run("de-approx", trajectories, "--delta", 1, "-o", tmp_path / "s.dee", "--json", "--metrics",
                            "--strict", "--orientation-continuity", "--radius-scale", 1.5,
                            "--min-radius", 0.2).stdout)["outputs"][0]
    assert strict["ellipses"] >= plain["ellipses"]
    assert strict["centre_error_max_cells"] <= 1.0 + 1e-9
    assert strict["coverage"] > plain["coverage"]


def dee_metadata(path):
    """The metadata text of a .dee file (protocol/dee-format.md: its length at byte 48, the text at 64)."""
    data = path.read_bytes()
    return json.loads(data[64:64 + int.from_bytes(data[48:52], "little")])


def test_section_modes(run, trajectories, tmp_path):
    def approx(name, *flags):
        res = run("de-approx", trajectories, "--delta", 2, "-o", tmp_path / name, "--metrics", "--json", *flags)
        assert res.returncode == 0, res.stderr
        return json.loads(res.stdout)

    default = approx("default.dee")
    calibrated = approx("calibrated.dee", "--sections", "calibrated", "--section-coverage", 0.8)
    paper = approx("paper.dee", "--sections", "paper")
    wide = approx("wide.dee", "--sections", "calibrated", "--section-coverage", 0.95)
    assert default["sections"] == "calibrated" and default["section_coverage"] == 0.8
    assert (tmp_path / "default.dee").read_bytes() == (tmp_path / "calibrated.dee").read_bytes()
    assert paper["sections"] == "paper" and "section_coverage" not in paper
    assert "sections" not in dee_metadata(tmp_path / "paper.dee"), "paper files are what they always were"
    assert dee_metadata(tmp_path / "wide.dee")["section_coverage"] == 0.95
    cover = lambda summary: summary["outputs"][0]["coverage"]
    assert cover(paper) < cover(calibrated) < cover(wide)
    for name in ("paper.dee", "wide.dee"):
        inspect = run("de-scene", "inspect", tmp_path / name)
        assert inspect.returncode == 0 and "valid" in inspect.stdout


def test_outputs_may_not_be_the_input(run, trajectories, tmp_path):
    """-o equal to the trajectory file replaced it and exited 0."""
    before = trajectories.read_bytes()
    for args in (["-o", trajectories], ["-o", trajectories.parent / "." / trajectories.name, "--delta", "5"],
                 ["-o", tmp_path / "x.dee", "--metrics", "--metrics-csv", trajectories],
                 ["-o", tmp_path / "d{delta}.dee", "--delta", "5,5"]):
        res = run("de-approx", trajectories, *args)
        assert res.returncode == 2, (args, res.stderr)
    res = run("de-approx", trajectories, "-o", trajectories)
    assert "name the same file" in res.stderr
    assert trajectories.read_bytes() == before and not any(tmp_path.iterdir())


def test_bad_input_is_a_clear_error(run, tmp_path):
    (tmp_path / "x.h5").write_text("not hdf5")
    res = run("de-approx", tmp_path / "x.h5", "-o", tmp_path / "o.dee")
    assert res.returncode == 1 and "x.h5" in res.stderr
    assert not (tmp_path / "o.dee").exists()


@pytest.mark.parametrize("args, message", [
    ([], "trajectories"),
    (["t.h5"], "--output"),
    (["t.h5", "-o", "o.dee", "--delta", "5,10"], "{delta}"),
    (["t.h5", "-o", "o.dee", "--delta", "-1"], "--delta"),
    (["t.h5", "-o", "o.dee", "--radius-scale", "0"], "--radius-scale"),
    (["t.h5", "-o", "o.dee", "--sections", "thick"], "--sections"),
    (["t.h5", "-o", "o.dee", "--sections", ""], "--sections"),
    (["t.h5", "-o", "o.dee", "--section-coverage", "0"], "--section-coverage"),
    (["t.h5", "-o", "o.dee", "--section-coverage", "1.01"], "--section-coverage"),
    (["t.h5", "-o", "o.dee", "--section-coverage", "-0.5"], "--section-coverage"),
    (["t.h5", "-o", "o.dee", "--section-coverage", "half"], "--section-coverage"),
    (["t.h5", "-o", "o.dee", "--section-coverage", "nan"], "--section-coverage"),
    (["t.h5", "-o", "o.dee", "--sections", "paper", "--section-coverage", "0.5"], "--section-coverage"),
])
def test_bad_arguments_are_usage_errors(run, args, message):
    res = run("de-approx", *args)
    assert res.returncode == 2, res.stderr
    assert message in res.stderr and "usage" in res.stderr


def dee_radii(path):
    """{element id: [(r1, r2) per sample]} from a .dee file (protocol/dee-format.md)."""
    import struct
    b = path.read_bytes()
    size, metadata = len(b), struct.unpack_from("<I", b, 48)[0]
    count = next(n for n in range(1, size // 72) if struct.unpack_from("<Q", b, size - 72 * n + 8)[0] == 64 + metadata)
    out = {}
    for e in range(count):
        eid, offset, samples = struct.unpack_from("<QQI", b, size - 72 * count + 72 * e)
        out[eid] = [struct.unpack_from("<2f", b, offset + 32 * s + 20) for s in range(samples)]
    return out


def test_calibrated_sections_never_outgrow_four_times_the_papers(run, tmp_path):
    # A small DNS field has sections whose crossings lie far off the centre (before the bound,
    # one of 76 elements got a section 10⁷ times the paper's, and a 64³ one a 75-cell disc).
    field, des = tmp_path / "dns.h5", tmp_path / "des.h5"
    assert run("de-synth", "dns", "--n", 32, "--turnovers", 3, "-o", field).returncode == 0
    assert run("de-extract", field, "-o", des).returncode == 0
    for sections in ("calibrated", "paper"):
        res = run("de-approx", des, "--delta", 5, "--sections", sections, "-o", tmp_path / f"{sections}.dee")
        assert res.returncode == 0, res.stderr
    calibrated, paper = dee_radii(tmp_path / "calibrated.dee"), dee_radii(tmp_path / "paper.dee")
    assert calibrated.keys() == paper.keys() and len(paper) > 20
    grown = 0
    for eid, samples in calibrated.items():
        for (c1, c2), (p1, _) in zip(samples, paper[eid]):
            assert max(c1, c2) <= 4 * p1 * (1 + 1e-5) + 1e-6, (eid, c1, c2, p1)
            grown += c1 > p1 * (1 + 1e-5)
    assert grown > 0  # the calibration still thickens sections
