#include "server/transport/websocket_server.h"

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <deque>
#include <iostream>
#include <regex>

#include "protocol/cpp/responses.h"
#include "server/transport/error_answer.h"
#include "server/transport/url_values.h"

namespace de {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {

// Largest client message accepted: camera and settings messages are a few hundred bytes, a scene
// message may name every element of a brushed population (20,000 ids, about 120 KB).
constexpr std::size_t kMaxClientMessage = 1024 * 1024;

// Pause after a failed accept (mostly: out of descriptors). The connection stays in the backlog,
// so accepting again at once would fail again at once, spinning the I/O thread.
constexpr auto kAcceptRetry = std::chrono::milliseconds(100);

class Connection;

// An open connection and the remote address that the per-address cap counts.
struct TrackedConnection {
  net::ip::address address;
  std::weak_ptr<Connection> connection;
};

}  // namespace

struct WebSocketServer::Impl {
  Options options;
  SessionManager& sessions;
  const AccessPolicy& access;
  net::io_context ioc{1};
  tcp::acceptor acceptor{ioc};
  net::steady_timer accept_retry{ioc};
  std::thread thread;
  std::atomic<bool> stopping{false};
  // Guards `connections`: a connection ends on whichever thread drops its last reference.
  mutable std::mutex lock;
  std::vector<TrackedConnection> connections;

  Impl(Options o, SessionManager& s, const AccessPolicy& a) : options(std::move(o)), sessions(s), access(a) {}
  void accept();
  // Starts a connection on `socket`, or refuses it when it would exceed a cap.
  void admit(tcp::socket socket);
};

namespace {

struct Outgoing {
  bool binary;
  std::shared_ptr<const std::string> bytes;
  std::function<void()> done;
  bool close;
};

// A connection's outgoing messages and what they add up to. The front one is being written while
// writing(); it counts against the limits until its write completes, since its bytes are held
// until then.
class OutgoingQueue {
 public:
  void push(Outgoing o) {
    bytes_ += size_of(o);
    items_.push_back(std::move(o));
  }
  Outgoing& start_writing() {
    writing_ = true;
    return items_.front();
  }
  Outgoing finish_writing() {
    writing_ = false;
    Outgoing o = std::move(items_.front());
    items_.pop_front();
    bytes_ -= size_of(o);
    return o;
  }
  // Drops every message not being written, calling each frame's done so that its session goes on.
  void drop_waiting() {
    const auto first = writing_ ? std::next(items_.begin()) : items_.begin();
    for (auto it = first; it != items_.end(); ++it) {
      bytes_ -= size_of(*it);
      if (it->done) it->done();
    }
    items_.erase(first, items_.end());
  }
  bool writing() const { return writing_; }
  bool empty() const { return items_.empty(); }
  std::size_t messages() const { return items_.size(); }
  std::size_t bytes() const { return bytes_; }

 private:
  static std::size_t size_of(const Outgoing& o) { return o.bytes ? o.bytes->size() : 0; }
  std::deque<Outgoing> items_;
  std::size_t bytes_ = 0;
  bool writing_ = false;
};

// A connection over a cap gets a 503 written without waiting (it fits the empty send buffer of a
// new socket; if not, the client just sees the close) and is closed at once, so that a flood of
// connections ties up no descriptors. Whatever the client has sent already is read first: closing
// a socket with unread data sends a reset, which can discard the answer before it is read.
void refuse_at_once(tcp::socket socket, const std::string& message) {
  http::response<http::string_body> res(http::status::service_unavailable, 11);
  res.set(http::field::content_type, "application/json");
  res.body() = error_body("", message);
  res.prepare_payload();
  res.keep_alive(false);
  beast::error_code ec;
  socket.non_blocking(true, ec);
  http::write(socket, res, ec);
  char discard[4096];
  for (int i = 0; i < 16 && !ec; ++i) socket.read_some(net::buffer(discard), ec);  // until would_block
  socket.close(ec);
}

class Connection : public FrameSink, public std::enable_shared_from_this<Connection> {
 public:
  Connection(tcp::socket socket, WebSocketServer::Impl& server)
      : ws_(std::move(socket)), server_(server), close_timer_(ws_.get_executor()) {}

