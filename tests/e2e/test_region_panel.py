"""Cutting into the hairball from the page (web/region_panel.js): a box selects exactly the
elements the element API's spatial query returns (the table lists them, the frame changes,
"Box at pick" centres it on the picked point, with the brush both apply, a link restores it), a
clipping plane changes the frame and the pick behind it, the others can be shown faint, colour
along the elements has its legend, and the data set's domain is drawn as a box."""
import math
import re
import urllib.parse

import requests
from test_statistics import drag_over_plot, open_stats, shown_rows
from test_view_overlay import camera_from_hash

from browser_server import TOKEN
from page_state import canvas_digest, open_view, wait_hash, wait_settled


def api(server, path, **params):
    r = requests.get(f"{server.url}/api/v1/{path}", verify=False, headers={"Authorization": f"Bearer {TOKEN}"}, params=params)
    r.raise_for_status()
    return r.json()


def box_in_url(page):
    m = re.search(r"bx=([^&]*)", page.evaluate("location.hash"))
    return urllib.parse.unquote(m.group(1)) if m else None


def wait_rows(page, count):
    page.wait_for_function(f"document.querySelectorAll('#elements tbody tr').length === {count}")


def test_a_box_selects_exactly_what_the_spatial_query_returns(page, server, shots):
    open_stats(page, server)
    wait_settled(page)
    before = canvas_digest(page)
    page.check("#box-on")
    wait_hash(page, "location.hash.includes('bx=')")
    box = box_in_url(page)
    want = set(api(server, "datasets/population/element-statistics", box=box)["id"])
    assert 0 < len(want) < 200
    wait_rows(page, len(want))
    shown, listed = shown_rows(page)
    assert shown == listed == want
    assert "selection" in page.get_attribute("#region-overlay", "data-boxes")
    wait_settled(page)
    assert canvas_digest(page) != before
    page.screenshot(path=str(shots / "box-selection.png"))
    # Moving a corner by number: the selection follows the API's answer for the new box.
    page.fill("#box-hi-x", str(float(page.input_value("#box-hi-x")) + 20))
    page.dispatch_event("#box-hi-x", "change")
    wait_hash(page, f"!location.hash.includes({'bx=' + urllib.parse.quote(box, safe='')!r})")
    box = box_in_url(page)
    want = set(api(server, "datasets/population/element-statistics", box=box)["id"])
    wait_rows(page, len(want))
    assert shown_rows(page)[0] == want
    # With a brush: both apply, as the API's filters and box together.
    drag_over_plot(page, 0.05, 0.05, 0.95, 0.6)
    wait_hash(page, "location.hash.includes('br=')")
    l0, l1, d0, d1 = (float(v) for v in urllib.parse.unquote(re.search(r"br=([^&]*)", page.evaluate("location.hash")).group(1)).split(","))
    both = set(api(server, "datasets/population/element-statistics", box=box_in_url(page), min_length=repr(l0),
                   max_length=repr(l1), min_scalar_difference=repr(d0), max_scalar_difference=repr(d1))["id"])
    assert both <= want
    wait_rows(page, len(both))
    assert shown_rows(page)[0] == both
    # A link with the box restores it and its selection.
    link = page.evaluate("location.hash")
    page.goto("about:blank")
    open_stats(page, server, link)
    wait_rows(page, len(both))
    assert page.is_checked("#box-on") and shown_rows(page)[0] == both


def test_the_cuts_slab_selects_what_lies_within_it(page, server):
    open_view(page, server, "#ds=population")
    page.select_option("#clip-mode", "slab")
    page.fill("#clip-thickness", "40")
    page.dispatch_event("#clip-thickness", "change")
    page.check("#slab-select")
    page.wait_for_function("document.querySelector('#slab-select').dataset.slab")
    slab = page.get_attribute("#slab-select", "data-slab")
    values = [float(v) for v in slab.split(",")]
    assert values[3:] == [0, 0, 1, 40]
    want = set(api(server, "datasets/population/element-statistics", slab=slab)["id"])
    assert 0 < len(want) < 200
    wait_rows(page, len(want))
    assert shown_rows(page)[0] == want
    page.wait_for_function("location.hash.includes('cut=slab') && !location.hash.includes('el=')")
    # Leaving the slab mode leaves its selection: every element again.
    page.select_option("#clip-mode", "none")
    wait_rows(page, 200)


