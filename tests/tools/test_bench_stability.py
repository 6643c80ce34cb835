"""de-bench-stability: the stability table as JSON, reproducible for a seed, usage errors."""
import json

FAMILIES = {"random", "radius_ratio", "eccentric", "far_origin", "length", "parallel", "grazing",
            "surface_start", "constant_section"}
VARIANTS = {"double/blinn", "double/bracketed", "float/blinn", "float/bracketed"}


def bench(run, *args):
    res = run("de-bench-stability", "--json", *args)
    assert res.returncode == 0, res.stderr
    return json.loads(res.stdout)


def test_json_has_every_family_and_variant(run):
    out = bench(run, "--rays", 20000, "--family-rays", 3000, "--seed", 11)
    assert out["seed"] == 11 and out["default_variant"] == "double/bracketed"
    rows = out["results"]
    assert {(r["family"], r["variant"]) for r in rows} == {(f, v) for f in FAMILIES for v in VARIANTS}
    for r in rows:
        assert r["rays"] == (20000 if r["family"] == "random" else 3000)
        assert r["robust_hits"] + r["robust_misses"] + r["ambiguous"] == r["rays"]
        assert r["ns_per_intersection"] > 0
        if r["variant"].startswith("double/"):
            assert r["false_hits"] + r["false_misses"] <= 1, r
            assert r["rel_t_err_max"] < 1e-6, r


def test_same_seed_same_accuracy_figures(run):
    a = bench(run, "--rays", 3000, "--family-rays", 500, "--seed", 3, "--families", "random,grazing")
    b = bench(run, "--rays", 3000, "--family-rays", 500, "--seed", 3, "--families", "random,grazing")
    strip = lambda out: [{k: v for k, v in r.items() if k != "ns_per_intersection"} for r in out["results"]]
    assert strip(a) == strip(b)
    assert {r["family"] for r in a["results"]} == {"random", "grazing"}


def test_table_output_names_the_seed(run):
    res = run("de-bench-stability", "--rays", 2000, "--family-rays", 200, "--families", "parallel", "--seed", 9)
    assert res.returncode == 0
    assert "seed 9" in res.stdout and "parallel" in res.stdout


def test_bad_arguments(run):
    for args in (["--rays", "0"], ["--rays", "x"], ["--families", "nope"], ["--frob"]):
        res = run("de-bench-stability", *args)
        assert res.returncode == 2 and "usage:" in res.stderr, args
