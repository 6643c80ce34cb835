"""Interactive sessions: WebSocket frames, coalescing of fast cameras, accumulation when still,
two sessions at once, bad messages, the session cap, and the MJPEG fallback."""
import json
import re
import threading
import time

import jsonschema
import pytest
import requests
import websocket

from frames import check, jpeg_size, next_frame, next_message, orbit_camera


def open_ws(server, client, **fields):
    links = client.create_session(**fields)
    ws = websocket.create_connection(server.ws_url(links["id"]), timeout=30)
    kind, hello, _ = next_message(ws)
    assert kind == "text" and hello == {"type": "hello", "session": links["id"]}
    return links, ws


def test_create_session_links(server, client):
    links = client.create_session(dataset="straight", width=64, height=48)
    assert links["websocket_url"] == server.ws_url(links["id"], token="")
    assert links["mjpeg_url"] == f"/api/v1/sessions/{links['id']}/mjpeg"
    got = client.session.get(server.url + f"/api/v1/sessions/{links['id']}").json()
    assert got["id"] == links["id"] and got["connected"] is False and got["dataset"] == "straight"
    assert any(s["id"] == links["id"] for s in client.session.get(server.url + "/api/v1/sessions").json()["sessions"])
    client.close_session(links["id"])
    assert client.session.get(server.url + f"/api/v1/sessions/{links['id']}").status_code == 404


def test_frames_answer_cameras_then_sharpen_and_stop(server, client):
    links, ws = open_ws(server, client, dataset="population", width=96, height=64, max_accumulation=4, ao_samples=1)
    ws.send(json.dumps({"type": "camera", "seq": 7, "camera": orbit_camera(3, 400)}))
    seen = []
    while True:  # the fitted first view may arrive first; wait for the camera's answer
        header, jpeg = next_frame(ws)
        seen.append(header)
        if header["seq"] == 7 and header["accumulated"] == 4:
            break
    header = seen[-1]
    assert jpeg_size(jpeg) == (96, 64) and header["width"] == 96 and header["height"] == 64
    answers = [h for h in seen if h["seq"] == 7]
    assert [h["accumulated"] for h in answers] == [1, 2, 3, 4]
    assert answers[0]["quality"] == 60 and answers[-1]["quality"] == 85  # moving, then still
    assert all(h["render_ms"] > 0 for h in answers)
    frames = [h["frame"] for h in seen]
    assert frames == sorted(frames) and len(set(frames)) == len(frames)
    ws.settimeout(1.0)  # sharp: nothing more comes
    with pytest.raises(websocket.WebSocketTimeoutException):
        ws.recv()
    ws.close()
    client.close_session(links["id"])


def test_a_hundred_fast_cameras_are_coalesced(server, client):
    links, ws = open_ws(server, client, dataset="population", width=320, height=240, shadows=True, ao_samples=1,
                        max_accumulation=1)
    for seq in range(1, 101):
        ws.send(json.dumps({"type": "camera", "seq": seq, "camera": orbit_camera(seq, 400)}))
    answered = []
    while True:
        header, _ = next_frame(ws)
        answered.append(header["seq"])
        if header["seq"] == 100:
            break
    assert answered == sorted(answered)  # never an older camera after a newer one
    assert len(answered) < 100, f"{len(answered)} frames for 100 cameras: nothing was coalesced"
    coalesced = re.search(r"^de_camera_messages_coalesced_total (\S+)$", client.metrics(), re.M)
    assert coalesced and float(coalesced.group(1)) >= 100 - len(answered)  # each unanswered camera was counted
    ws.close()
    client.close_session(links["id"])


