"""Interactive sessions: WebSocket frames, coalescing of fast cameras, accumulation when still,
two sessions at once, bad messages, the session cap, and the MJPEG fallback. The WebSocket side
goes through de_client's Session; the messages are checked against session.schema.json."""
import contextlib
import json
import threading
import time

import jsonschema
import pytest
import requests

from de_client import SessionClosed, SessionError
from frames import check, decoded, next_frame, next_message, open_session, orbit_camera
from metrics_text import metric, parse_metrics


def next_error(session) -> dict:
    """The session's next message, which must be an error message."""
    message = next_message(session)
    assert isinstance(message, dict) and message["type"] == "error", message
    return message


def test_create_session_links(server, client):
    links = client.create_session(dataset="straight", width=64, height=48)
    assert links["websocket_url"] == server.ws_url(links["id"], token="")
    assert links["mjpeg_url"] == f"/api/v1/sessions/{links['id']}/mjpeg"
    got = client.session.get(server.url + f"/api/v1/sessions/{links['id']}").json()
    assert got["id"] == links["id"] and got["connected"] is False and got["dataset"] == "straight"
    assert any(s["id"] == links["id"] for s in client.session.get(server.url + "/api/v1/sessions").json()["sessions"])
    client.close_session(links["id"])
    assert client.session.get(server.url + f"/api/v1/sessions/{links['id']}").status_code == 404


def test_frames_answer_cameras_then_sharpen_and_stop(client):
    with open_session(client, dataset="population", width=96, height=64, max_accumulation=4, ao_samples=1,
                      moving_budget_ms=0) as s:
        assert s.send_camera(orbit_camera(3, 400), seq=7) == 7
        seen = []
        while True:  # the fitted first view may arrive first; wait for the camera's answer
            header, image = next_frame(s)
            seen.append(header)
            if header["seq"] == 7 and header["accumulated"] == 4:
                break
        assert image.size == (96, 64) and header["width"] == 96 and header["height"] == 64
        answers = [h for h in seen if h["seq"] == 7]
        assert [h["accumulated"] for h in answers] == [1, 2, 3, 4]
        assert answers[0]["quality"] == 60 and answers[-1]["quality"] == 85  # moving, then still
        assert [h["final"] for h in answers] == [False, False, False, True]  # the last one says so
        assert all(h["render_ms"] > 0 for h in answers)
        frames = [h["frame"] for h in seen]
        assert frames == sorted(frames) and len(set(frames)) == len(frames)
        with pytest.raises(TimeoutError):  # sharp: nothing more comes
            s.receive(timeout=1.0)


def test_a_hundred_fast_cameras_are_coalesced(client):
    with open_session(client, dataset="population", width=320, height=240, shadows=True, ao_samples=1,
                      max_accumulation=1) as s:
        for i in range(1, 101):
            assert s.send_camera(orbit_camera(i, 400)) == i  # seq numbers 1, 2, ... by default
        answered = []
        while True:
            header, _ = next_frame(s)
            answered.append(header["seq"])
            if header["seq"] == 100:
                break
        assert answered == sorted(answered)  # never an older camera after a newer one
        assert len(answered) < 100, f"{len(answered)} frames for 100 cameras: nothing was coalesced"
        coalesced = metric(parse_metrics(client.metrics()), "de_camera_messages_coalesced_total")
        assert coalesced >= 100 - len(answered)  # each unanswered camera was counted


