"""The colour legend: hidden while colour is by id; by length or Δφ it shows the range the API
reports for the shown elements (their least and greatest value, from GET /element-statistics),
the whole population's and then a brush's, with the server's colour map."""
import requests
from test_statistics import brush_in_url, drag_over_plot

from browser_server import TOKEN
from page_state import open_view


def columns(server, **filters):
    r = requests.get(f"{server.url}/api/v1/datasets/population/element-statistics", params=filters, verify=False,
                     headers={"Authorization": f"Bearer {TOKEN}"})
    r.raise_for_status()
    return r.json()


def legend_range(page, by):
    page.wait_for_function(f"document.querySelector('#legend').dataset.by === '{by}' && !document.querySelector('#legend').hidden")
    return float(page.get_attribute("#legend", "data-lo")), float(page.get_attribute("#legend", "data-hi"))


def test_the_legend_shows_the_range_the_api_reports(page, server, shots):
    open_view(page, server, "#ds=population")
    page.wait_for_selector("#stats-plot[data-count]")
    assert page.locator("#legend").is_hidden()
    everything = columns(server)
    page.select_option("#color-by", "length")
    assert legend_range(page, "length") == (min(everything["linear_length"]), max(everything["linear_length"]))
    assert page.inner_text("#legend-hi").endswith("cells")
    page.select_option("#color-by", "scalar")
    assert legend_range(page, "scalar") == (min(everything["scalar_difference"]), max(everything["scalar_difference"]))
    # The bar is the server's colour map.
    stops = requests.get(f"{server.url}/api/v1/config", verify=False, headers={"Authorization": f"Bearer {TOKEN}"}).json()["color_map"]
    bar = page.eval_on_selector("#legend-bar", "e => e.style.background")
    assert f"rgb({stops[0][0]}, {stops[0][1]}, {stops[0][2]})" in bar and f"rgb({stops[-1][0]}, {stops[-1][1]}, {stops[-1][2]})" in bar
    # A brush: the range of the elements it shows.
    page.select_option("#color-by", "length")
    drag_over_plot(page, 0.2, 0.1, 0.6, 0.9)
    page.wait_for_function("location.hash.includes('br=')")
    l0, l1, d0, d1 = brush_in_url(page)
    some = columns(server, min_length=repr(l0), max_length=repr(l1), min_scalar_difference=repr(d0), max_scalar_difference=repr(d1))
    want = (min(some["linear_length"]), max(some["linear_length"]))
    page.wait_for_function(f"Number(document.querySelector('#legend').dataset.hi) === {want[1]!r}"
                           f" && Number(document.querySelector('#legend').dataset.lo) === {want[0]!r}")
    page.screenshot(path=str(shots / "legend.png"))
    page.select_option("#color-by", "id")
    page.wait_for_function("document.querySelector('#legend').hidden")