  void run() {
    // The upgrade request is read by hand so that it can be refused with a proper HTTP answer.
    // It must arrive in time, or a client that sends nothing (or a byte now and then) would hold
    // the connection forever; the expiry also bounds the writing of a refusal.
    ws_.next_layer().expires_after(server_.options.handshake_timeout);
    http::async_read(ws_.next_layer(), buffer_, request_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (!ec) self->on_request();
    });
  }

  // FrameSink: called from the render thread; all socket work happens on the connection's executor.
  void send_frame(const SessionFrame& frame, std::function<void()> done) override {
    auto bytes = std::make_shared<const std::string>(pack_frame(frame.header, *frame.jpeg, frame.depth.get()));
    net::post(ws_.get_executor(), [self = shared_from_this(), bytes, done = std::move(done)]() mutable {
      self->enqueue({true, bytes, std::move(done), false});
    });
  }
  void send_text(const std::string& json) override {
    auto bytes = std::make_shared<const std::string>(json);
    net::post(ws_.get_executor(), [self = shared_from_this(), bytes] { self->enqueue({false, bytes, {}, false}); });
  }
  // What is queued goes out first, then the close frame.
  void close(const std::string& reason) override {
    net::post(ws_.get_executor(), [self = shared_from_this(), reason] { self->begin_close(reason, false); });
  }

 private:
  void refuse(http::status status, const std::string& field, const std::string& message) {
    auto res = std::make_shared<http::response<http::string_body>>(status, request_.version());
    res->set(http::field::content_type, "application/json");
    res->body() = error_body(field, message);
    res->prepare_payload();
    res->keep_alive(false);
    http::async_write(ws_.next_layer(), *res, [self = shared_from_this(), res](beast::error_code, std::size_t) {
      beast::error_code ignored;
      self->ws_.next_layer().socket().shutdown(tcp::socket::shutdown_send, ignored);
    });
  }

  void on_request() {
    const std::string target(request_.target());
    static const std::regex kPath(R"(^/api/v1/sessions/([0-9a-f]{32})/ws(\?.*)?$)");
    std::smatch m;
    if (!websocket::is_upgrade(request_)) return refuse(http::status::bad_request, "", "expected a WebSocket upgrade");
    const Credentials credentials{std::string(request_[http::field::authorization]), query_parameter(target, "token"), ""};
    const std::string origin(request_[http::field::origin]);
    switch (server_.access.check(credentials, origin)) {
      case AccessPolicy::Verdict::allowed: break;
      case AccessPolicy::Verdict::wrong_token:
        return refuse(http::status::unauthorized, "token", "missing or wrong access token");
      case AccessPolicy::Verdict::foreign_origin:
        return refuse(http::status::forbidden, "Origin", "pages from '" + origin + "' may not open sessions here");
    }
    if (!std::regex_match(target, m, kPath))
      return refuse(http::status::not_found, "", "the WebSocket path is /api/v1/sessions/{id}/ws");
    session_ = server_.sessions.find(m[1].str());
    if (!session_) return refuse(http::status::not_found, "session", "no session with id " + m[1].str());

    // Frames must leave at once: with Nagle's algorithm the tail of each frame would wait for the
    // client's (delayed) ACK, which arrives with its next camera message.
    beast::error_code ignored;
    ws_.next_layer().socket().set_option(tcp::no_delay(true), ignored);
    // From here on the WebSocket stream keeps its own time (Beast wants the tcp_stream's off).
    ws_.next_layer().expires_never();
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.read_message_max(kMaxClientMessage);
    ws_.async_accept(request_, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return;
      self->open_ = true;
      // hello first: it is queued before the session can produce a frame.
      self->send_text(hello_message(self->session_->id()));
      self->session_->attach(self);
      self->read();
    });
  }