def test_two_sessions_get_their_own_frames(client):
    sessions = [open_session(client, dataset="straight", width=w, height=h, max_accumulation=2)
                for w, h in ((80, 60), (120, 40))]
    results = {}

    def drive(i, s):
        sizes = set()
        for seq in range(1, 6):
            s.send_camera(orbit_camera(seq * 10 + i), seq)
        for header, image in s.frames(timeout=30):
            check("frame_header", header)
            sizes.add(image.size)
            if header["seq"] == 5 and header["accumulated"] == 2:
                break
        results[i] = sizes

    threads = [threading.Thread(target=drive, args=(i, s)) for i, s in enumerate(sessions)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    assert results == {0: {(80, 60)}, 1: {(120, 40)}}
    for s in sessions:
        s.close()


def test_scene_and_settings_messages_and_errors(server, client):
    with open_session(client, width=64, height=48, max_accumulation=1) as s:
        s.send_scene("nope")
        assert next_error(s)["field"] == "dataset"
        s.ws.send("{oops")
        assert "JSON" in next_error(s)["message"]
        s.send({"type": "camera", "seq": 1})
        assert next_error(s)["field"] == "camera"
        s.send_settings(width=999999)
        assert next_error(s)["field"] == "width"
        s.send_scene("straight", elements=[424242])
        assert next_error(s)["field"] == "elements"
        s.send_settings(color_by="mood")
        with pytest.raises(SessionError) as e:  # what the client's frame iterator makes of an error
            next(s.frames(timeout=30))
        assert e.value.field == "color_by" and e.value.message
        s.send_scene("straight")
        assert next_frame(s).image.size == (64, 48)
        s.send_settings(width=40, height=30)
        assert next_frame(s).image.size == (40, 30)
        s.send({"type": "close"})
        with pytest.raises(SessionClosed) as closed:
            next_message(s)
        assert closed.value.code == 1001 and closed.value.reason
    assert client.session.get(server.url + f"/api/v1/sessions/{s.id}").status_code == 404


def test_a_scene_message_may_name_a_whole_population_but_not_more_than_a_mebibyte(server, client):
    """A brush over a paper-scale population sends every id it holds: 20,000 ids (about 120 KB)
    in one scene message are taken; a message over 1 MiB ends the connection (Beast closes it
    with 1009, too big, while the client may still be sending), and the server goes on."""
    ids = [e["id"] for e in client.elements("population", limit=200)["elements"]]
    many = (ids * 100)[:20000]
    with open_session(client, dataset="straight", width=64, height=48, max_accumulation=1) as s:
        next_frame(s)
        text = json.dumps({"type": "scene", "dataset": "population", "elements": many})
        assert 100_000 < len(text) < 1 << 20
        s.send(json.loads(text))
        assert next_frame(s).header["frame"] >= 2  # the new scene's frame, no error
    s = open_session(client, dataset="straight", width=64, height=48, max_accumulation=1)
    next_frame(s)
    ended = None
    try:
        s.send({"type": "scene", "dataset": "population", "elements": list(range(200_000))})  # about 1.3 MB
        while True:
            next_message(s)
    except SessionClosed as e:
        ended = e.code
    except TimeoutError:
        ended = "still open"
    except OSError:
        ended = "reset"  # closed while the rest of the message was still on its way
    with contextlib.suppress(Exception):
        s.close()
    assert ended in (1009, "reset"), ended
    assert requests.get(server.url + "/api/v1/health").status_code == 200


def test_scene_messages_choose_the_joints_and_ends(client):
    # The straight tube seen along its axis: round joints close it, open gaps show through.
    axial = {"position": [-30, 0, 0], "target": [20, 0, 0], "up": [0, 0, 1], "fovy": 20}
    with open_session(client, width=64, height=64, max_accumulation=1) as s:
        s.send_camera(axial, seq=1)
        s.send_scene("straight", joints="round")
        closed = next_frame(s)
        s.send_scene("straight", joints="gap", ends="open")
        open_gaps = next_frame(s)
        assert closed.header["seq"] == open_gaps.header["seq"] == 1
        assert closed.image.tobytes() != open_gaps.image.tobytes()
        for fields, field in (({"joints": "bevel"}, "joints"), ({"joints": 1}, "joints"), ({"ends": False}, "ends"),
                              ({"shorten": False}, "shorten"), ({"caps": True}, "caps")):
            s.send_scene("straight", **fields)
            error = next_error(s)
            assert error["field"] == field and error["message"], error
        with pytest.raises(TimeoutError):  # a bad scene message changes nothing: no new frame
            s.receive(timeout=0.5)


def test_delete_closes_the_websocket_with_a_reason(client):
    with open_session(client, dataset="straight", width=32, height=24, max_accumulation=1) as s:
        next_frame(s)
        client.close_session(s.id)
        with pytest.raises(SessionClosed) as closed:
            next_message(s)
        assert closed.value.code == 1001 and "DELETE" in closed.value.reason
        assert list(s.frames()) == []  # the frame iterator of a closed session is empty


def test_session_cap_and_bad_session_fields(server, client):
    r = client.session.post(server.url + "/api/v1/sessions", json={"width": -3})
    assert r.status_code == 400 and r.json()["error"]["field"] == "width"
    r = client.session.post(server.url + "/api/v1/sessions", json={"dataset": "nope"})
    assert r.status_code == 404
    ids = []
    try:
        for _ in range(10):
            r = client.session.post(server.url + "/api/v1/sessions", json={})
            if r.status_code != 201:
                break
            ids.append(r.json()["id"])
        assert r.status_code == 429 and r.json()["error"]["field"] == "sessions"
        assert len(ids) <= 6
    finally:
        for i in ids:
            client.close_session(i)


def read_part(stream):
    """One part of a multipart/x-mixed-replace stream → (headers, body)."""
    buf = b""
    while b"\r\n\r\n" not in buf:
        buf += stream.read(1)
    head, _ = buf.split(b"\r\n\r\n", 1)
    lines = head.decode().split("\r\n")
    assert lines[0] == "--deframe", lines
    headers = dict(line.split(": ", 1) for line in lines[1:])
    body = stream.read(int(headers["Content-Length"]))
    assert stream.read(2) == b"\r\n"
    return headers, body


def test_mjpeg_fallback_with_camera_posts(server, client):
    links = client.create_session(dataset="straight", width=72, height=40, max_accumulation=2)
    r = requests.get(server.url + links["mjpeg_url"], headers={"Authorization": f"Bearer {server.token}"}, stream=True, timeout=30)
    assert r.status_code == 200 and r.headers["Content-Type"].startswith("multipart/x-mixed-replace; boundary=deframe")
    headers, body = read_part(r.raw)
    assert headers["Content-Type"] == "image/jpeg" and decoded(body, "JPEG").size == (72, 40)
    client.send_camera(links["id"], 42, orbit_camera(5))
    while True:
        headers, body = read_part(r.raw)
        frame = json.loads(headers["X-Frame"])
        check("frame_header", frame)
        if frame["seq"] == 42:
            break
    assert decoded(body, "JPEG").size == (72, 40)
    bad = client.session.post(server.url + links["camera_url"], json={"seq": 1, "camera": "sideways"})
    assert bad.status_code == 400 and bad.json()["error"]["field"] == "camera"
    r.close()
    client.close_session(links["id"])


def test_the_schema_accepts_what_the_server_accepts_and_rejects_the_rest():
    good = [{"type": "camera", "seq": 3, "camera": orbit_camera(1)}, {"type": "camera", "seq": 0, "camera": "fit"},
            {"type": "scene", "dataset": "helix", "elements": [1, 2]}, {"type": "settings", "width": 10, "color_by": "length"},
            {"type": "scene", "dataset": "helix", "joints": "gap", "ends": "open"}, {"type": "close"}]
    for m in good:
        check("client_message", m)
    bad = [{"type": "camera", "seq": -1, "camera": "fit"}, {"type": "camera", "seq": 1}, {"type": "scene", "dataset": ""},
           {"type": "scene", "dataset": "helix", "joints": "bevel"}, {"type": "scene", "dataset": "helix", "shorten": True},
           {"type": "settings", "width": 0}, {"type": "settings", "colour": "id"}, {"type": "dance"}]
    for m in bad:
        with pytest.raises(jsonschema.ValidationError):
            check("client_message", m)


def test_schema_rejected_messages_are_rejected_by_the_server_too(client):
    with open_session(client, width=32, height=24) as s:
        for m in ({"type": "camera", "seq": -1, "camera": "fit"}, {"type": "camera", "seq": 1}, {"type": "scene", "dataset": ""},
                  {"type": "scene", "dataset": "helix", "joints": "bevel"}, {"type": "scene", "dataset": "helix", "shorten": True},
                  {"type": "settings", "width": 0}, {"type": "settings", "colour": "id"}, {"type": "dance"}):
            s.send(m)
            next_error(s)


def test_moving_frames_at_a_smaller_scale_then_full_size_when_still(client):
    with open_session(client, dataset="straight", width=100, height=60, moving_scale=0.5, max_accumulation=3,
                      moving_budget_ms=0) as s:
        s.send_camera(orbit_camera(7), seq=1)
        headers = []
        while True:
            header, image = next_frame(s)
            assert image.size == (header["width"], header["height"])
            if header["seq"] == 1:
                headers.append(header)
                if header["width"] == 100 and header["accumulated"] == 3:
                    break
        assert (headers[0]["width"], headers[0]["height"]) == (50, 30)  # the moving answer
        assert [h["accumulated"] for h in headers[1:]] == [1, 2, 3]     # then the full image, afresh
        assert all((h["width"], h["height"]) == (100, 60) for h in headers[1:])
        s.send_settings(moving_scale=0)
        assert next_error(s)["field"] == "moving_scale"


def test_moving_frames_shrink_to_a_budget_they_cannot_meet(client):
    """A budget no frame can meet: once the session has measured a frame, moving frames come at
    the smallest scale (an eighth) and the lowest moving quality (20 below moving_quality);
    still frames stay full size."""
    with open_session(client, dataset="straight", width=100, height=60, max_accumulation=1,
                      moving_budget_ms=0.001) as s:
        header, image = next_frame(s)  # the fitted first view: nothing measured yet, full size
        assert (header["width"], header["height"], header["quality"]) == (100, 60, 60)
        s.send_camera(orbit_camera(1), seq=1)
        answers = []
        while not answers or answers[-1]["width"] != 100:
            header, image = next_frame(s)
            assert image.size == (header["width"], header["height"])
            if header["seq"] == 1:
                answers.append(header)
        assert [(h["width"], h["height"], h["quality"]) for h in answers] == [(13, 8, 40), (100, 60, 85)]
        s.send_settings(moving_budget_ms=-1)
        assert next_error(s)["field"] == "moving_budget_ms"


def test_depth_sections_hold_the_nearest_hit_of_each_block(client):
    """With depth on, each frame carries its depth section after the JPEG: a quarter of the
    frame's size, each texel the nearest hit of its 4x4 pixels (checked against /pick at every
    pixel centre of sampled blocks), 0 where none of them hits."""
    width, height = 96, 64
    with open_session(client, dataset="helix", width=width, height=height, max_accumulation=1, depth=True,
                      moving_budget_ms=0) as s:
        frame = next_frame(s)
        header, image = frame
        assert image.size == (width, height)
        depth = header["depth"]
        assert (depth["width"], depth["height"], depth["block"]) == (24, 16, 4)
        values = frame.depth
        assert len(values) == 24 * 16 and depth["near"] <= depth["far"]
        hit_texels = [k for k, v in enumerate(values) if v]
        empty_texels = [k for k, v in enumerate(values) if not v]
        assert hit_texels and empty_texels
        step = (depth["far"] - depth["near"]) / 65534
        for k in hit_texels[::max(1, len(hit_texels) // 6)] + empty_texels[::max(1, len(empty_texels) // 3)]:
            tx, ty = k % 24, k // 24
            picks = [client.pick("helix", 4 * tx + i + 0.5, 4 * ty + j + 0.5, camera=header["camera"], width=width,
                                 height=height) for j in range(4) for i in range(4)]
            hits = [p["depth"] for p in picks if p["hit"]]
            if not values[k]:
                assert not hits, f"texel {tx},{ty} says no hit"
                continue
            decoded = depth["near"] + (values[k] - 1) * step
            assert abs(decoded - min(hits)) <= step + 1e-4 * min(hits), f"texel {tx},{ty}"
        # Depth off again: the frame ends with its JPEG.
        s.send_settings(depth=False)
        header, image = next_frame(s)
        while "depth" in header:
            header, image = next_frame(s)
        assert header["jpeg_bytes"] > 0


def test_messages_route_takes_every_client_message(server, client):
    links = client.create_session(width=48, height=32, max_accumulation=1)
    post = lambda body: client.session.post(server.url + links["messages_url"], json=body)
    assert post({"type": "scene", "dataset": "straight"}).status_code == 202
    assert post({"type": "settings", "width": 40}).status_code == 202
    assert post({"type": "camera", "seq": 3, "camera": "fit"}).status_code == 202
    state = client.session.get(server.url + f"/api/v1/sessions/{links['id']}").json()
    assert state["dataset"] == "straight" and state["width"] == 40 and state["seq"] == 3
    r = post({"type": "scene", "dataset": "nope"})
    assert r.status_code == 404 and r.json()["error"]["field"] == "dataset"
    r = post({"type": "wave"})
    assert r.status_code == 400 and r.json()["error"]["field"] == "type"
    assert post({"type": "close"}).status_code == 202
    assert client.session.get(server.url + f"/api/v1/sessions/{links['id']}").status_code == 404


def test_fit_frames_report_the_fitted_camera(client):
    with open_session(client, dataset="straight", width=64, height=48, max_accumulation=1) as s:
        s.send_camera("fit", seq=1)
        while True:
            header, _ = next_frame(s)
            if header["seq"] == 1:
                break
    fitted = client.render("straight", width=64, height=48).camera
    assert header["camera"]["position"] == pytest.approx(fitted["position"], rel=1e-5)
    assert header["camera"]["target"] == pytest.approx(fitted["target"], rel=1e-5)


def test_mjpeg_repeats_the_last_frame_while_still(server, client):
    # So that a client that went away is noticed by a failed write even when nothing changes.
    links = client.create_session(dataset="straight", width=40, height=30, max_accumulation=1)
    r = requests.get(server.url + links["mjpeg_url"], headers={"Authorization": f"Bearer {server.token}"}, stream=True, timeout=30)
    first_headers, first = read_part(r.raw)
    t0 = time.monotonic()
    again_headers, again = read_part(r.raw)
    assert time.monotonic() - t0 >= 4
    assert again == first and again_headers["X-Frame"] == first_headers["X-Frame"]
    r.close()
    client.close_session(links["id"])
