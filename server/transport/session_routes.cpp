// Interactive sessions over REST: create, list, describe, close, send camera and other
// messages, and the MJPEG stream for a client that can reach only this port.
#include "server/transport/api_routes.h"

#include <functional>
#include <regex>

#include "server/transport/mjpeg_stream.h"

namespace de {

namespace {

using httplib::Request;
using httplib::Response;
using json = nlohmann::json;

// The host a client reached us by (for the WebSocket URL it is told), from its Host header
// when that is a plain host name or address, else the address we listen on: the header is the
// client's to write, and a URL built from it must not carry anything else.
std::string host_of(const Request& req, const std::string& fallback) {
  const std::string host = req.get_header_value("Host");
  static const std::regex kHost(R"(^([A-Za-z0-9.-]{1,253}|\[[0-9A-Fa-f:.]{2,45}\])(:[0-9]{1,5})?$)");
  std::smatch m;
  return std::regex_match(host, m, kHost) ? m[1].str() : fallback;
}

json session_links(ApiContext& api, const Request& req, const std::string& id) {
  const HttpOptions& o = api.options;
  return session_links_json(id, host_of(req, o.host), api.ws.port(),
                            o.public_websocket_url.empty() ? o.public_url : o.public_websocket_url);
}

NotFound no_session(const std::string& id) { return NotFound("id", "no session with id " + id); }

std::shared_ptr<Session> session_of(ApiContext& api, const Request& req) {
  auto s = api.sessions.find(req.matches[1]);
  if (!s) throw no_session(req.matches[1]);
  return s;
}

void create_session(ApiContext& api, const Request& req, Response& res) {
  std::optional<SceneRequest> scene;
  CameraChoice camera;
  SessionSettings settings;
  const json body = req.body.empty() ? json::object() : parse_json_body(req.body);
  JsonFields f(body, "");
  parse_session_fields(f, scene, camera, settings);
  f.finish();
  std::shared_ptr<Session> s;
  try {
    s = api.sessions.create(scene, camera, settings);
  } catch (const Busy& e) {  // how to make room is the REST API's to say
    throw Busy(e.field(), e.message() + "; close one (DELETE /api/v1/sessions/{id}) first");
  }
  send_json(res, session_links(api, req, s->id()), 201);
}

void list_sessions(ApiContext& api, const Request&, Response& res) {
  std::vector<SessionDescription> out;
  for (const auto& s : api.sessions.list()) out.push_back(s->describe());
  send_json(res, session_list_json(out));
}

void get_session(ApiContext& api, const Request& req, Response& res) {
  const SessionDescription d = session_of(api, req)->describe();
  json j = session_json(d);
  j.update(session_links(api, req, d.id));
  send_json(res, j);
}

void delete_session(ApiContext& api, const Request& req, Response& res) {
  if (!api.sessions.close(req.matches[1], "closed by DELETE")) throw no_session(req.matches[1]);
  res.status = 204;
}

void session_message(ApiContext& api, const Request& req, Response& res, bool camera_only) {
  const auto s = session_of(api, req);
  json body = parse_json_body(req.body);
  if (camera_only) {
    if (!body.is_object()) throw RequestError("", "expected a JSON object");
    if (body.contains("type") && body["type"] != "camera") throw RequestError("type", "this route takes camera messages");
    body["type"] = "camera";
  }
  const ClientMessage m = parse_client_message(body.dump(), s->settings());
  s->handle(m);
  if (m.kind == ClientMessage::Kind::close) api.sessions.close(s->id(), "closed by the client");
  send_json(res, accepted_json(), 202);
}

void session_camera(ApiContext& api, const Request& req, Response& res) { session_message(api, req, res, true); }

void session_messages(ApiContext& api, const Request& req, Response& res) { session_message(api, req, res, false); }

void session_mjpeg(ApiContext& api, const Request& req, Response& res) {
  const auto session = session_of(api, req);
  // A stream holds its worker thread as long as it runs: some must stay for everything else.
  const int most = api.options.max_mjpeg_streams;
  if (api.mjpeg_streams.fetch_add(1) >= most) {
    --api.mjpeg_streams;
    throw Busy("", "this server already sends its maximum of " + std::to_string(most) +
                       " MJPEG streams; use the WebSocket (websocket_url)");
  }
  auto sink = std::make_shared<MjpegSink>();
  session->attach(sink);
  res.set_header("Cache-Control", "no-store");
  auto writer = std::make_shared<MjpegWriter>(sink);
  res.set_chunked_content_provider(
      std::string("multipart/x-mixed-replace; boundary=") + kMjpegBoundary,
      [writer](std::size_t, httplib::DataSink& out) {
        switch (writer->next([&out](const char* data, std::size_t size) { return out.write(data, size); })) {
          case MjpegWriter::Step::going_on: return true;
          case MjpegWriter::Step::ended: out.done(); return true;
          case MjpegWriter::Step::failed: return false;  // ends the stream
        }
        return false;
      },
      [&api, sink, session](bool) {
        session->detach(sink.get());
        --api.mjpeg_streams;
      });
}

}  // namespace

std::vector<ApiRoute> session_routes() {
  return {
      {{"POST", "/api/v1/sessions", false}, create_session},
      {{"GET", "/api/v1/sessions", false}, list_sessions},
      {{"GET", "/api/v1/sessions/{id}", false}, get_session},
      {{"DELETE", "/api/v1/sessions/{id}", false}, delete_session},
      {{"POST", "/api/v1/sessions/{id}/camera", false}, session_camera},
      {{"POST", "/api/v1/sessions/{id}/messages", false}, session_messages},
      {{"GET", "/api/v1/sessions/{id}/mjpeg", false}, session_mjpeg},
  };
}

}  // namespace de
