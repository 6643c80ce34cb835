"""POST /render and /pick: formats, headers, and every kind of bad request answered with a 4xx
naming the field."""
import json

import pytest

from frames import check, decoded, next_frame, open_session


def test_render_jpeg_png_exr(client):
    j = client.render("population", width=160, height=120, shadows=True, ao_samples=1)
    assert j.content_type == "image/jpeg" and decoded(j.image, "JPEG").size == (160, 120)
    assert j.render_ms > 0 and j.encode_ms >= 0
    assert j.rays["primary"] == 160 * 120 and j.rays["shadow"] > 0 and j.rays["ao"] > 0
    p = client.render("population", width=100, height=50, format="png")
    assert p.content_type == "image/png" and decoded(p.image, "PNG").size == (100, 50)
    assert p.rays["shadow"] == 0 and p.rays["ao"] == 0  # no shadow rays without shadows, no AO rays without AO
    e = client.render("straight", width=32, height=16, format="exr")
    assert e.content_type == "image/x-exr" and e.image[:4] == b"\x76\x2f\x31\x01"


def test_render_with_explicit_camera_and_selection(client):
    cam = {"position": [0, -60, 5], "target": [10, 0, 0], "up": [0, 0, 1], "fovy": 30}
    ids = [e["id"] for e in client.elements("population", limit=3)["elements"]]
    r = client.render("population", elements=ids, camera=cam, width=64, height=64, accumulate=3)
    assert r.camera["fovy"] == pytest.approx(30)
    assert r.camera["position"] == pytest.approx([0, -60, 5])


def test_colour_by_a_quantity_reports_its_range(client):
    """The colour map spans the shown elements' least and greatest length (or Δφ), as the element
    API reports them; the header says so, for a legend; colour by id has none. Session frames
    carry the same range."""
    ids = [e["id"] for e in client.elements("population", limit=20, offset=30)["elements"]]
    stats = client.element_statistics("population")
    shown = [i for i, e in enumerate(stats["id"]) if e in ids]
    for by, key in (("length", "linear_length"), ("scalar", "scalar_difference")):
        r = client.render("population", elements=ids, width=32, height=32, color_by=by)
        values = [stats[key][i] for i in shown]
        assert r.color == {"by": by, "lo": min(values), "hi": max(values)}
    assert client.render("population", elements=ids, width=32, height=32).color is None
    with open_session(client, dataset="population", width=48, height=32, max_accumulation=1, color_by="length") as s:
        header = next_frame(s).header
        check("frame_header", header)
        assert header["color"] == {"by": "length", "lo": min(stats["linear_length"]), "hi": max(stats["linear_length"])}


