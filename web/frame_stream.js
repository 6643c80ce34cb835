// @ts-check
// The live view's connection (protocol/session.md): a session on the server, its frames over
// the WebSocket, and, when the WebSocket cannot connect, the MJPEG stream of the same session
// read with fetch(). Frames are decoded off the main thread (createImageBitmap). After a lost
// connection it retries with backoff; if the server restarted (the session is gone) it opens a
// new session from what the app says the view should be.
const BACKOFF_MS = [250, 500, 1000, 2000, 4000, 8000];

// header length, header JSON, JPEG (jpeg_bytes; to the end from older servers), and the depth
// section when the header has one: its values go to header.depth.values.
function parseFrame(buffer) {
  const view = new DataView(buffer);
  const n = view.getUint32(0, true);
  const header = JSON.parse(new TextDecoder().decode(new Uint8Array(buffer, 4, n)));
  const jpegBytes = header.jpeg_bytes ?? buffer.byteLength - 4 - n;
  const depth = header.depth;
  if (depth && 4 + n + jpegBytes + depth.bytes <= buffer.byteLength && depth.bytes === 2 * depth.width * depth.height) {
    const values = new Uint16Array(depth.width * depth.height);
    const at = 4 + n + jpegBytes;
    for (let i = 0; i < values.length; i++) values[i] = view.getUint16(at + 2 * i, true);
    depth.values = values;
  }
  return { header, jpeg: new Blob([new Uint8Array(buffer, 4 + n, jpegBytes)], { type: "image/jpeg" }) };
}

export class FrameStream {
  // handlers: onFrame(header, bitmap), onHeader(header) (every frame's, in order, also of the
  // frames onFrame never gets: a newer one came while they waited to be decoded), onState(text),
  // onServerError(field, message);
  // restore(): the session fields (scene, settings, camera) a new session should start with.
  constructor(api, handlers) {
    this.api = api;
    this.h = handlers;
    this.session = null;
    this.ws = null;
    this.mode = "none";        // "websocket", "mjpeg"
    this.attempt = 0;
    this.closedByUs = false;
    this.wsFailures = 0;
    this.decoding = false;
    this.pendingFrame = null;  // newest undecoded frame while one decodes
  }

  async start() {
    await this.openSession();
  }

  // A new session (at start, or after the server restarted): the WebSocket port may be new too.
  async openSession() {
    this.config = await this.api.config();
    this.session = await this.api.createSession(this.h.restore());
    this.connect();
  }

  connect() {
    if (this.wsFailures >= 2) return this.startMjpeg();
    // Behind a proxy (the server's --public-url) the WebSocket is under the page's URL, where the
    // proxy routes it; otherwise on the WebSocket port of the page's host, wss:// behind TLS (a
    // browser refuses ws:// from an https:// page).
    const host = location.hostname.includes(":") ? `[${location.hostname}]` : location.hostname;
    const scheme = location.protocol === "https:" ? "wss" : "ws";
    const base = this.config.public_url ? this.session.websocket_url
      : `${scheme}://${host}:${this.config.websocket_port}${this.session.websocket_path}`;
    const url = base + (this.api.token ? `?token=${encodeURIComponent(this.api.token)}` : "");
    this.h.onState("connecting");
    let opened = false;
    const ws = new WebSocket(url);
    ws.binaryType = "arraybuffer";
    this.ws = ws;
    ws.onopen = () => {
      opened = true;
      this.mode = "websocket";
      this.attempt = 0;
      this.wsFailures = 0;
      this.h.onState("live (WebSocket)");
    };
    ws.onmessage = (ev) => {
      if (typeof ev.data === "string") {
        const msg = JSON.parse(ev.data);
        if (msg.type === "error") this.h.onServerError(msg.field, msg.message);
        return;
      }
      this.show(parseFrame(ev.data));
    };
    ws.onclose = (ev) => {
      if (this.ws !== ws || this.closedByUs) return;
      this.ws = null;
      if (!opened) this.wsFailures++;
      this.retry(ev.reason || (opened ? "connection lost" : "cannot open the WebSocket"));
    };
  }

