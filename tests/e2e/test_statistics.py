"""The statistics panel (web/statistics_panel.js) linked to the view: brushing a box over the
length–Δφ plot shows exactly the elements the element API's filters return for that box (the
table lists them and the frame changes); a link with the brush restores it; elements selected in
the table or picked in the view are marked in the plot; log scales and clearing."""
import re
import urllib.parse

import requests

from browser_server import TOKEN
from page_state import canvas_digest, open_view, wait_hash, wait_settled


def open_stats(page, server, hash_="#ds=population"):
    open_view(page, server, hash_)
    page.wait_for_selector("#stats-plot[data-count]")


def brush_in_url(page):
    """The brush the URL holds: l0, l1, d0, d1 (or None)."""
    m = re.search(r"br=([^&]*)", page.evaluate("location.hash"))
    return [float(v) for v in urllib.parse.unquote(m.group(1)).split(",")] if m else None


def drag_over_plot(page, x0, y0, x1, y1):
    """A drag across the plot's area, corners as fractions of it."""
    box = page.locator("#stats-plot .u-over").bounding_box()
    at = lambda fx, fy: (box["x"] + fx * box["width"], box["y"] + fy * box["height"])
    page.mouse.move(*at(x0, y0))
    page.mouse.down()
    page.mouse.move(*at(x1, y1), steps=8)
    page.mouse.up()


def api_ids(server, l0, l1, d0, d1):
    r = requests.get(f"{server.url}/api/v1/datasets/population/elements", verify=False,
                     headers={"Authorization": f"Bearer {TOKEN}"},
                     params={"min_length": repr(l0), "max_length": repr(l1), "min_scalar_difference": repr(d0),
                             "max_scalar_difference": repr(d1), "limit": 10000})
    r.raise_for_status()
    return {e["id"] for e in r.json()["elements"]}


def shown_rows(page):
    """Ids of the table's rows marked as shown, and of all its rows."""
    rows = page.eval_on_selector_all("#elements tbody tr", "rs => rs.map(r => [Number(r.dataset.id), r.classList.contains('shown')])")
    return {i for i, s in rows if s}, {i for i, _ in rows}


def test_brushing_shows_exactly_what_the_api_filters_return(page, server, shots):
    open_stats(page, server)
    assert page.get_attribute("#stats-plot", "data-count") == "200"
    wait_settled(page)
    before = canvas_digest(page)
    drag_over_plot(page, 0.25, 0.2, 0.7, 0.75)
    page.wait_for_function("location.hash.includes('br=')")
    l0, l1, d0, d1 = brush_in_url(page)
    assert l0 < l1 and d0 < d1
    want = api_ids(server, l0, l1, d0, d1)
    assert 0 < len(want) < 200
    page.wait_for_function(f"document.querySelectorAll('#elements tbody tr').length === {len(want)}")
    shown, listed = shown_rows(page)
    assert shown == listed == want
    assert page.get_attribute("#stats-plot", "data-brushed") == str(len(want))
    assert page.get_attribute("#stats-plot", "data-marked") == str(len(want))
    assert f"{len(want)} of 200" in page.inner_text("#stats-summary")
    wait_settled(page)
    assert canvas_digest(page) != before
    page.screenshot(path=str(shots / "statistics-brush.png"))


def test_a_link_with_a_brush_restores_it(page, server):
    open_stats(page, server)
    drag_over_plot(page, 0.1, 0.1, 0.5, 0.9)
    wait_hash(page, "location.hash.includes('br=')")
    link, brush = page.evaluate("location.hash"), brush_in_url(page)
    want = api_ids(server, *brush)
    page.goto("about:blank")
    open_stats(page, server, link)
    page.wait_for_function(f"document.querySelectorAll('#elements tbody tr').length === {len(want)}")
    assert shown_rows(page) == (want, want)
    assert brush_in_url(page) == brush
    select = page.locator("#stats-plot .u-select").bounding_box()
    assert select["width"] > 10 and select["height"] > 10  # the box is drawn again


def test_table_and_pick_selections_are_marked_in_the_plot(page, server):
    open_stats(page, server)
    row = page.locator("#elements tbody tr").nth(5)
    element = int(row.get_attribute("data-id"))
    row.click()
    page.wait_for_function("document.querySelector('#stats-plot').dataset.marked === '1'")
    page.wait_for_function(f"location.hash.includes('el={element}')")
    # Picking marks the element picked (the straight element fills the middle of its view).
    page.goto("about:blank")
    open_stats(page, server, "#ds=straight")
    box = page.locator("#view").bounding_box()
    page.mouse.click(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    page.wait_for_selector("#picked-id")
    assert page.inner_text("#picked-id") == "element 1"
    page.wait_for_function("document.querySelector('#stats-plot').dataset.picked === '1'")


def test_a_table_selection_replaces_the_brush_and_clear_shows_all(page, server):
    open_stats(page, server)
    drag_over_plot(page, 0.2, 0.2, 0.8, 0.8)
    page.wait_for_function("location.hash.includes('br=')")
    page.click("#stats-clear")
    page.wait_for_function("location.hash.includes('el=all') && !location.hash.includes('br=')")
    page.wait_for_function("document.querySelectorAll('#elements tbody tr').length === 200")
    assert page.get_attribute("#stats-plot", "data-brushed") == "200"
    drag_over_plot(page, 0.2, 0.2, 0.8, 0.8)
    page.wait_for_function("location.hash.includes('br=')")
    page.locator("#elements tbody tr").nth(0).click()
    page.wait_for_function("!location.hash.includes('br=') && !location.hash.includes('el=all')")


def test_log_scales_redraw_with_the_same_points(page, server, shots):
    open_stats(page, server)
    for box in ("#stats-log-x", "#stats-log-y"):
        page.check(box)
    page.wait_for_selector("#stats-plot[data-scales='log,log']")
    assert page.get_attribute("#stats-plot", "data-count") == "200"
    drag_over_plot(page, 0.3, 0.3, 0.6, 0.6)
    page.wait_for_function("location.hash.includes('br=')")
    want = api_ids(server, *brush_in_url(page))
    page.wait_for_function(f"document.querySelectorAll('#elements tbody tr').length === {len(want)}")
    assert shown_rows(page)[0] == want
    page.screenshot(path=str(shots / "statistics-log.png"))
