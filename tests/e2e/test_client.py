"""The web client end to end: frames, orbiting, keys, selection, sorting, filters, settings,
picking, saving, restarts, a wrong token, and the MJPEG fallback."""
import json
import re

from PIL import Image

from browser_server import TOKEN
from listen_ports import listen_ports
from page_state import canvas_digest, canvas_stats, frames, hash_part, open_view, wait_frames, wait_hash, wait_settled


def test_page_loads_and_shows_a_frame(page, server, shots):
    open_view(page, server, "#ds=population")
    assert canvas_stats(page)["spread"] > 5
    assert re.search(r"fps", page.inner_text("#status"))
    wait_settled(page)
    page.screenshot(path=str(shots / "population.png"))


def test_dragging_changes_the_image_and_the_url(page, server, shots):
    open_view(page, server, "#ds=helix", settled=True)
    before_hash, before_img, n = page.evaluate("location.hash"), canvas_digest(page), frames(page)
    box = page.locator("#view").bounding_box()
    page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    page.mouse.down()
    for i in range(10):
        page.mouse.move(box["x"] + box["width"] / 2 + 20 * i, box["y"] + box["height"] / 2 + 5 * i)
        page.wait_for_timeout(30)
    page.mouse.up()
    wait_frames(page, n)
    wait_hash(page, f"location.hash !== {before_hash!r}")
    wait_settled(page)
    assert canvas_digest(page) != before_img
    page.wait_for_function("/latency \\d+ ms/.test(document.querySelector('#status').textContent)")
    cam = re.search(r"cam=([^&]+)", page.evaluate("location.hash")).group(1)
    assert cam != re.search(r"cam=([^&]+)", before_hash).group(1)
    page.screenshot(path=str(shots / "helix-orbited.png"))
    # The link reopens the same view: the page starts from the camera in the hash.
    link = page.url
    page.goto("about:blank")
    page.goto(link)
    wait_frames(page, 0)
    wait_hash(page)
    reopened = re.search(r"cam=([^&]+)", page.evaluate("location.hash")).group(1)
    assert reopened == cam


def test_selecting_an_element_changes_the_frame(page, server, shots):
    open_view(page, server, "#ds=population", settled=True)
    before = canvas_digest(page)
    page.locator("#elements tbody tr").nth(3).click()
    wait_hash(page, "location.hash.includes('el=') && !location.hash.includes('el=all')")
    wait_settled(page)
    assert canvas_digest(page) != before
    page.screenshot(path=str(shots / "one-element.png"))


