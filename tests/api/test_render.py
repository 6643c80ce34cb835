"""POST /render and /pick: formats, headers, and every kind of bad request answered with a 4xx
naming the field."""
import json

import pytest

from frames import decoded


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


def test_shortening_and_caps_change_the_geometry(client):
    # Seen along its axis, the straight tube shows its sections: open, shortened tubelets let the
    # view through the gaps between them; caps close them.
    cam = {"position": [-30, 0, 0], "target": [20, 0, 0], "up": [0, 0, 1], "fovy": 20}

    def pixels(**fields):
        return decoded(client.render("straight", camera=cam, width=64, height=64, format="png", **fields).image, "PNG").tobytes()

    plain = pixels()
    assert plain != pixels(caps=True) and plain != pixels(shorten=False)
    r = client.session.post(client.base + "/api/v1/render", json={"dataset": "straight", "caps": "yes"})
    assert r.status_code == 400 and r.json()["error"]["field"] == "caps"