  void read() {
    ws_.async_read(in_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return self->on_closed();
      if (self->closing_) {  // nothing more is answered; reading on lets the client's close frame arrive
        self->in_.consume(self->in_.size());
        return self->read();
      }
      const std::string text = beast::buffers_to_string(self->in_.data());
      self->in_.consume(self->in_.size());
      if (!self->ws_.got_text()) {
        self->send_text(error_message("", "send JSON text messages"));
      } else {
        try {
          const ClientMessage msg = parse_client_message(text, self->session_->settings());
          self->session_->handle(msg);
          if (msg.kind == ClientMessage::Kind::close) return self->close("closed by the client");
        } catch (const std::exception& e) {  // nothing may escape into the I/O thread
          const ErrorAnswer a = error_answer(e);
          self->send_text(error_message(a.field, a.message));
        }
      }
      self->read();
    });
  }

  void on_closed() {
    open_ = false;
    close_timer_.cancel();
    if (session_) session_->detach(this);
    // Messages still queued will never be written; let their sessions go on. The one being
    // written is released by its own completion handler.
    queue_.drop_waiting();
  }

  void enqueue(Outgoing o) {
    if (!open_ || closing_) {  // it would never be written
      if (o.done) o.done();
      return;
    }
    queue_.push(std::move(o));
    // A session sends its next frame only once the last one is written, so only the answers to
    // the client's own messages can pile up: a queue over a limit means a client that sends and
    // does not read. Pausing its reads instead would keep its connection and session taken by a
    // client that may never read again; closing frees them and says why.
    const auto& limits = server_.options;
    if (queue_.messages() > limits.max_queued_messages || queue_.bytes() > limits.max_queued_bytes)
      return begin_close("the client does not read its messages", true);
    if (!queue_.writing()) write_next();
  }

  // Ends the connection with a close frame carrying `reason`, after the message being written
  // and, unless `drop_waiting`, the others queued. A client that does not read never lets the
  // close frame out: after close_timeout the socket is closed, which fails the pending write
  // and read, and so ends the connection.
  void begin_close(const std::string& reason, bool drop_waiting) {
    if (!open_) {  // still reading the upgrade request or shaking hands, or already closed
      ws_.next_layer().close();
      return;
    }
    if (closing_) return;
    closing_ = true;
    close_reason_ = reason;
    if (drop_waiting) queue_.drop_waiting();
    queue_.push({false, nullptr, {}, true});
    close_timer_.expires_after(server_.options.close_timeout);
    close_timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
      if (!ec) self->ws_.next_layer().close();
    });
    if (!queue_.writing()) write_next();
  }

  // Writes the front of the queue, if any; called while nothing is being written.
  void write_next() {
    if (!open_) queue_.drop_waiting();
    if (queue_.empty()) return;
    Outgoing& o = queue_.start_writing();
    if (o.close) {
      ws_.async_close(websocket::close_reason(websocket::close_code::going_away, close_reason_),
                      [self = shared_from_this()](beast::error_code) {
                        self->queue_.finish_writing();
                        self->on_closed();
                      });
      return;
    }
    ws_.binary(o.binary);
    ws_.async_write(net::buffer(*o.bytes), [self = shared_from_this()](beast::error_code ec, std::size_t) {
      Outgoing sent = self->queue_.finish_writing();
      if (sent.done) sent.done();
      if (ec) return self->on_closed();
      self->write_next();
    });
  }

  websocket::stream<beast::tcp_stream> ws_;
  WebSocketServer::Impl& server_;
  beast::flat_buffer buffer_, in_;
  http::request<http::string_body> request_;
  std::shared_ptr<Session> session_;
  OutgoingQueue queue_;
  bool open_ = false;     // the handshake is done and the connection not yet closed
  bool closing_ = false;  // the close frame is queued
  std::string close_reason_;
  net::steady_timer close_timer_;  // on the connection's strand, like all its socket work
};

}  // namespace

