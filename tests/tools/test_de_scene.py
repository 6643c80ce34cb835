"""de-scene: writes the built-in scenes, inspects .dee files, rejects bad files and arguments."""
import pytest

SCENES = ["straight", "helix", "torus", "population"]


@pytest.mark.parametrize("scene", SCENES)
def test_make_then_inspect(run, tmp_path, scene):
    dee = tmp_path / f"{scene}.dee"
    made = run("de-scene", "make", scene, "-o", dee)
    assert made.returncode == 0, made.stderr
    assert dee.stat().st_size > 64
    seen = run("de-scene", "inspect", dee)
    assert seen.returncode == 0, seen.stderr
    assert "valid" in seen.stdout and "tubelets" in seen.stdout
    tubelets = int(seen.stdout.split(" samples, ")[1].split(" tubelets")[0])
    assert tubelets > 0
    for joints in ("gap", "miter", "round"):
        other = run("de-scene", "inspect", dee, "--joints", joints, "--open-ends")
        assert other.returncode == 0 and "valid" in other.stdout, other.stderr


def test_population_is_deterministic_for_a_seed(run, tmp_path):
    a, b, c = tmp_path / "a.dee", tmp_path / "b.dee", tmp_path / "c.dee"
    assert run("de-scene", "make", "population", "--seed", 5, "-o", a).returncode == 0
    assert run("de-scene", "make", "population", "--seed", 5, "-o", b).returncode == 0
    assert run("de-scene", "make", "population", "--seed", 6, "-o", c).returncode == 0
    assert a.read_bytes() == b.read_bytes()
    assert a.read_bytes() != c.read_bytes()


def test_population_count_sets_its_size(run, tmp_path):
    big, two_hundred, demo = tmp_path / "big.dee", tmp_path / "200.dee", tmp_path / "demo.dee"
    made = run("de-scene", "make", "population", "--count", 1000, "-o", big)
    assert made.returncode == 0, made.stderr
    assert made.stdout.split(": ")[1].startswith("1000 elements")
    assert run("de-scene", "make", "population", "--count", 200, "-o", two_hundred).returncode == 0
    assert run("de-scene", "make", "population", "-o", demo).returncode == 0
    assert two_hundred.read_bytes() == demo.read_bytes()  # the demo is the population of 200
    for bad in (["population", "--count", 0], ["population", "--count", 2000000], ["helix", "--count", 5]):
        res = run("de-scene", "make", *bad, "-o", tmp_path / "x.dee")
        assert res.returncode == 2 and "--count" in res.stderr, bad
    assert not (tmp_path / "x.dee").exists()


def test_truncated_file_is_rejected_with_its_name(run, tmp_path):
    dee = tmp_path / "helix.dee"
    assert run("de-scene", "make", "helix", "-o", dee).returncode == 0
    cut = tmp_path / "cut.dee"
    cut.write_bytes(dee.read_bytes()[:-10])
    res = run("de-scene", "inspect", cut)
    assert res.returncode == 1
    assert str(cut) in res.stderr and "truncated" in res.stderr


def test_garbage_file_is_rejected(run, tmp_path):
    bad = tmp_path / "bad.dee"
    bad.write_bytes(b"not a dee file at all" * 10)
    res = run("de-scene", "inspect", bad)
    assert res.returncode == 1
    assert "wrong magic" in res.stderr


def test_failed_make_leaves_existing_file(run, tmp_path):
    dee = tmp_path / "keep.dee"
    assert run("de-scene", "make", "torus", "-o", dee).returncode == 0
    before = dee.read_bytes()
    res = run("de-scene", "make", "nonsense", "-o", dee)
    assert res.returncode == 2 and "nonsense not in" in res.stderr
    assert dee.read_bytes() == before


@pytest.mark.parametrize("args, message", [
    ([], "A subcommand is required"),
    (["frobnicate"], "A subcommand is required"),
    (["make", "helix"], "--output is required"),
    (["make", "helix", "-o", "x.dee", "--seed", "abc"], "--seed"),
    (["inspect"], "file is required"),
    (["inspect", "x.dee", "--bogus"], "not expected: --bogus"),
    (["inspect", "x.dee", "--joints", "bevel"], "--joints"),
    (["inspect", "x.dee", "--no-shorten"], "not expected: --no-shorten"),
])
def test_bad_arguments_get_usage_errors(run, tmp_path, args, message):
    res = run("de-scene", *args)
    assert res.returncode == 2
    assert message in res.stderr and "usage:" in res.stderr
