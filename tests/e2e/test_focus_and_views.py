"""Going to one element and keeping views: the search box finds an element by id and flies to it
(the camera's target is the centre of the element's bounding sphere, worked out here from its
samples), a picked element is highlighted in the frames and can be isolated or flown to, an
unknown id is named; a named view
is listed for its data set and its link restores camera and selection in the page as it runs
(no reload), as does a hash changed from outside (the address bar, back)."""
import math
import re
import urllib.parse

import requests
from test_view_overlay import camera_from_hash

from browser_server import TOKEN
from page_state import hash_part, open_view, wait_hash, wait_settled


def sphere(server, dataset, element):
    e = requests.get(f"{server.url}/api/v1/datasets/{dataset}/elements/{element}", verify=False,
                     headers={"Authorization": f"Bearer {TOKEN}"}).json()
    cs = [s["c"] for s in e["samples_data"]]
    centre = [(min(c[i] for c in cs) + max(c[i] for c in cs)) / 2 for i in range(3)]
    radius = max(math.dist(s["c"], centre) + max(s["r1"], s["r2"]) for s in e["samples_data"])
    return centre, radius


def wait_shown(page, ids):
    """Until the element table marks exactly IDS (strings) as shown."""
    page.wait_for_function("ids => JSON.stringify([...document.querySelectorAll('#elements tbody tr.shown')]"
                           ".map(r => r.dataset.id)) === JSON.stringify(ids)", arg=ids)


def wait_camera_change(page, old):
    wait_hash(page, f"!location.hash.includes({old!r})")


def cam_part(page):
    return re.search(r"cam=[^&]*", page.evaluate("location.hash")).group(0)


def test_the_search_box_flies_to_an_element(page, server, shots):
    open_view(page, server, "#ds=population")
    element = 1042
    old = cam_part(page)
    page.fill("#find-id", str(element))
    page.press("#find-id", "Enter")
    wait_camera_change(page, old)
    target, distance, _, _, fovy = camera_from_hash(page)
    centre, radius = sphere(server, "population", element)
    assert all(abs(a - b) <= 1e-4 * max(1, abs(b)) for a, b in zip(target, centre)), (target, centre)
    assert abs(distance - 1.1 * radius / math.sin(math.radians(fovy) / 2)) <= 1e-4 * distance
    assert page.inner_text("#picked-id") == f"element {element}"
    page.wait_for_function(f"document.querySelector('#stats-plot').dataset.picked === '{element}'")
    page.screenshot(path=str(shots / "found.png"))
    page.fill("#find-id", "999999")
    page.press("#find-id", "Enter")
    page.wait_for_selector("#error:not([hidden])")
    assert "no element 999999" in page.inner_text("#error")