def test_clicking_an_element_shows_its_id(page, server, shots):
    open_view(page, server, "#ds=straight")
    box = page.locator("#view").bounding_box()
    page.mouse.click(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    page.wait_for_selector("#picked-id")
    assert page.inner_text("#picked-id") == "element 1"
    page.screenshot(path=str(shots / "picked.png"))


def test_a_wrong_token_shows_an_error(page, server, shots):
    page.goto(f"{server.url}/?token=wrong")
    page.wait_for_selector("#error:not([hidden])")
    assert "token" in page.inner_text("#error")
    page.screenshot(path=str(shots / "wrong-token.png"))


def test_frames_come_back_after_a_server_restart(page, server):
    open_view(page, server, "#ds=helix")
    server.stop()
    page.wait_for_function("document.querySelector('#status').textContent.includes('retrying')", timeout=15000)
    n = frames(page)
    server.start()
    wait_frames(page, n, timeout=30000)
    assert "live" in page.inner_text("#status")


def test_mjpeg_fallback_when_the_websocket_port_is_closed(page, server, shots):
    closed = listen_ports(1)[0]

    def config(route):
        response = route.fetch()
        body = response.json()
        body["websocket_port"] = closed  # as if only the main port were forwarded
        body.pop("public_url", None)     # (and, behind a proxy, as if it did not route the WebSocket)
        route.fulfill(response=response, json=body)

    page.route("**/api/v1/config", config)
    page.goto(f"{server.url}/?token={TOKEN}#ds=population")
    wait_frames(page, 0, timeout=30000)
    page.wait_for_function("document.querySelector('#status').textContent.includes('MJPEG')")
    n = frames(page)
    box = page.locator("#view").bounding_box()
    page.mouse.move(box["x"] + 300, box["y"] + 300)
    page.mouse.down()
    page.mouse.move(box["x"] + 420, box["y"] + 330, steps=6)
    page.mouse.up()
    wait_frames(page, n)
    page.screenshot(path=str(shots / "mjpeg-fallback.png"))


def test_save_image_downloads_a_full_quality_png(page, server):
    open_view(page, server, "#ds=helix")
    with page.expect_download() as d:
        page.click("#save")
    assert d.value.suggested_filename == "helix.png"
    with Image.open(d.value.path()) as image:
        assert image.format == "PNG"
        size = page.evaluate("[document.querySelector('#view').width, document.querySelector('#view').height]")
        assert list(image.size) == size


def test_filters_narrow_the_element_list(page, server):
    open_view(page, server, "#ds=population")
    total = page.locator("#elements tbody tr").count()
    page.fill("#min-length", "30")
    page.dispatch_event("#min-length", "change")
    page.wait_for_function(f"document.querySelectorAll('#elements tbody tr').length < {total}")
    lengths = [float(t) for t in page.locator("#elements tbody tr td:nth-child(3)").all_inner_texts()]
    assert lengths and all(v >= 30 for v in lengths)


def test_a_column_header_sorts_the_table_both_ways(page, server):
    open_view(page, server, "#ds=population")
    header = "#elements th[data-sort='linear_length']"
    lengths = lambda: [float(t) for t in page.locator("#elements tbody tr td:nth-child(3)").all_inner_texts()]
    page.click(header)
    page.wait_for_selector(f"{header}.sorted.asc")
    assert lengths() == sorted(lengths())
    page.click(header)
    page.wait_for_selector(f"{header}.sorted:not(.asc)")
    assert lengths() == sorted(lengths(), reverse=True)


def steer_with_keys(page):
    """Orbits and zooms with the keys; returns the camera (URL-hash form) it started from."""
    fitted = hash_part(page, "cam")
    page.keyboard.press("ArrowLeft")
    page.keyboard.press("+")
    page.wait_for_function(f"!location.hash.includes('cam={fitted}')")
    return fitted


def test_keys_steer_the_camera(page, server):
    open_view(page, server, "#ds=helix", settled=True)
    steer_with_keys(page)


def test_fit_right_after_steering_brings_the_fitted_camera_back(page, server):
    open_view(page, server, "#ds=helix", settled=True)
    fitted = steer_with_keys(page)
    page.keyboard.press("f")
    page.wait_for_function(f"location.hash.includes('cam={fitted}')", timeout=5000)


def test_checked_rows_a_key_and_the_data_set_menu_change_the_scene(page, server):
    open_view(page, server, "#ds=population")
    ids = page.locator("#elements tbody tr").evaluate_all("rows => rows.map(r => r.dataset.id)")
    for i in (1, 2):
        page.locator("#elements tbody tr").nth(i).locator("input").check()
    page.click("#show-selected")
    page.wait_for_function(f"location.hash.includes('el={ids[1]}%2C{ids[2]}')")
    assert page.locator("#elements tbody tr.shown").count() == 2
    page.keyboard.press("a")  # back to every element
    page.wait_for_function("location.hash.includes('el=all')")
    page.click("#elements tbody tr:nth-child(4) td:nth-child(2)")
    page.wait_for_function("!location.hash.includes('el=all')")
    page.select_option("#dataset", "helix")
    page.wait_for_function("location.hash.includes('ds=helix')")
    assert hash_part(page, "el") == "all"


def test_settings_reach_the_server(page, server):
    open_view(page, server, "#ds=helix")
    page.fill("#quality", "50")
    page.dispatch_event("#quality", "change")
    page.wait_for_function("document.querySelector('#status').textContent.includes('q50')")
    wait_settled(page)
    before = canvas_digest(page)
    page.check("#shadows")
    wait_settled(page)
    assert canvas_digest(page) != before


def test_joints_and_open_ends_reach_the_server(page, server):
    created, sent = [], []
    page.on("request", lambda r: created.append(r.post_data_json)
            if r.method == "POST" and r.url.endswith("/api/v1/sessions") else None)
    page.on("websocket", lambda ws: ws.on("framesent", lambda payload: sent.append(payload)))
    open_view(page, server, "#ds=straight")
    assert created[-1]["joints"] == "miter" and created[-1]["ends"] == "closed"  # the session starts with the defaults
    scenes = lambda: [m for m in map(json.loads, (p for p in sent if isinstance(p, str))) if m["type"] == "scene"]
    wait_settled(page)
    before = canvas_digest(page)
    page.select_option("#joints", "gap")
    wait_settled(page)
    assert scenes()[-1]["joints"] == "gap" and scenes()[-1]["ends"] == "closed"
    gaps = canvas_digest(page)
    assert gaps != before
    page.check("#open-ends")
    wait_settled(page)
    assert scenes()[-1]["joints"] == "gap" and scenes()[-1]["ends"] == "open"
    assert canvas_digest(page) != gaps
