// de-server: holds the .dee data sets of a folder and renders them on request, for browsers
// (WebSocket sessions, MJPEG fallback, the web page) and scripts (REST, batch jobs).
//
//   de-server --data DIR [--listen 127.0.0.1:8080] [--ws-port 8081] [--token T | --token-file F | --no-auth]
//             [--threads N] [--cache-mb 1024] [--jobs-dir DIR] [--web DIR] [--vendor DIR] [limits...]
//   de-server --list-routes
//
// It prints the page's URL with its access token, serves until SIGTERM or SIGINT, then stops
// the jobs, closes the sessions' sockets with a reason, and exits 0.
#include <malloc.h>
#include <signal.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <regex>
#include <thread>

#include "core/tools/cli_main.h"
#include "server/domain/job_manager.h"
#include "server/domain/random_id.h"
#include "server/domain/server_render_service.h"
#include "server/domain/session_manager.h"
#include "server/transport/http_api.h"
#include "server/transport/websocket_server.h"

namespace {

using namespace de;

struct Options {
  std::string data, listen = "127.0.0.1:8080", token, token_file, jobs_dir, web = "web", vendor, public_url, public_websocket_url;
  std::vector<std::string> origins;
  int ws_port = 8081, threads = 0;
  double cache_mb = 1024;
  bool no_auth = false, list_routes = false;
  ServerLimits limits;
  ConnectionLimits connections;
  int max_mjpeg_streams = 16;
  double max_work_rays = double(ServerLimits{}.max_work_rays);  // a double: "1e9" on the command line
};

void split_listen(const std::string& s, std::string& host, int& port) {
  const auto colon = s.rfind(':');
  if (colon == std::string::npos) throw CLI::ValidationError("--listen: expected HOST:PORT, got '" + s + "'");
  host = s.substr(0, colon);
  try {
    std::size_t used = 0;
    port = std::stoi(s.substr(colon + 1), &used);
    if (used != s.size() - colon - 1 || port < 0 || port > 65535) throw std::invalid_argument("port");
  } catch (const std::exception&) {
    throw CLI::ValidationError("--listen: '" + s.substr(colon + 1) + "' is not a port number");
  }
}

int serve(const Options& o) {
  // Signals are taken by sigwait() below, so every thread (TBB's too) must have them blocked.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  signal(SIGPIPE, SIG_IGN);  // a client that goes away is a failed write, not a dead server

  std::string host;
  int port = 0;
  split_listen(o.listen, host, port);
  AccessPolicy access(!o.no_auth, o.no_auth ? "" : (o.token.empty() ? random_hex_id() : o.token));
  for (const std::string& origin : o.origins) access.allow_origin(origin);

  DatasetCatalog catalog(o.data);
  EmbreeDevice device;
  SceneCache scenes(device, TubeletSettings{}, std::uint64_t(o.cache_mb * 1024 * 1024));
  RenderScheduler scheduler(o.threads, steady_clock());
  Metrics metrics;
  ServerContext ctx{catalog, scenes, scheduler, metrics, o.limits};
  ServerRenderService renders(ctx);
  const Clock& clock = steady_clock();
  SessionManager sessions(renders, metrics, clock, o.limits);
  const std::filesystem::path jobs_dir =
      o.jobs_dir.empty() ? std::filesystem::temp_directory_path() / ("de-server-jobs-" + std::to_string(getpid()))
                         : std::filesystem::path(o.jobs_dir);
  JobManager jobs(renders, o.limits, jobs_dir);

  WebSocketServer::Options wso;
  wso.host = host;
  wso.port = o.ws_port;
  // The same bounds as HTTP: connections an address holds, time to send the (upgrade) request.
  wso.max_connections_per_address = std::size_t(o.connections.per_address);
  wso.handshake_timeout = std::chrono::seconds(o.connections.request_seconds);
  // Room for a frame of the largest image even uncompressed (a JPEG is smaller).
  wso.max_queued_bytes = std::max(wso.max_queued_bytes, std::size_t(3 * 2 * o.limits.max_pixels));
  WebSocketServer ws(wso, sessions, access);
  ws.start();

  HttpOptions ho{host, port, o.web, o.vendor, o.connections, o.max_mjpeg_streams, o.public_url, o.public_websocket_url};
  HttpApi http(ho, access, ctx, sessions, jobs, ws);
  const int http_port = http.bind();
  // The page's own origins may open WebSockets; so may the WebSocket port's own origin, which
  // non-browser clients (websocket-client) send by default and no page can have.
  for (const std::string& h : {host, std::string("127.0.0.1"), std::string("localhost")})
    for (const int p : {http_port, ws.port()}) access.allow_origin("http://" + h + ":" + std::to_string(p));

  using Type = Metrics::ReadingType;
  metrics.add_reading({Type::gauge, "de_sessions", "Open interactive sessions.", [&] { return double(sessions.count()); }});
  metrics.add_reading(
      {Type::gauge, "de_websocket_connections", "Open WebSocket connections.", [&] { return double(ws.connections()); }});
  metrics.add_reading(
      {Type::gauge, "de_scene_cache_bytes", "Estimated bytes of cached scenes.", [&] { return double(scenes.bytes()); }});
  metrics.add_reading({Type::gauge, "de_scene_cache_scenes", "Cached scenes.", [&] { return double(scenes.size()); }});
  metrics.add_reading({Type::counter, "de_scene_builds", "Scenes built since start.", [&] { return double(scenes.builds()); }});
  metrics.add_reading(
      {Type::counter, "de_scene_evictions", "Scenes evicted since start.", [&] { return double(scenes.evictions()); }});
  metrics.add_reading({Type::gauge, "de_render_queue_interactive", "Queued interactive frames.",
                       [&] { return double(scheduler.queued(Priority::interactive)); }});
  metrics.add_reading(
      {Type::gauge, "de_render_queue_batch", "Queued batch frames.", [&] { return double(scheduler.queued(Priority::batch)); }});

  std::cout << "de-server: " << catalog.list().size() << " data set(s) in " << o.data << ", " << scheduler.threads()
            << " render thread(s)\n"
            << "de-server: http://" << host << ":" << http_port << "/" << (access.required() ? "?token=" + access.token() : "")
            << " (WebSocket port " << ws.port() << ")\n"
            << std::flush;

  std::thread http_thread([&] { http.listen(); });
  // The main thread waits for the stop signal, closing idle sessions once a minute.
  int sig = 0;
  for (;;) {
    timespec wait{60, 0};
    siginfo_t info;
    sig = sigtimedwait(&stop_signals, &info, &wait);
    if (sig > 0) break;
    sessions.expire_idle();
  }
  std::cout << "de-server: " << (sig == SIGTERM ? "SIGTERM" : "SIGINT") << ", shutting down\n" << std::flush;
  // Whatever is rendering stops within a tile, and nothing queued starts: REST calls waiting for
  // a render are answered 503, jobs are left interrupted.
  jobs.stop();
  scheduler.stop();
  sessions.close_all("server shutting down");
  ws.stop("server shutting down");
  http.stop();
  http_thread.join();
  std::cout << "de-server: stopped\n";
  return 0;
}

// The token of --token-file: the file's first line, without the line end (a token on the
// command line is seen by everyone who can run ps).
constexpr int kMallocArenas = 2;

// Only a regular file of at most kMaxTokenFileBytes is read: /dev/zero would be read without
// end, and a FIFO would block the start until someone writes to it.
constexpr std::uintmax_t kMaxTokenFileBytes = 4096;
std::string read_token_file(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) throw CLI::ValidationError("--token-file", "cannot read " + path);
  if (!std::filesystem::is_regular_file(status)) throw CLI::ValidationError("--token-file", path + " is not a regular file");
  if (std::filesystem::file_size(path, ec) > kMaxTokenFileBytes || ec)
    throw CLI::ValidationError("--token-file", path + " is larger than 4096 bytes: not a token file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CLI::ValidationError("--token-file", "cannot read " + path);
  std::string text;
  std::getline(in, text);
  while (!text.empty() && (text.back() == '\r' || text.back() == ' ' || text.back() == '\t')) text.pop_back();
  if (text.empty()) throw CLI::ValidationError("--token-file", path + " holds no token on its first line");
  return text;
}

// Where a proxy serves the page or the WebSocket port: an http:// or https:// URL of a host, a
// port from 1 to 65535 and a path without "." or ".." segments (which a proxy would resolve to
// somewhere else than the page's URLs say). Returns "" or what is wrong.
std::string check_public_url(const std::string& value) {
  static const std::regex url(R"(https?://[A-Za-z0-9.\-]+(:([0-9]{1,5}))?(/[A-Za-z0-9._~\-/]*)?)");
  std::smatch m;
  if (value.size() > 2048 || !std::regex_match(value, m, url)) return "an http:// or https:// URL of a host, port and path";
  if (m[2].matched && !(std::stoi(m[2].str()) >= 1 && std::stoi(m[2].str()) <= 65535))
    return "port " + m[2].str() + " is outside 1 to 65535";
  const std::string path = m[3].str() + "/";
  if (path.find("/./") != std::string::npos || path.find("/../") != std::string::npos)
    return "the path may not hold '.' or '..' segments";
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  // glibc gives each thread that allocates its own arena (up to 8 a core), and scenes built on
  // the 64 HTTP threads left their freed memory scattered over them: 261 renders of different
  // 5,000-element selections with --cache-mb 64 grew the process to 1.5 GB. Two arenas keep
  // it near the cache's bound (tests/api/test_resource_limits.py).
  ::mallopt(M_ARENA_MAX, kMallocArenas);
  Options o;
  CLI::App app{"Render server for dissipation-element approximations (.dee)", "de-server"};
  app.add_option("--data", o.data, "folder of .dee files (each is a data set)");
  app.add_option("--listen", o.listen, "HOST:PORT of the REST API and page (port 0: any free one)");
  app.add_option("--ws-port", o.ws_port, "WebSocket port (0: any free one)")->check(CLI::Range(0, 65535));
  app.add_option("--token", o.token, "access token (default: a random one, printed)");
  app.add_option("--token-file", o.token_file, "read the access token from this file's first line");
  app.add_flag("--no-auth", o.no_auth, "serve without an access token");
  app.add_option("--threads", o.threads, "render threads (0: all cores)")->check(CLI::Range(0, 1024));
  app.add_option("--cache-mb", o.cache_mb, "memory bound of the scene cache")->check(CLI::Range(1.0, 1e7));
  app.add_option("--jobs-dir", o.jobs_dir, "where batch jobs write their frames (default: a new temporary folder)");
  app.add_option("--web", o.web, "folder of the web page");
  app.add_option("--vendor", o.vendor,
                 "folder of the page's third-party modules, served at /vendor/ (deploy/setup.sh fills BUILD/web-vendor)");
  app.add_option("--allow-origin", o.origins, "a further page origin allowed to open WebSockets");
  app.add_option("--public-url", o.public_url,
                 "where a proxy serves the page (https://host/prefix/): the WebSocket is reached through it, "
                 "and its origin may open WebSockets");
  app.add_option("--public-websocket-url", o.public_websocket_url,
                 "where the proxy serves the WebSocket port, when not under --public-url (Open OnDemand routes by "
                 "port: https://host/rnode/NODE/WSPORT/)");
  app.add_option("--max-pixels", o.limits.max_pixels, "largest image, width x height")->check(CLI::Range(1, 1 << 28));
  app.add_option("--max-sessions", o.limits.max_sessions, "most open sessions")->check(CLI::Range(1, 100000));
  app.add_option("--max-body-bytes", o.limits.max_body_bytes, "largest request body")->check(CLI::Range(1024, 1 << 30));
  app.add_option("--max-job-frames", o.limits.max_job_frames, "most frames a job")->check(CLI::Range(1, kMaxJobFrames));
  app.add_option("--max-jobs", o.limits.max_jobs, "most jobs kept")->check(CLI::Range(1, 100000));
  app.add_option("--idle-seconds", o.limits.idle_session_seconds, "close sessions without a client after this long")
      ->check(CLI::Range(1, 86400 * 30));
  app.add_option("--max-work-rays", o.max_work_rays,
                 "most rays one image may trace: pixels x (1 + shadow + AO rays) x accumulated frames")
      ->check(CLI::Range(1e3, 1e15));
  app.add_option("--max-connections-per-address", o.connections.per_address,
                 "open connections one client address may hold (HTTP and WebSocket each)")
      ->check(CLI::Range(1, 10000));
  app.add_option("--request-seconds", o.connections.request_seconds,
                 "time a client has to send one whole HTTP request (or WebSocket upgrade)")
      ->check(CLI::Range(1, 3600));
  app.add_option("--max-mjpeg-streams", o.max_mjpeg_streams, "most MJPEG streams at once (each holds one of 64 HTTP threads)")
      ->check(CLI::Range(0, 48));
  app.add_flag("--list-routes", o.list_routes, "print the REST routes and exit");
  return run_cli(app, argc, argv, "de-server --data DIR [options]", [&] {
    if (o.list_routes) {
      for (const RouteInfo& r : HttpApi::routes()) std::cout << r.method << " " << r.path << "\n";
      return 0;
    }
    if (o.data.empty()) throw CLI::ValidationError("--data DIR is required");
    o.limits.max_work_rays = std::uint64_t(o.max_work_rays);
    if (int(o.no_auth) + int(!o.token.empty()) + int(!o.token_file.empty()) > 1)
      throw CLI::ValidationError("give one of --token, --token-file and --no-auth");
    if (!o.token_file.empty()) o.token = read_token_file(o.token_file);
    for (const auto& [name, value] :
         {std::pair{"--public-url", &o.public_url}, std::pair{"--public-websocket-url", &o.public_websocket_url}})
      if (!value->empty())
        if (const std::string bad = check_public_url(*value); !bad.empty()) throw CLI::ValidationError(name, bad);
    if (!o.public_websocket_url.empty() && o.public_url.empty())
      throw CLI::ValidationError("--public-websocket-url", "needs --public-url (where the page is)");
    if (!o.public_url.empty()) {
      // The page's origin there may open WebSockets.
      const std::size_t path = o.public_url.find('/', o.public_url.find("://") + 3);
      o.origins.push_back(o.public_url.substr(0, path));
    }
    // The token goes into URLs and a cookie as it is.
    if (!o.token.empty() && (o.token.size() > 256 || !std::all_of(o.token.begin(), o.token.end(), [](unsigned char c) {
                               return std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~';
                             })))
      throw CLI::ValidationError(std::string(o.token_file.empty() ? "--token" : "--token-file") +
                                 ": up to 256 letters, digits, '-', '_', '.' or '~'");
    return serve(o);
  });
}
