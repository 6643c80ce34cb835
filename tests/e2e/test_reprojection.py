"""Reprojection between frames (web/reprojection.js): while the camera moves, the newest frame is
drawn from the new camera with its depth section, in a canvas over the view, and the true frame
replaces it. Checked on the helix: the re-projected view is much closer to the true frame of
that camera than the old frame was; with the setting off nothing is re-projected and frames come
without depth."""
from page_state import open_view, wait_settled

# Runs in the page: presses a key that orbits the camera (three times at once: one camera message,
# 16° round the helix) and resolves with the share of pixels that differ clearly (by more than
# 48 of 765 in the sum of R, G and B: more than JPEG and AO noise) between the true frame for the
# new camera and the frame before, and between it and the re-projected view (null when nothing
# was re-projected).
MEASURE = """(key) => new Promise((resolve, reject) => {
  const view = document.querySelector('#view'), overlay = document.querySelector('#reprojected');
  const grab = (c) => {
    const t = document.createElement('canvas');
    t.width = view.width; t.height = view.height;
    const x = t.getContext('2d');
    x.drawImage(c, 0, 0, t.width, t.height);
    return x.getImageData(0, 0, t.width, t.height).data;
  };
  const diff = (a, b) => {
    let n = 0;
    for (let i = 0; i < a.length; i += 4)
      n += Math.abs(a[i] - b[i]) + Math.abs(a[i + 1] - b[i + 1]) + Math.abs(a[i + 2] - b[i + 2]) > 48;
    return n / (a.length / 4);
  };
  const before = grab(view);
  let reprojected = null, seq = -1, reprojections = 0;
  const sent = Number(view.dataset.cameraSeq || 0);
  view.addEventListener('viewdrawn', (e) => {
    if (e.detail.kind === 'reprojected') {
      reprojections++;
      if (!reprojected) { reprojected = grab(overlay); seq = e.detail.seq; }
      return;
    }
    const target = reprojected ? seq : sent + 1;
    if (e.detail.seq < target) return;
    const truth = grab(view);
    resolve({ reprojections, overlayHidden: overlay.hidden, old: diff(before, truth),
              reprojected: reprojected ? diff(reprojected, truth) : null });
  });
  setTimeout(() => reject(new Error('no frame for the new camera')), 15000);
  for (let i = 0; i < 3; i++) window.dispatchEvent(new KeyboardEvent('keydown', { key }));
})"""


def open_still_view(page, server):
    open_view(page, server, "#ds=helix", settled=True)


def test_a_moved_camera_sees_the_frame_reprojected_then_the_true_frame(page, server, shots):
    open_still_view(page, server)
    assert page.evaluate("() => !!document.createElement('canvas').getContext('webgl2')"), "no WebGL 2 in this browser"
    r = page.evaluate(MEASURE, "ArrowRight")
    print(r)
    assert r["reprojections"] >= 1
    assert r["old"] > 0.02, "the orbit should change the image"
    # This browser's WebGL is software: the mesh is pooled to 16k texels and drawn at half size.
    assert r["reprojected"] < 0.6 * r["old"], r
    assert r["overlayHidden"], "the true frame replaces the re-projected view"
    page.screenshot(path=str(shots / "reprojected.png"))


def test_reprojection_off_draws_frames_only(page, server):
    open_still_view(page, server)
    page.uncheck("#reproject")  # frames without depth from now on
    wait_settled(page)
    r = page.evaluate(MEASURE, "ArrowLeft")
    assert r["reprojections"] == 0 and r["reprojected"] is None
    assert r["overlayHidden"]