void WebSocketServer::Impl::accept() {
  acceptor.async_accept(net::make_strand(ioc), [this](beast::error_code ec, tcp::socket socket) {
    if (stopping) return;
    if (ec) {
      accept_retry.expires_after(kAcceptRetry);
      accept_retry.async_wait([this](beast::error_code waited) {
        if (!waited && !stopping) accept();
      });
      return;
    }
    admit(std::move(socket));
    accept();
  });
}

void WebSocketServer::Impl::admit(tcp::socket socket) {
  beast::error_code ec;
  const net::ip::address address = socket.remote_endpoint(ec).address();
  if (ec) return;  // the client is gone already
  std::shared_ptr<Connection> c;
  std::string refusal;
  {
    std::lock_guard<std::mutex> g(lock);
    std::erase_if(connections, [](const TrackedConnection& t) { return t.connection.expired(); });
    const auto same_address = [&](const TrackedConnection& t) { return t.address == address; };
    const auto from_address = std::size_t(std::count_if(connections.begin(), connections.end(), same_address));
    if (connections.size() >= options.max_connections) {
      refusal = "the server has too many WebSocket connections; try again later";
    } else if (from_address >= options.max_connections_per_address) {
      refusal = "too many WebSocket connections from " + address.to_string();
    } else {
      c = std::make_shared<Connection>(std::move(socket), *this);
      connections.push_back({address, c});
    }
  }
  if (!c) return refuse_at_once(std::move(socket), refusal);
  c->run();
}

WebSocketServer::WebSocketServer(Options options, SessionManager& sessions, const AccessPolicy& access)
    : impl_(std::make_unique<Impl>(std::move(options), sessions, access)) {}

WebSocketServer::~WebSocketServer() { stop("server shutting down"); }

void WebSocketServer::start() {
  beast::error_code ec;
  const auto address = net::ip::make_address(impl_->options.host, ec);
  if (ec) throw std::runtime_error("--listen: '" + impl_->options.host + "' is not an IP address");
  const tcp::endpoint endpoint(address, static_cast<unsigned short>(impl_->options.port));
  impl_->acceptor.open(endpoint.protocol(), ec);
  if (!ec) impl_->acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) impl_->acceptor.bind(endpoint, ec);
  if (!ec) impl_->acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec)
    throw std::runtime_error("--ws-port: cannot listen on " + impl_->options.host + ":" + std::to_string(impl_->options.port) +
                             ": " + ec.message());
  impl_->accept();
  impl_->thread = std::thread([this] { impl_->ioc.run(); });
}

int WebSocketServer::port() const { return impl_->acceptor.is_open() ? impl_->acceptor.local_endpoint().port() : 0; }

std::size_t WebSocketServer::connections() const {
  std::lock_guard<std::mutex> g(impl_->lock);
  std::size_t n = 0;
  for (const TrackedConnection& t : impl_->connections) n += !t.connection.expired();
  return n;
}

void WebSocketServer::stop(const std::string& reason) {
  if (!impl_ || impl_->stopping.exchange(true)) return;
  std::vector<std::shared_ptr<Connection>> open;
  {
    std::lock_guard<std::mutex> g(impl_->lock);
    for (const TrackedConnection& t : impl_->connections)
      if (auto c = t.connection.lock()) open.push_back(c);
  }
  for (auto& c : open) c->close(reason);
  net::post(impl_->ioc, [this] {
    beast::error_code ignored;
    impl_->acceptor.close(ignored);
    impl_->accept_retry.cancel();
  });
  if (impl_->thread.joinable()) {
    // Give the close handshakes a moment, then stop whatever is left.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(1500);
    while (std::chrono::steady_clock::now() < deadline && connections() > 0)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    impl_->ioc.stop();
    impl_->thread.join();
  }
}

}  // namespace de
