"""de-render: renders files and built-in scenes to every image format, writes the analysis
buffers, benchmarks against Embree's curves, and answers bad arguments with usage errors."""
import json

import pytest
from PIL import Image

EXR_MAGIC = b"\x76\x2f\x31\x01"  # Pillow reads no OpenEXR; its files are told by this signature


def opened(path, image_format: str) -> Image.Image:
    """The image file at `path`, fully decoded by Pillow; fails unless it is in `image_format`."""
    image = Image.open(path)
    assert image.format == image_format, f"{path}: {image.format} where {image_format} was expected"
    image.load()
    return image


@pytest.mark.parametrize("ext, image_format", [("png", "PNG"), ("jpg", "JPEG"), ("tif", "TIFF"), ("exr", None)])
def test_demo_renders_each_format(run, tmp_path, ext, image_format):
    out = tmp_path / f"helix.{ext}"
    res = run("de-render", "--demo", "helix", "-o", out, "--size", "80x60", "--shadows", "--ao", 2)
    assert res.returncode == 0, res.stderr
    if image_format:
        assert opened(out, image_format).size == (80, 60)
    else:
        assert out.read_bytes()[:len(EXR_MAGIC)] == EXR_MAGIC
    assert "80x60" in res.stdout and "shadow" in res.stdout


def test_every_colour_choice_renders_its_own_image(run, tmp_path):
    """Each --color-by name the renderer knows (the per-element ones and those along the
    elements) gives an image, and no two the same."""
    images = {}
    for by in ("id", "length", "scalar", "sigma", "eccentricity", "curvature"):
        out = tmp_path / f"{by}.png"
        res = run("de-render", "--demo", "population", "-o", out, "--size", "64x48", "--color-by", by)
        assert res.returncode == 0, res.stderr
        images[by] = opened(out, "PNG").convert("RGB").tobytes()
    assert len(set(images.values())) == len(images)


def test_file_with_element_selection_depth_and_ids(run, tmp_path):
    dee = tmp_path / "pop.dee"
    assert run("de-scene", "make", "population", "-o", dee).returncode == 0
    out, depth, ids = tmp_path / "sel.png", tmp_path / "depth.exr", tmp_path / "ids.exr"
    res = run("de-render", dee, "-o", out, "--elements", "1003,1007", "--size", "64x48", "--depth", depth,
              "--ids", ids, "--joints", "gap", "--open-ends", "--color-by", "length")
    assert res.returncode == 0, res.stderr
    assert "2 elements" in res.stdout
    assert opened(out, "PNG").size == (64, 48)
    assert depth.stat().st_size > 0 and ids.stat().st_size > 0


def test_explicit_camera_and_accumulation(run, tmp_path):
    out = tmp_path / "t.jpg"
    res = run("de-render", "--demo", "torus", "-o", out, "--size", "40x30", "--ao", 1, "--accumulate", 3,
              "--camera", "0,-60,30,0,0,0,0,0,1,40", "--quality", 70, "--subsampling", "444")
    assert res.returncode == 0, res.stderr
    assert "3 frame(s)" in res.stdout
    assert opened(out, "JPEG").size == (40, 30)