def test_a_picked_element_can_be_isolated_and_flown_to(page, server):
    open_view(page, server, "#ds=straight")
    box = page.locator("#view").bounding_box()
    page.mouse.click(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    page.wait_for_selector("#picked-id")
    old = cam_part(page)
    page.click("#picked button:has-text('Fly to')")
    wait_camera_change(page, old)
    target, _, _, _, _ = camera_from_hash(page)
    centre, _ = sphere(server, "straight", 1)
    assert all(abs(a - b) <= 1e-3 * max(1, abs(b)) for a, b in zip(target, centre))
    page.click("#picked button:has-text('Isolate')")
    page.wait_for_function("location.hash.includes('el=1&') || location.hash.endsWith('el=1')")


def centre_pixel(page):
    return page.evaluate("""() => {
      const c = document.querySelector('#view');
      return Array.from(c.getContext('2d').getImageData(c.width >> 1, c.height >> 1, 1, 1).data.slice(0, 3));
    }""")


def test_picking_highlights_the_element_in_the_frames(page, server, shots):
    open_view(page, server, "#ds=straight", settled=True)
    before = centre_pixel(page)
    assert not (before[0] > before[1] > before[2] and before[0] > 150 and before[2] < 60), before  # not orange yet
    box = page.locator("#view").bounding_box()
    page.mouse.click(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    page.wait_for_selector("#picked-id")
    page.wait_for_function("""() => {
      const c = document.querySelector('#view');
      const [r, g, b] = c.getContext('2d').getImageData(c.width >> 1, c.height >> 1, 1, 1).data;
      return r > g && g > b && r > 150 && b < 60;
    }""", timeout=15000)
    page.screenshot(path=str(shots / "highlighted.png"))
    # A click on nothing takes the highlight away.
    page.mouse.click(box["x"] + 5, box["y"] + 5)
    page.wait_for_function("document.querySelector('#picked').textContent.includes('nothing')")
    page.wait_for_function("""() => {
      const c = document.querySelector('#view');
      const [r, g, b] = c.getContext('2d').getImageData(c.width >> 1, c.height >> 1, 1, 1).data;
      return !(r > g && g > b && r > 150 && b < 60);
    }""", timeout=15000)


def test_a_named_view_link_restores_camera_and_selection(page, server):
    open_view(page, server, "#ds=population")
    page.locator("#elements tbody tr").nth(4).click()
    wait_settled(page)  # refitted
    wait_hash(page, "!location.hash.includes('el=all') && location.hash.includes('cam=')")
    old = cam_part(page)
    page.keyboard.press("ArrowRight")
    wait_camera_change(page, old)
    saved = page.evaluate("location.hash")
    page.fill("#view-name", "fifth, turned")
    page.click("#save-view")
    link = page.locator("#views a", has_text="fifth, turned")
    assert link.count() == 1
    # Elsewhere, then back through the list.
    page.locator("#elements tbody tr").nth(9).click()
    page.wait_for_function(f"location.hash !== {saved!r}")
    page.keyboard.press("ArrowLeft")
    page.evaluate("window.pageOpenedOnce = true")  # gone if the page were loaded again
    link.click()
    # The page opens the view: the table shows its element, then its frames come.
    el = re.search(r"el=([^&]*)", saved).group(1)
    wait_shown(page, [el])
    wait_settled(page)
    wait_hash(page)
    assert urllib.parse.unquote(page.evaluate("location.hash")) == urllib.parse.unquote(saved)
    assert page.evaluate("window.pageOpenedOnce === true"), "the named view reloaded the page"
    # Listed for its data set only.
    page.select_option("#dataset", "helix")
    page.wait_for_function("location.hash.includes('ds=helix')")
    assert page.locator("#views a").count() == 0


def test_a_hash_changed_from_outside_opens_its_view_in_the_page(page, server):
    open_view(page, server, "#ds=population", settled=True)
    wait_hash(page, "location.hash.includes('cam=')")
    first = page.evaluate("location.hash")
    page.evaluate("window.pageOpenedOnce = true")
    # The address bar: another data set, one element, a camera of its own.
    element = str(requests.get(f"{server.url}/api/v1/datasets/helix/elements", verify=False,
                               headers={"Authorization": f"Bearer {TOKEN}"}).json()["elements"][0]["id"])
    cam = "0,0,0,40,0.5,0.3,45"
    page.evaluate(f"location.hash = '#ds=helix&el={element}&cam={cam}'")
    page.wait_for_function("document.querySelector('#dataset').value === 'helix'")
    wait_shown(page, [element])
    wait_settled(page)
    wait_hash(page)
    assert hash_part(page, "ds") == "helix"
    assert hash_part(page, "el") == element
    assert urllib.parse.unquote(hash_part(page, "cam")) == cam
    # Back: the first view again, in the same page (every element of the population shown).
    page.go_back()
    page.wait_for_function("document.querySelector('#dataset').value === 'population'")
    page.wait_for_function("document.querySelectorAll('#elements tbody tr').length > 1 && "
                           "[...document.querySelectorAll('#elements tbody tr')].every(r => r.classList.contains('shown'))")
    wait_settled(page)
    wait_hash(page)
    assert urllib.parse.unquote(page.evaluate("location.hash")) == urllib.parse.unquote(first)
    assert page.evaluate("window.pageOpenedOnce === true")
