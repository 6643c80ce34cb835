"""What the browser tests read from the page and wait for: frames drawn, the canvas' pixels, the
URL hash, and the page's own signals of a settled view and a written hash (no fixed waits)."""
import re

from browser_server import TOKEN


def frames(page) -> int:
    return int(page.eval_on_selector("#view", "c => Number(c.dataset.frames || 0)"))


def wait_frames(page, more_than: int, timeout=15000):
    page.wait_for_function(f"Number(document.querySelector('#view').dataset.frames || 0) > {more_than}", timeout=timeout)


def canvas_stats(page):
    """Mean and spread of the canvas' pixels (a blank canvas has no spread)."""
    return page.evaluate("""() => {
      const c = document.querySelector('#view');
      const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      let s = 0, s2 = 0, n = 0;
      for (let i = 0; i < d.length; i += 4 * 7) { const v = d[i] + d[i + 1] + d[i + 2]; s += v; s2 += v * v; n++; }
      const m = s / n; return {mean: m, spread: Math.sqrt(s2 / n - m * m)};
    }""")


def canvas_digest(page) -> str:
    """The tail of the canvas as PNG: it ends in the checksums of all the pixel data, so it changes
    whenever the image does."""
    return page.evaluate("() => document.querySelector('#view').toDataURL('image/png').slice(-200)")


def hash_part(page, key) -> str:
    """One field of the URL hash, still percent-encoded."""
    return re.search(rf"{key}=([^&]*)", page.evaluate("location.hash")).group(1)


def open_view(page, server, hash_="", settled=False):
    """The page on the view the hash names, once a frame is drawn and its camera is in the hash
    (and, if SETTLED, once the view is settled: still and sharp)."""
    page.goto(f"{server.url}/?token={TOKEN}{hash_}")
    wait_frames(page, 0)
    wait_hash(page, "location.hash.includes('cam=')")
    if settled:
        wait_settled(page)


def wait_settled(page, timeout=30000):
    """Until the view shows the last frame the server sends for everything the page asked
    (web/live_view.js: data-settled)."""
    page.wait_for_function("document.querySelector('#view').dataset.settled === 'true'", timeout=timeout)


def wait_hash(page, condition="true", timeout=15000):
    """Until the JavaScript CONDITION holds and no hash write is pending (web/app.js writes it
    150 ms after the last change)."""
    page.wait_for_function(f"({condition}) && document.body.dataset.hashPending !== 'true'", timeout=timeout)