def test_bench_json_compares_with_round_curves(run):
    res = run("de-render", "--bench", "--demo", "helix", "--size", "64x48", "--warmup", 1, "--frames", 4,
              "--repeats", 2, "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert out["frames"] == 4 and out["repeats"] == 2 and out["shadows"] and out["ao_samples"] == 1
    for kind in ("tubelets", "round_curves"):
        assert out[kind]["ms_per_frame_median"] > 0
        assert len(out[kind]["ms_per_frame_repeats"]) == 2
        assert out[kind]["rays_per_frame"]["primary"] == 64 * 48
    assert out["ratio_tubelets_to_curves"] == pytest.approx(
        out["tubelets"]["ms_per_frame_median"] / out["round_curves"]["ms_per_frame_median"])


def test_bench_json_compares_the_joint_modes(run):
    res = run("de-render", "--bench", "--demo", "helix", "--size", "32x24", "--warmup", 1, "--frames", 2,
              "--repeats", 1, "--json", "--joints", "all")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert out["joints"] == "gap" and set(out["variants"]) == {"gap", "miter", "round"}
    for mode in out["variants"].values():
        assert mode["ms_per_frame_median"] > 0 and mode["rays_per_frame"]["primary"] == 32 * 24
    assert out["first_variant"] == "gap" and out["variants"]["gap"]["ratio_to_first"] == pytest.approx(1)
    one = json.loads(run("de-render", "--bench", "--demo", "helix", "--size", "32x24", "--warmup", 1, "--frames", 2,
                         "--repeats", 1, "--json", "--joints", "round").stdout)
    assert one["joints"] == "round" and "variants" not in one


def test_bench_json_compares_leaf_sizes_per_ray_kind(run, tmp_path):
    """Leaves of 1 and 8 tubelets side by side: the same tubelets and rays, fewer Embree
    primitives, and callbacks and kernel calls counted per primary, shadow and AO ray."""
    res = run("de-render", "--bench", "--demo", "population", "--size", "48x36", "--warmup", 1, "--frames", 2,
              "--repeats", 1, "--json", "--joints", "miter", "--leaf-tubelets", "1,8")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert out["leaf_tubelets"] == 1 and set(out["variants"]) == {"miter/leaf1", "miter/leaf8"}
    one, eight = out["variants"]["miter/leaf1"], out["variants"]["miter/leaf8"]
    assert one["primitives"] == eight["primitives"] and one["leaves"] == one["primitives"]
    assert eight["leaves"] < one["leaves"] * 0.8  # chained where the boxes overlap
    assert one["rays_per_frame"] == eight["rays_per_frame"]
    for kind in ("primary", "shadow", "ao"):
        # A leaf of one tubelet: one kernel call per callback; a leaf of eight: more calls a callback.
        assert one["callbacks_per_ray"][kind] == pytest.approx(one["kernel_calls_per_ray"][kind])
        assert eight["callbacks_per_ray"][kind] < one["callbacks_per_ray"][kind]
        assert eight["kernel_calls_per_ray"][kind] >= eight["callbacks_per_ray"][kind] > 0
    render = run("de-render", "--demo", "helix", "-o", tmp_path / "x.png", "--leaf-tubelets", "1,8")
    assert render.returncode != 0 and "--leaf-tubelets" in render.stderr


def test_bench_times_orbits_without_shadows_and_ao_on_request(run):
    """--plain times each orbit again with primary rays only, beside the paper's protocol."""
    res = run("de-render", "--bench", "--demo", "population", "--size", "48x36", "--warmup", 0, "--frames", 2,
              "--repeats", 2, "--json", "--plain")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert out["plain"] and out["peak_rss_bytes"] > 0
    for kind in ("tubelets", "round_curves"):
        assert len(out[kind]["plain_ms_per_frame_repeats"]) == 2 and out[kind]["plain_ms_per_frame_median"] > 0
    assert out["plain_ratio_tubelets_to_curves"] == pytest.approx(
        out["tubelets"]["plain_ms_per_frame_median"] / out["round_curves"]["plain_ms_per_frame_median"])
    without = json.loads(run("de-render", "--bench", "--demo", "helix", "--size", "32x24", "--warmup", 0, "--frames", 1,
                             "--repeats", 1, "--json").stdout)
    assert not without["plain"] and "plain_ms_per_frame_median" not in without["tubelets"]


@pytest.mark.parametrize("args, message", [
    ([], "either a .dee FILE or --demo"),
    (["--demo", "nope", "-o", "x.png"], "nope"),
    (["--demo", "helix"], "-o OUT is required"),
    (["--demo", "helix", "-o", "x.png", "--plain"], "--plain is for --bench"),
    (["--demo", "helix", "-o", "x.png", "--json"], "--json is for --bench"),
    (["--demo", "helix", "-o", "x.bmp"], "extension"),
    (["--demo", "helix", "-o", "x.png", "--size", "0x10"], "--size"),
    (["--demo", "helix", "-o", "x.png", "--size", "100000x100000"], "--size"),
    (["--demo", "helix", "-o", "x.png", "--size", "axb"], "--size"),
    (["--demo", "helix", "-o", "x.png", "--ao", "-1"], "ao samples"),
    (["--demo", "helix", "-o", "x.png", "--leaf-tubelets", "0"], "--leaf-tubelets"),
    (["--demo", "helix", "-o", "x.png", "--leaf-tubelets", "9"], "--leaf-tubelets"),
    (["--demo", "helix", "-o", "x.png", "--ao", "9999"], "ao samples"),
    (["--demo", "helix", "-o", "x.png", "--camera", "1,2,3"], "--camera"),
    (["--demo", "helix", "-o", "x.png", "--camera", "0,0,0,0,0,0,0,0,1,45"], "--camera"),
    (["--demo", "helix", "-o", "x.png", "--color-by", "mood"], "--color-by"),
    (["--demo", "helix", "-o", "x.png", "--elements", "42"], "no element with id 42"),
    (["--demo", "helix", "-o", "x.png", "--quality", "0"], "quality"),
    (["--demo", "helix", "-o", "x.png", "--bogus"], "bogus"),
    (["--demo", "helix", "-o", "x.png", "--joints", "bevel"], "--joints"),
    (["--demo", "helix", "-o", "x.png", "--joints", "all"], "--joints"),
    (["--demo", "helix", "-o", "x.png", "--caps"], "--caps"),
    # Ids are decimal integers: "-1" once became 2^64 - 1 (or undefined through double), "1.5" 1.
    (["--demo", "helix", "-o", "x.png", "--elements", "-1"], "not an element id"),
    (["--demo", "helix", "-o", "x.png", "--elements", "1.5"], "not an element id"),
    (["--demo", "helix", "-o", "x.png", "--elements", "1,,2"], "not an element id"),
    (["--demo", "helix", "-o", "x.png", "--elements", "18446744073709551616"], "not an element id"),
    (["--demo", "helix", "-o", "x.png", "--depth", "x.png"], "name the same file"),
    # A camera beyond what Embree's rays hold once ended the program with SIGABRT.
    (["--demo", "helix", "-o", "x.png", "--camera", "1e30,1e30,1e30,0,0,0,0,0,1,45"], "--camera"),
    (["--demo", "helix", "-o", "x.png", "--camera", "0,0,10,0,0,0,0,1,0,179.9999"], "fovy"),
])
def test_bad_arguments_are_usage_errors(run, tmp_path, args, message):
    res = run("de-render", *args)
    assert res.returncode == 2, (res.returncode, res.stderr)
    assert message in res.stderr
    assert "usage" in res.stderr


def test_damaged_file_is_an_error_naming_it(run, tmp_path):
    bad = tmp_path / "bad.dee"
    bad.write_bytes(b"\0" * 100)
    res = run("de-render", bad, "-o", tmp_path / "x.png")
    assert res.returncode == 1
    assert str(bad) in res.stderr and "magic" in res.stderr
    assert not (tmp_path / "x.png").exists()


def test_a_bad_buffer_path_leaves_no_image_behind(run, tmp_path):
    """--depth and --ids are checked before anything is written (the image used to be left)."""
    out = tmp_path / "main.png"
    for flag in ("--depth", "--ids"):
        res = run("de-render", "--demo", "helix", "-o", out, "--size", "64x48", flag, tmp_path / "buffer.png")
        assert res.returncode == 2 and f"{flag}: " in res.stderr and ".exr" in res.stderr
        assert not out.exists()
