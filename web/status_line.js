// @ts-check
// The status line under the view and the error banner above it. It also keeps the send times
// of camera messages, since only the latency readout needs them.
import { $ } from "./dom.js";

export function createStatusLine() {
  let connection = "starting";
  let keepUntil = 0;  // performance.now() until which the message shown stays
  let frames = [];             // arrival times of recent frames (fps)
  let lastHeader = null;
  const sentAt = new Map();    // seq → time sent

  function update() {
    const now = performance.now();
    frames = frames.filter((t) => now - t < 2000);
    const h = lastHeader;
    const parts = [connection, `${(frames.length / 2).toFixed(1)} fps`];
    if (h) {
      parts.push(`latency ${h.latency === undefined ? "–" : h.latency.toFixed(0) + " ms"}`,
        `render ${h.render_ms.toFixed(1)} ms`, `encode ${h.encode_ms.toFixed(1)} ms`,
        `${h.width}×${h.height}`, `accumulated ${h.accumulated}`, `q${h.quality}`);
    }
    $("status").textContent = parts.join(" · ");
  }
  setInterval(update, 500);

  return {
    // A message, or "" to clear it. Frames clear what went wrong before them (a lost
    // connection), but not a message about what the user just asked for, for a few seconds.
    showError(message) {
      const e = $("error");
      if (!message && performance.now() < keepUntil) return;
      keepUntil = message ? performance.now() + 5000 : 0;
      e.textContent = message;
      e.hidden = !message;
    },

    setConnection(text) {
      connection = text;
      update();
    },

    cameraSent(seq) {
      sentAt.set(seq, performance.now());
      if (sentAt.size > 500) sentAt.delete(sentAt.keys().next().value);  // none answered for long
    },

    // Latency of the first frame that answers a camera; sharper frames of it keep that figure.
    frameArrived(header) {
      const sent = sentAt.get(header.seq);
      for (const seq of sentAt.keys()) if (seq <= header.seq) sentAt.delete(seq);  // answered or coalesced
      const previous = lastHeader;
      header.latency = sent !== undefined ? performance.now() - sent
        : previous && previous.seq === header.seq ? previous.latency : undefined;
      lastHeader = header;
      frames.push(performance.now());
    },
  };
}