  // Keeps only the newest frame while one is being decoded, so a slow client never falls behind.
  show(frame) {
    if (this.h.onHeader) this.h.onHeader(frame.header);
    if (this.decoding) {
      this.pendingFrame = frame;
      return;
    }
    this.decoding = true;
    createImageBitmap(frame.jpeg).then((bitmap) => {
      this.h.onFrame(frame.header, bitmap);
    }).catch(() => {}).finally(() => {
      this.decoding = false;
      const next = this.pendingFrame;
      this.pendingFrame = null;
      if (next) this.show(next);
    });
  }

  retry(reason) {
    const wait = BACKOFF_MS[Math.min(this.attempt, BACKOFF_MS.length - 1)];
    this.attempt++;
    this.h.onState(`${reason}; retrying in ${(wait / 1000).toFixed(1)} s`);
    clearTimeout(this.timer);
    this.timer = setTimeout(() => this.reconnect(), wait);
  }

  async reconnect() {
    try {
      // The session may still be there (a network hiccup) or gone (the server restarted).
      const res = await fetch(`api/v1/sessions/${this.session.id}`, { headers: this.api.headers() });
      if (res.status === 404) await this.openSession();
      else if (res.ok) this.mode === "mjpeg" ? this.startMjpeg() : this.connect();
      else throw new Error(`${res.status}`);
    } catch {
      this.retry("server unreachable");
    }
  }

  // The fallback: the session's MJPEG stream, parsed part by part.
  async startMjpeg() {
    this.mode = "mjpeg";
    this.h.onState("connecting (MJPEG)");
    const abort = new AbortController();
    this.mjpegAbort = abort;
    try {
      // Relative to the page (the server's mjpeg_url is a path from the root, which a proxy's
      // path prefix would break).
      const res = await fetch(`api/v1/sessions/${this.session.id}/mjpeg`, { headers: this.api.headers(), signal: abort.signal });
      if (!res.ok) throw new Error(`${res.status}`);
      this.attempt = 0;
      this.h.onState("live (MJPEG fallback)");
      const reader = res.body.getReader();
      let buf = new Uint8Array(0);
      const append = (chunk) => {
        const b = new Uint8Array(buf.length + chunk.length);
        b.set(buf);
        b.set(chunk, buf.length);
        buf = b;
      };
      for (;;) {
        const { value, done } = await reader.read();
        if (done) break;
        append(value);
        for (;;) {  // every complete part in the buffer
          const text = new TextDecoder("latin1").decode(buf.subarray(0, Math.min(buf.length, 4096)));
          const end = text.indexOf("\r\n\r\n");
          if (end < 0) break;
          const headers = Object.fromEntries(text.slice(0, end).split("\r\n").slice(1).map((l) => {
            const i = l.indexOf(": ");
            return [l.slice(0, i).toLowerCase(), l.slice(i + 2)];
          }));
          const length = Number(headers["content-length"]);
          if (buf.length < end + 4 + length + 2) break;
          const jpeg = new Blob([buf.slice(end + 4, end + 4 + length)], { type: "image/jpeg" });
          buf = buf.slice(end + 4 + length + 2);
          this.show({ header: JSON.parse(headers["x-frame"]), jpeg });
        }
      }
      if (!this.closedByUs) this.retry("stream ended");
    } catch (e) {
      if (!this.closedByUs && e.name !== "AbortError") this.retry("MJPEG stream failed");
    }
  }

  send(message) {
    if (this.mode === "websocket" && this.ws && this.ws.readyState === WebSocket.OPEN) {
      this.ws.send(JSON.stringify(message));
    } else if (this.mode === "mjpeg" && this.session) {
      this.api.message(this.session.id, message).catch((e) => this.h.onServerError(e.field, e.message));
    }
  }
}