def test_two_sessions_get_their_own_frames(server, client):
    sessions = [open_ws(server, client, dataset="straight", width=w, height=h, max_accumulation=2)
                for w, h in ((80, 60), (120, 40))]
    results = {}

    def drive(i, ws):
        sizes = set()
        for seq in range(1, 6):
            ws.send(json.dumps({"type": "camera", "seq": seq, "camera": orbit_camera(seq * 10 + i)}))
        while True:
            header, jpeg = next_frame(ws)
            sizes.add(jpeg_size(jpeg))
            if header["seq"] == 5 and header["accumulated"] == 2:
                break
        results[i] = sizes

    threads = [threading.Thread(target=drive, args=(i, ws)) for i, (_, ws) in enumerate(sessions)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    assert results == {0: {(80, 60)}, 1: {(120, 40)}}
    for links, ws in sessions:
        ws.close()
        client.close_session(links["id"])


def test_scene_and_settings_messages_and_errors(server, client):
    links, ws = open_ws(server, client, width=64, height=48, max_accumulation=1)
    ws.send(json.dumps({"type": "scene", "dataset": "nope"}))
    kind, msg, _ = next_message(ws)
    assert kind == "text" and msg["type"] == "error" and msg["field"] == "dataset"
    ws.send("{oops")
    kind, msg, _ = next_message(ws)
    assert msg["type"] == "error" and "JSON" in msg["message"]
    ws.send(json.dumps({"type": "camera", "seq": 1}))
    kind, msg, _ = next_message(ws)
    assert msg["type"] == "error" and msg["field"] == "camera"
    ws.send(json.dumps({"type": "settings", "width": 999999}))
    kind, msg, _ = next_message(ws)
    assert msg["type"] == "error" and msg["field"] == "width"
    ws.send(json.dumps({"type": "scene", "dataset": "straight", "elements": [424242]}))
    kind, msg, _ = next_message(ws)
    assert msg["type"] == "error" and msg["field"] == "elements"
    ws.send(json.dumps({"type": "scene", "dataset": "straight"}))
    header, jpeg = next_frame(ws)
    assert jpeg_size(jpeg) == (64, 48)
    ws.send(json.dumps({"type": "settings", "width": 40, "height": 30}))
    header, jpeg = next_frame(ws)
    assert jpeg_size(jpeg) == (40, 30)
    ws.send(json.dumps({"type": "close"}))
    kind, code, reason = next_message(ws)
    assert kind == "close" and code == 1001 and reason
    assert client.session.get(server.url + f"/api/v1/sessions/{links['id']}").status_code == 404


def test_delete_closes_the_websocket_with_a_reason(server, client):
    links, ws = open_ws(server, client, dataset="straight", width=32, height=24, max_accumulation=1)
    next_frame(ws)
    client.close_session(links["id"])
    kind, code, reason = next_message(ws)
    assert kind == "close" and code == 1001 and "DELETE" in reason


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
    assert headers["Content-Type"] == "image/jpeg" and jpeg_size(body) == (72, 40)
    client.send_camera(links["id"], 42, orbit_camera(5))
    while True:
        headers, body = read_part(r.raw)
        frame = json.loads(headers["X-Frame"])
        if frame["seq"] == 42:
            break
    assert jpeg_size(body) == (72, 40)
    bad = client.session.post(server.url + links["camera_url"], json={"seq": 1, "camera": "sideways"})
    assert bad.status_code == 400 and bad.json()["error"]["field"] == "camera"
    r.close()
    client.close_session(links["id"])


def test_the_schema_accepts_what_the_server_accepts_and_rejects_the_rest():
    good = [{"type": "camera", "seq": 3, "camera": orbit_camera(1)}, {"type": "camera", "seq": 0, "camera": "fit"},
            {"type": "scene", "dataset": "helix", "elements": [1, 2]}, {"type": "settings", "width": 10, "color_by": "length"},
            {"type": "close"}]
    for m in good:
        check("client_message", m)
    bad = [{"type": "camera", "seq": -1, "camera": "fit"}, {"type": "camera", "seq": 1}, {"type": "scene", "dataset": ""},
           {"type": "settings", "width": 0}, {"type": "settings", "colour": "id"}, {"type": "dance"}]
    for m in bad:
        with pytest.raises(jsonschema.ValidationError):
            check("client_message", m)


def test_schema_rejected_messages_are_rejected_by_the_server_too(server, client):
    links, ws = open_ws(server, client, width=32, height=24)
    for m in ({"type": "camera", "seq": -1, "camera": "fit"}, {"type": "camera", "seq": 1}, {"type": "scene", "dataset": ""},
              {"type": "settings", "width": 0}, {"type": "settings", "colour": "id"}, {"type": "dance"}):
        ws.send(json.dumps(m))
        kind, msg, _ = next_message(ws)
        assert kind == "text" and msg["type"] == "error", m
    ws.close()
    client.close_session(links["id"])


def test_moving_frames_at_a_smaller_scale_then_full_size_when_still(server, client):
    links, ws = open_ws(server, client, dataset="straight", width=100, height=60, moving_scale=0.5, max_accumulation=3)
    ws.send(json.dumps({"type": "camera", "seq": 1, "camera": orbit_camera(7)}))
    headers = []
    while True:
        header, jpeg = next_frame(ws)
        assert jpeg_size(jpeg) == (header["width"], header["height"])
        if header["seq"] == 1:
            headers.append(header)
            if header["width"] == 100 and header["accumulated"] == 3:
                break
    assert (headers[0]["width"], headers[0]["height"]) == (50, 30)  # the moving answer
    assert [h["accumulated"] for h in headers[1:]] == [1, 2, 3]     # then the full image, afresh
    assert all((h["width"], h["height"]) == (100, 60) for h in headers[1:])
    ws.send(json.dumps({"type": "settings", "moving_scale": 0}))
    kind, msg, _ = next_message(ws)
    assert kind == "text" and msg["field"] == "moving_scale"
    ws.close()
    client.close_session(links["id"])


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


def test_fit_frames_report_the_fitted_camera(server, client):
    links, ws = open_ws(server, client, dataset="straight", width=64, height=48, max_accumulation=1)
    ws.send(json.dumps({"type": "camera", "seq": 1, "camera": "fit"}))
    while True:
        header, _ = next_frame(ws)
        if header["seq"] == 1:
            break
    fitted = client.render("straight", width=64, height=48).camera
    assert header["camera"]["position"] == pytest.approx(fitted["position"], rel=1e-5)
    assert header["camera"]["target"] == pytest.approx(fitted["target"], rel=1e-5)
    ws.close()
    client.close_session(links["id"])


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
