"""The view's overlay: the axis triad shows the world axes as the camera sees them and follows an
orbit (checked against the camera the URL holds, projected in Python); the scale bar is as many
pixels long as its cells are at the target's distance."""
import math
import re
import urllib.parse

from page_state import open_view, wait_hash


def camera_from_hash(page):
    """target, distance, azimuth, elevation, fovy of the page's camera (its URL hash)."""
    cam = urllib.parse.unquote(re.search(r"cam=([^&]*)", page.evaluate("location.hash")).group(1))
    tx, ty, tz, d, az, el, fovy = (float(v) for v in cam.split(","))
    return (tx, ty, tz), d, az, el, fovy


def expected_axes(az, el):
    """Screen x (right) and y (down) of the unit world axes for an orbit camera with up +z."""
    forward = (-math.cos(el) * math.cos(az), -math.cos(el) * math.sin(az), -math.sin(el))
    right = (forward[1], -forward[0], 0.0)  # forward x (0, 0, 1)
    n = math.hypot(*right)
    right = tuple(v / n for v in right)
    up = (right[1] * forward[2] - right[2] * forward[1], right[2] * forward[0] - right[0] * forward[2],
          right[0] * forward[1] - right[1] * forward[0])
    axes = {"x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1)}
    return {k: (sum(a * b for a, b in zip(v, right)), -sum(a * b for a, b in zip(v, up))) for k, v in axes.items()}


def triad(page):
    return {k: tuple(float(v) for v in page.get_attribute("#triad", f"data-{k}").split(",")) for k in "xyz"}


def wait_for_hash_camera(page, old):
    wait_hash(page, f"!location.hash.includes({old!r})")


def test_the_triad_follows_an_orbit(page, server, shots):
    open_view(page, server, "#ds=helix")
    page.wait_for_selector("#triad:not([hidden])")
    for key in (None, "ArrowRight", "ArrowUp"):
        if key:
            old = re.search(r"cam=[^&]*", page.evaluate("location.hash")).group(0)
            page.keyboard.press(key)
            wait_for_hash_camera(page, old)
        _, _, az, el, _ = camera_from_hash(page)
        want, got = expected_axes(az, el), triad(page)
        for k in "xyz":
            assert abs(got[k][0] - want[k][0]) < 2e-3 and abs(got[k][1] - want[k][1]) < 2e-3, (key, k, got, want)
    page.screenshot(path=str(shots / "triad.png"))
    # z points up the screen for any orbit camera (up is +z).
    assert triad(page)["z"][1] < 0


def test_the_scale_bar_measures_cells_at_the_target(page, server):
    open_view(page, server, "#ds=helix")
    page.wait_for_selector("#scale-bar:not([hidden])")
    _, distance, _, _, fovy = camera_from_hash(page)
    height = page.eval_on_selector("#view", "c => c.clientHeight")
    per_pixel = 2 * distance * math.tan(math.radians(fovy) / 2) / height
    cells, px = float(page.get_attribute("#scale-bar", "data-cells")), float(page.get_attribute("#scale-bar", "data-px"))
    assert abs(px - cells / per_pixel) < 0.02 * px  # the hash rounds the camera to 6 digits
    assert 15 <= px <= 150
    assert re.match(r"\d+(\.\d+)? cells?", page.inner_text("#scale-label"))
    old = re.search(r"cam=[^&]*", page.evaluate("location.hash")).group(0)
    page.keyboard.press("+")  # zoom in: the same cells take more pixels, or fewer cells are shown
    wait_for_hash_camera(page, old)
    cells2, px2 = float(page.get_attribute("#scale-bar", "data-cells")), float(page.get_attribute("#scale-bar", "data-px"))
    assert (cells2, px2) != (cells, px) and px2 / cells2 > px / cells
