"""Cutting into and selecting from a population through the API: the box and slab queries of the
element listing against a reference computed here from every element's samples, the clipping
plane and slab of /render and /pick, the faint context, colour along the elements, and the data
set's bounds."""
import math

import pytest

from frames import check, decoded, next_frame, open_session


def centre_lines(client, name):
    """Every element's sample centres, by id, from the element API."""
    ids = client.element_statistics(name)["id"]
    return {i: [s["c"] for s in client.element(name, i)["samples_data"]] for i in ids}


def segment_meets_box(a, b, lo, hi):
    """Reference for the box query: the segment sampled finely plus its ends (no segment of the
    scenes here grazes a face within 1/2000 of its length)."""
    for k in range(2001):
        t = k / 2000
        p = [a[i] + t * (b[i] - a[i]) for i in range(3)]
        if all(lo[i] <= p[i] <= hi[i] for i in range(3)):
            return True
    return False


@pytest.fixture(scope="module")
def population_lines(server):
    return centre_lines(server.client, "population")


def test_box_query_selects_the_elements_whose_centre_lines_pass_through_it(client, population_lines):
    d = client.dataset("population")
    lo, hi = d["bounds"]["lo"], d["bounds"]["hi"]
    # The bounds are the box around every centre.
    points = [p for line in population_lines.values() for p in line]
    assert lo == [min(p[i] for p in points) for i in range(3)] and hi == [max(p[i] for p in points) for i in range(3)]
    third = [(hi[i] - lo[i]) / 3 for i in range(3)]
    box_lo, box_hi = [lo[i] + third[i] for i in range(3)], [lo[i] + 2 * third[i] for i in range(3)]
    box = ",".join(str(v) for v in box_lo + box_hi)
    want = sorted(i for i, line in population_lines.items()
                  if any(segment_meets_box(line[k], line[k + 1], box_lo, box_hi) for k in range(len(line) - 1)))
    assert 0 < len(want) < len(population_lines)
    assert client.element_statistics("population", box=box)["id"] == want
    listed = client.elements("population", box=box, limit=10000)
    assert listed["total"] == len(want) and [e["id"] for e in listed["elements"]] == want
    # With the statistics filters: both must pass.
    stats = client.element_statistics("population")
    length = dict(zip(stats["id"], stats["linear_length"]))
    cut = sorted(length.values())[100]
    both = client.element_statistics("population", box=box, min_length=cut)["id"]
    assert both == [i for i in want if length[i] >= cut]


def test_slab_query_selects_the_elements_lying_within_it(client, population_lines):
    d = client.dataset("population")
    centre = [(a + b) / 2 for a, b in zip(d["bounds"]["lo"], d["bounds"]["hi"])]
    normal = [0.2, -0.4, 1.0]
    n = [v / math.sqrt(sum(w * w for w in normal)) for v in normal]
    thickness = 0.6 * (d["bounds"]["hi"][2] - d["bounds"]["lo"][2])
    slab = ",".join(str(v) for v in centre + normal + [thickness])
    inside = lambda p: abs(sum((p[i] - centre[i]) * n[i] for i in range(3))) <= thickness / 2
    want = sorted(i for i, line in population_lines.items() if all(inside(p) for p in line))
    assert 0 < len(want) < len(population_lines)
    assert client.element_statistics("population", slab=slab)["id"] == want


@pytest.mark.parametrize("query,field", [
    ({"box": "0,0,0,1,1"}, "box"),
    ({"box": "0,0,0,1,1,1,1"}, "box"),
    ({"box": "1,0,0,0,1,1"}, "box"),
    ({"box": "0,0,x,1,1,1"}, "box[2]"),
    ({"box": "0,0,0,1,1,inf"}, "box[5]"),
    ({"slab": "0,0,0,0,0,0,1"}, "slab"),
    ({"slab": "0,0,0,0,0,1,0"}, "slab"),
    ({"slab": "0,0,0,0,0,1"}, "slab"),
])
def test_bad_boxes_and_slabs_are_named(client, server, query, field):
    for path in ("elements", "element-statistics"):
        r = client.session.get(f"{server.url}/api/v1/datasets/population/{path}", params=query)
        assert r.status_code == 400 and r.json()["error"]["field"] == field, (path, query, r.text)


