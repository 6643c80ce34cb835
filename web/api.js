// @ts-check
// The REST API (protocol/openapi.yaml) from the page: every call carries the token, and an
// error answer becomes an ApiError with the field the server named. Paths are relative to the
// page, so that it works under any path prefix a proxy puts it (Open OnDemand, JupyterHub).
export class ApiError extends Error {
  constructor(status, field, message) {
    super(message);
    this.status = status;
    this.field = field;
  }
}

export class Api {
  constructor(token) {
    this.token = token;
  }

  headers(extra = {}) {
    return this.token ? { Authorization: `Bearer ${this.token}`, ...extra } : extra;
  }

  async call(method, path, body) {
    let res;
    try {
      res = await fetch(path, {
        method,
        headers: this.headers(body === undefined ? {} : { "Content-Type": "application/json" }),
        body: body === undefined ? undefined : JSON.stringify(body),
      });
    } catch (e) {
      throw new ApiError(0, "", `the server cannot be reached (${e.message})`);
    }
    if (!res.ok) {
      let field = "", message = `${res.status} ${res.statusText}`;
      try {
        const err = (await res.json()).error;
        field = err.field;
        message = err.message;
      } catch { /* not JSON: keep the status line */ }
      throw new ApiError(res.status, field, message);
    }
    return res;
  }

  async json(method, path, body) {
    return (await this.call(method, path, body)).json();
  }

  config() { return this.json("GET", "api/v1/config"); }
  datasets() { return this.json("GET", "api/v1/datasets").then((r) => r.datasets); }
  elements(name, query) {
    const q = new URLSearchParams(query).toString();
    return this.json("GET", `api/v1/datasets/${encodeURIComponent(name)}/elements?${q}`);
  }
  dataset(name) { return this.json("GET", `api/v1/datasets/${encodeURIComponent(name)}`); }
  element(name, id) { return this.json("GET", `api/v1/datasets/${encodeURIComponent(name)}/elements/${id}`); }
  elementStatistics(name, query = {}) {
    const q = new URLSearchParams(query).toString();
    return this.json("GET", `api/v1/datasets/${encodeURIComponent(name)}/element-statistics?${q}`);
  }
  createSession(fields) { return this.json("POST", "api/v1/sessions", fields); }
  message(sessionId, message) { return this.call("POST", `api/v1/sessions/${sessionId}/messages`, message); }
  pick(fields) { return this.json("POST", "api/v1/pick", fields); }
  async renderPng(fields) {
    const res = await this.call("POST", "api/v1/render", { ...fields, format: "png" });
    return res.blob();
  }
}