def centre_pick(page):
    """Clicks the view's centre: (element id or None, depth)."""
    box = page.locator("#view").bounding_box()
    page.evaluate("document.querySelector('#picked').textContent = ''")
    page.mouse.click(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    page.wait_for_function("document.querySelector('#picked').textContent.length > 0")
    text = page.inner_text("#picked")
    if "nothing under the cursor" in text:
        return None, math.inf
    return int(re.search(r"element (\d+)", text).group(1)), float(re.search(r"depth ([\d.]+)", text).group(1))


def test_a_clip_plane_changes_the_frame_and_the_pick_behind_it(page, server, shots):
    open_view(page, server, "#ds=population", settled=True)
    element, depth = centre_pick(page)
    assert element is not None, "the fitted view shows an element at its centre"
    wait_settled(page)  # the pick's highlight drawn
    before = canvas_digest(page)
    # A plane across the view direction, just behind the picked point, keeping the far side.
    target, distance, az, el, _ = camera_from_hash(page)
    forward = (-math.cos(el) * math.cos(az), -math.cos(el) * math.sin(az), -math.sin(el))
    position = [target[i] - distance * forward[i] for i in range(3)]
    hit = [position[i] + depth * forward[i] for i in range(3)]
    b = api(server, "datasets/population")["bounds"]
    corners = [[(b["hi"] if (k >> i) & 1 else b["lo"])[i] for i in range(3)] for k in range(8)]
    along = [sum(c[i] * forward[i] for i in range(3)) for c in corners]
    lo, hi = min(along), max(along)
    at = math.ceil((sum(hit[i] * forward[i] for i in range(3)) - lo) / (hi - lo) * 1000) + 1
    page.select_option("#clip-axis", "view")
    page.select_option("#clip-mode", "plane")
    page.evaluate(f"(() => {{ const s = document.querySelector('#clip-at'); s.value = '{at}'; s.dispatchEvent(new Event('input')); }})()")
    wait_settled(page)
    assert canvas_digest(page) != before
    after, after_depth = centre_pick(page)
    assert after_depth > depth, (element, depth, after, after_depth)
    page.screenshot(path=str(shots / "clip-plane.png"))
    # A link keeps the cut.
    wait_hash(page, "location.hash.includes('cut=plane')")
    link = page.evaluate("location.hash")
    page.goto("about:blank")
    open_view(page, server, link)
    assert page.input_value("#clip-mode") == "plane" and page.input_value("#clip-axis") == "view"
    assert centre_pick(page) == (after, after_depth)
    # Off again: the first surface is back.
    page.select_option("#clip-mode", "none")
    wait_settled(page)
    assert centre_pick(page) == (element, depth)


def test_box_at_pick_centres_the_box_on_the_picked_point(page, server):
    open_view(page, server, "#ds=population", settled=True)
    element, depth = centre_pick(page)
    assert element is not None
    target, distance, az, el, _ = camera_from_hash(page)
    forward = (-math.cos(el) * math.cos(az), -math.cos(el) * math.sin(az), -math.sin(el))
    hit = [target[i] - distance * forward[i] + depth * forward[i] for i in range(3)]
    page.click("#box-at-pick")
    wait_hash(page, "location.hash.includes('bx=')")
    lo = [float(page.input_value(f"#box-lo-{a}")) for a in "xyz"]
    hi = [float(page.input_value(f"#box-hi-{a}")) for a in "xyz"]
    for i in range(3):
        assert abs((lo[i] + hi[i]) / 2 - hit[i]) < 0.05, (lo, hi, hit)
    # The picked element's centre line runs a radius or two from its surface: within the box.
    want = set(api(server, "datasets/population/element-statistics", box=box_in_url(page))["id"])
    assert element in want
    wait_rows(page, len(want))
    assert shown_rows(page)[0] == want


def test_the_others_can_be_shown_faint(page, server, shots):
    open_view(page, server, "#ds=population")
    page.check("#box-on")
    wait_hash(page, "location.hash.includes('bx=')")
    wait_settled(page)
    hidden = canvas_digest(page)
    page.check("#context-faint")
    wait_hash(page, "location.hash.includes('ctx=faint')")
    wait_settled(page)
    assert canvas_digest(page) != hidden
    page.screenshot(path=str(shots / "faint-context.png"))


def test_colour_along_the_elements_has_its_legend(page, server):
    open_view(page, server, "#ds=population")
    want = requests.post(f"{server.url}/api/v1/render", verify=False, headers={"Authorization": f"Bearer {TOKEN}"},
                         json={"dataset": "population", "width": 16, "height": 16, "color_by": "curvature"})
    want = __import__("json").loads(want.headers["X-Color-Range"])
    page.select_option("#color-by", "curvature")
    page.wait_for_selector("#legend:not([hidden])[data-by='curvature']")
    assert "curvature" in page.inner_text("#legend-title")
    assert float(page.get_attribute("#legend", "data-lo")) == want["lo"]
    assert float(page.get_attribute("#legend", "data-hi")) == want["hi"]
    assert "/ cell" in page.inner_text("#legend-hi")


def test_the_domain_box_is_drawn_where_the_metadata_gives_it(page, server, shots):
    open_view(page, server, "#ds=population")
    page.check("#domain-box")
    page.wait_for_function("(document.querySelector('#region-overlay').dataset.boxes || '').includes('domain')")
    drawn = page.evaluate("""() => {
      const c = document.querySelector('#region-overlay');
      const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      let n = 0;
      for (let i = 3; i < d.length; i += 4) n += d[i] > 0;
      return n;
    }""")
    assert drawn > 200
    # Each corner of the domain, projected here from the page's camera, is drawn where it falls.
    target, distance, az, el, fovy = camera_from_hash(page)
    forward = (-math.cos(el) * math.cos(az), -math.cos(el) * math.sin(az), -math.sin(el))
    right = (forward[1], -forward[0], 0.0)
    right = tuple(v / math.hypot(*right) for v in right)
    up = (right[1] * forward[2] - right[2] * forward[1], right[2] * forward[0] - right[0] * forward[2],
          right[0] * forward[1] - right[1] * forward[0])
    position = [target[i] - distance * forward[i] for i in range(3)]
    w, h = page.evaluate("[document.querySelector('#region-overlay').width, document.querySelector('#region-overlay').height]")
    f = h / 2 / math.tan(math.radians(fovy) / 2)
    seen = 0
    for k in range(8):
        corner = [128.0 if (k >> i) & 1 else 0.0 for i in range(3)]
        d = [corner[i] - position[i] for i in range(3)]
        z = sum(a * b for a, b in zip(d, forward))
        x = w / 2 + f * sum(a * b for a, b in zip(d, right)) / z
        y = h / 2 - f * sum(a * b for a, b in zip(d, up)) / z
        if not (3 <= x < w - 3 and 3 <= y < h - 3):
            continue
        seen += 1
        alpha = page.evaluate(f"""() => {{
          const d = document.querySelector('#region-overlay').getContext('2d').getImageData({int(x) - 2}, {int(y) - 2}, 5, 5).data;
          let m = 0;
          for (let i = 3; i < d.length; i += 4) m = Math.max(m, d[i]);
          return m;
        }}""")
        assert alpha > 0, (k, x, y)
    assert seen >= 4
    page.screenshot(path=str(shots / "domain-box.png"))
    # The helix's metadata gives no domain: nothing drawn.
    page.goto("about:blank")
    open_view(page, server, "#ds=helix")
    page.check("#domain-box")  # the overlay is redrawn at once (web/view_overlay.js): no box to draw
    assert page.get_attribute("#region-overlay", "data-boxes") == ""