def test_a_clip_plane_cuts_the_frame_and_the_pick_behind_it(client):
    size = dict(width=64, height=48)
    cam = client.render("population", **size).camera
    forward = [cam["target"][i] - cam["position"][i] for i in range(3)]
    norm = math.sqrt(sum(v * v for v in forward))
    forward = [v / norm for v in forward]
    # The first hit along the centre ray; a plane just behind it, facing away from the camera.
    front = client.pick("population", 32, 24, camera=cam, **size)
    assert front["hit"], "the fitted view shows an element at its centre"
    plane = {"point": [front["point"][i] + 1e-3 * forward[i] for i in range(3)], "normal": forward}
    behind = client.pick("population", 32, 24, camera=cam, clip=plane, **size)
    assert not behind["hit"] or behind["depth"] > front["depth"]
    plain = decoded(client.render("population", camera=cam, format="png", **size).image, "PNG").convert("RGB")
    cut = decoded(client.render("population", camera=cam, format="png", clip=plane, **size).image, "PNG").convert("RGB")
    assert plain.getpixel((32, 24)) != cut.getpixel((32, 24))
    # Keeping a side the whole population is on: the same image.
    b = client.dataset("population")["bounds"]
    everything = {"point": [b["lo"][0] - 1, 0, 0], "normal": [1, 0, 0]}
    kept = client.render("population", camera=cam, format="png", clip=everything, **size).image
    assert kept == client.render("population", camera=cam, format="png", **size).image
    # A slab through the middle keeps less than the whole, and what it keeps lies within it.
    centre = [(lo + hi) / 2 for lo, hi in zip(b["lo"], b["hi"])]
    slab = {"point": centre, "normal": [0, 0, 1], "thickness": 2.0}
    thin = decoded(client.render("population", camera=cam, format="png", clip=slab, **size).image, "PNG").convert("RGB")
    background = plain.getpixel((0, 0))
    count = lambda img: sum(img.getpixel((x, y)) != background for y in range(48) for x in range(64))
    assert 0 < count(thin) < count(plain)
    for x, y in [(x, y) for y in range(0, 48, 3) for x in range(0, 64, 3)]:
        hit = client.pick("population", x + 0.5, y + 0.5, camera=cam, clip=slab, **size)
        if hit["hit"]:
            assert abs(hit["point"][2] - centre[2]) <= 1.0 + 1e-3, (x, y, hit)


@pytest.mark.parametrize("clip,field", [
    ({"point": [0, 0, 0], "normal": [0, 0, 0]}, "clip.normal"),
    ({"point": [0, 0], "normal": [0, 0, 1]}, "clip.point"),
    ({"point": [0, 0, 0], "normal": [0, 0, 1], "thickness": -1}, "clip.thickness"),
    ({"point": [0, 0, 0], "normal": [0, 0, 1], "keep": "front"}, "clip.keep"),
    ("front", "clip"),
])
def test_bad_clips_are_named(client, server, clip, field):
    for path in ("render", "pick"):
        r = client.session.post(f"{server.url}/api/v1/{path}", json={"dataset": "population", "x": 1, "y": 1, "clip": clip})
        assert r.status_code == 400 and r.json()["error"]["field"] == field, (path, r.text)


def test_faint_context_shows_the_others_lighter_and_picks_them(client):
    ids = client.element_statistics("population")["id"][:20]
    size = dict(width=64, height=48, format="png")
    cam = client.render("population", **size).camera  # fitted to all: both images show the same view
    hidden = decoded(client.render("population", elements=ids, camera=cam, **size).image, "PNG").convert("RGB")
    faint = decoded(client.render("population", elements=ids, context="faint", camera=cam, **size).image, "PNG").convert("RGB")
    background = hidden.getpixel((0, 0))
    shown = lambda img: [(x, y) for y in range(48) for x in range(64) if img.getpixel((x, y)) != background]
    assert len(shown(faint)) > len(shown(hidden))
    # A faint pixel is an element not selected; the pick finds it there.
    others = [(x, y) for x, y in shown(faint) if hidden.getpixel((x, y)) == background]
    assert others
    for x, y in others[:: max(1, len(others) // 8)]:
        hit = client.pick("population", x + 0.5, y + 0.5, elements=ids, context="faint", camera=cam, width=64, height=48)
        assert hit["hit"] and hit["element"] not in ids, (x, y, hit)
        r, g, b = faint.getpixel((x, y))
        assert max(r, g, b) - min(r, g, b) < 60, "faint: desaturated"
    r = client.session.post(client.base + "/api/v1/render", json={"dataset": "population", "elements": [999999], "context": "faint"})
    assert r.status_code == 404 and r.json()["error"]["field"] == "elements"
    # A session takes the context too: its faint frame shows more than the selection alone.
    images = []
    for context in ("hidden", "faint"):
        with open_session(client, dataset="population", elements=ids, context=context, camera=cam, width=64, height=48,
                          max_accumulation=1) as s:
            frame = next_frame(s)
            check("frame_header", frame.header)
            assert frame.image.size == (64, 48)
            images.append(frame.image.convert("RGB"))
    # JPEG: a pixel is an element's where it is well away from the corner's background.
    far = lambda img: sum(max(abs(a - b) for a, b in zip(img.getpixel((x, y)), img.getpixel((0, 0)))) > 30
                          for y in range(48) for x in range(64))
    assert far(images[1]) > far(images[0])


def test_colour_along_the_elements_reports_the_range_over_samples(client, population_lines):
    samples = [s for i in list(population_lines)[:200] for s in client.element("population", i)["samples_data"]]
    ecc = [math.sqrt(1 - (min(s["r1"], s["r2"]) / max(s["r1"], s["r2"])) ** 2) if max(s["r1"], s["r2"]) > 0 else 0 for s in samples]
    expected = {"sigma": (min(s["sigma"] for s in samples), max(s["sigma"] for s in samples)),
                "eccentricity": (min(ecc), max(ecc))}
    for by in ("sigma", "eccentricity", "curvature"):
        r = client.render("population", width=48, height=32, color_by=by)
        assert r.color["by"] == by and r.color["lo"] < r.color["hi"], r.color
        if by in expected:
            assert r.color["lo"] == pytest.approx(expected[by][0], abs=1e-6)
            assert r.color["hi"] == pytest.approx(expected[by][1], abs=1e-6)
        else:
            assert r.color["lo"] >= 0
    with open_session(client, dataset="population", width=48, height=32, max_accumulation=1, color_by="curvature") as s:
        header = next_frame(s).header
        check("frame_header", header)
        assert header["color"]["by"] == "curvature"