def test_a_highlighted_element_differs_where_it_is(client):
    """highlight: the element's pixels change colour and only those: every pixel that differs
    from the plain image shows that element (/pick there), and the element's pixels turn orange."""
    cam = client.render("population", width=48, height=36).camera  # the fitted view
    hits = (client.pick("population", x, 18.5, camera=cam, width=48, height=36) for x in (24.5, 20.5, 28.5, 16.5, 32.5))
    element = next(h["element"] for h in hits if h["hit"])  # one in sight
    size = dict(width=48, height=36, camera=cam, format="png")
    plain = decoded(client.render("population", **size).image, "PNG").convert("RGB")
    lit = decoded(client.render("population", highlight=element, **size).image, "PNG").convert("RGB")
    changed = [(x, y) for y in range(36) for x in range(48) if plain.getpixel((x, y)) != lit.getpixel((x, y))]
    assert changed, "the element is in view"
    for x, y in changed[:: max(1, len(changed) // 12)]:
        hit = client.pick("population", x + 0.5, y + 0.5, camera=cam, width=48, height=36)
        assert hit["hit"] and hit["element"] == element, (x, y, hit)
        r, g, b = lit.getpixel((x, y))
        assert r > g > b, (x, y, lit.getpixel((x, y)))
    assert client.render("population", highlight=None, **size).image == client.render("population", **size).image


def test_fit_camera_is_reported(client):
    r = client.render("straight", width=64, height=48)
    assert set(r.camera) == {"position", "target", "up", "fovy"}


@pytest.mark.parametrize("body,status,field", [
    ({}, 400, "dataset"),
    ({"dataset": 5}, 400, "dataset"),
    ({"dataset": "straight", "width": "wide"}, 400, "width"),
    ({"dataset": "straight", "width": 12.5}, 400, "width"),
    ({"dataset": "straight", "width": 100000}, 400, "width"),
    ({"dataset": "straight", "width": 0}, 400, "width"),
    ({"dataset": "straight", "width": 2000, "height": 2000}, 413, "width"),
    ({"dataset": "straight", "ao_samples": -1}, 400, "ao_samples"),
    ({"dataset": "straight", "shadows": "yes"}, 400, "shadows"),
    ({"dataset": "straight", "format": "gif"}, 400, "format"),
    ({"dataset": "straight", "quality": 101}, 400, "quality"),
    ({"dataset": "straight", "color_by": "mood"}, 400, "color_by"),
    ({"dataset": "straight", "shadow": True}, 400, "shadow"),
    ({"dataset": "straight", "elements": []}, 400, "elements"),
    ({"dataset": "straight", "elements": [-1]}, 400, "elements[0]"),
    ({"dataset": "straight", "elements": [12345]}, 404, "elements"),
    ({"dataset": "nope"}, 404, "dataset"),
    ({"dataset": "broken"}, 422, "dataset"),
    ({"dataset": "straight", "camera": "orbit"}, 400, "camera"),
    ({"dataset": "straight", "camera": {"position": [0, 0, 0], "target": [0, 0, 0]}}, 400, "camera"),
    ({"dataset": "straight", "camera": {"position": [0, 0], "target": [1, 0, 0]}}, 400, "camera.position"),
    ({"dataset": "straight", "camera": {"position": [0, 0, 1], "target": [1, 0, 0], "fovy": 180}}, 400, "camera.fovy"),
    ({"dataset": "straight", "accumulate": 0}, 400, "accumulate"),
])
def test_bad_render_requests(server, client, body, status, field):
    r = client.session.post(server.url + "/api/v1/render", json=body)
    assert r.status_code == status, r.text
    err = r.json()["error"]
    assert err["field"] == field and err["message"]


def test_bad_json_and_oversized_bodies(server, client):
    r = client.session.post(server.url + "/api/v1/render", data="{not json", headers={"Content-Type": "application/json"})
    assert r.status_code == 400 and "JSON" in r.json()["error"]["message"]
    r = client.session.post(server.url + "/api/v1/render", data="[1, 2]")
    assert r.status_code == 400
    r = client.session.post(server.url + "/api/v1/render", data=json.dumps({"dataset": "straight", "pad": "x" * 70000}))
    assert r.status_code == 413 and r.json()["error"]["message"]


def test_pick_hits_the_element_under_the_centre_and_misses_the_corner(client):
    hit = client.pick("straight", 32.5, 24.5, width=64, height=48)
    assert hit["hit"] is True
    assert hit["element"] == 1 and hit["depth"] > 0 and len(hit["point"]) == 3
    # The hit point lies along the pixel's ray at the reported depth from the camera.
    cam = hit["camera"]
    d = [p - c for p, c in zip(hit["point"], cam["position"])]
    assert sum(v * v for v in d) ** 0.5 == pytest.approx(hit["depth"], rel=1e-4)
    miss = client.pick("straight", 0.5, 0.5, width=64, height=48)
    assert miss["hit"] is False


def test_pick_rejects_pixels_outside_the_image(server, client):
    r = client.session.post(server.url + "/api/v1/pick", json={"dataset": "straight", "x": 65, "y": 1, "width": 64, "height": 48})
    assert r.status_code == 400 and r.json()["error"]["field"] == "x"


def test_joint_modes_and_ends_change_the_geometry(client):
    # The straight tube runs along x from 0 to 40 (8 segments of 5, an ellipse 3 by 1.5).
    def image(dataset, camera, width=64, height=64, **fields):
        png = client.render(dataset, camera=camera, width=width, height=height, format="png", **fields).image
        return decoded(png, "PNG").convert("RGB")

    # Seen along its axis, gap joints with open ends let the view through the shortened segments;
    # closed ends close each of them (ε·5 = 0.5 from the samples), mitred joints make one tube
    # closed at x = 0; open ends let the view into it.
    axial = {"position": [-30, 0, 0], "target": [20, 0, 0], "up": [0, 0, 1], "fovy": 20}
    views = {(j, e): image("straight", axial, joints=j, ends=e).tobytes()
             for j, e in [("gap", "open"), ("gap", "closed"), ("miter", "closed"), ("miter", "open")]}
    assert len(set(views.values())) == len(views)
    assert image("straight", axial).tobytes() == views["miter", "closed"]  # the defaults
    centre = {"camera": axial, "width": 64, "height": 64}
    assert client.pick("straight", 32.5, 32.5, joints="gap", ends="open", **centre)["hit"] is False
    assert client.pick("straight", 32.5, 32.5, joints="gap", **centre)["point"][0] == pytest.approx(0.5, abs=1e-3)
    assert client.pick("straight", 32.5, 32.5, **centre)["point"][0] == pytest.approx(0, abs=1e-3)

    # From above (nearly parallel rays), gap joints show the background between the segments
    # along the axis; mitred and round joints close the tube there.
    above = {"position": [20, 0, 200], "target": [20, 0, 0], "up": [0, 1, 0], "fovy": 7.2}

    def background_across_the_tube(**fields) -> int:
        im = image("straight", above, width=128, height=64, **fields)
        row = [im.getpixel((x, 32)) != im.getpixel((0, 0)) for x in range(128)]
        first, last = row.index(True), len(row) - 1 - row[::-1].index(True)
        return row[first:last + 1].count(False)

    assert background_across_the_tube(joints="gap") >= 7  # at least one pixel in each of the 7 gaps
    assert background_across_the_tube(joints="miter") == 0 and background_across_the_tube(joints="round") == 0
    # At the helix's bends, round joints (a spheroid at each) differ from mitred ones.
    helix = {j: image("helix", "fit", 96, 96, joints=j).tobytes() for j in ("gap", "miter", "round")}
    assert len(set(helix.values())) == 3

    # Bad values, and the old fields, in every request that builds tubelets.
    bad = [({"joints": "bevel"}, "joints"), ({"joints": True}, "joints"), ({"ends": True}, "ends"),
           ({"ends": "capped"}, "ends"), ({"shorten": False}, "shorten"), ({"caps": True}, "caps")]
    requests = [("/api/v1/render", {}), ("/api/v1/pick", {"x": 1, "y": 1}), ("/api/v1/jobs", {"orbit": {"frames": 1}})]
    for path, required in requests:
        for body, field in bad:
            r = client.session.post(client.base + path, json={"dataset": "straight", **required, **body})
            assert r.status_code == 400, (path, body, r.text)
            assert r.json()["error"]["field"] == field and r.json()["error"]["message"], (path, body)
