#include "server/transport/guarded_http_server.h"

#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>

#include "protocol/cpp/responses.h"

namespace de {

namespace {

using Clock = std::chrono::steady_clock;

// Waits up to `ms` for `events` on the socket; true if one came.
bool wait_for(int sock, short events, int ms) {
  pollfd p{sock, events, 0};
  int r;
  do r = ::poll(&p, 1, std::max(ms, 0));
  while (r < 0 && errno == EINTR);
  return r > 0 && (p.revents & (events | POLLHUP | POLLERR));
}

std::string numeric_address(const sockaddr_storage& addr, socklen_t len, int* port = nullptr) {
  std::array<char, NI_MAXHOST> host{};
  std::array<char, NI_MAXSERV> serv{};
  if (::getnameinfo(reinterpret_cast<const sockaddr*>(&addr), len, host.data(), host.size(), serv.data(), serv.size(),
                    NI_NUMERICHOST | NI_NUMERICSERV) != 0)
    return {};
  if (port) *port = std::atoi(serv.data());
  return host.data();
}

std::string peer_address(int sock, int* port = nullptr) {
  sockaddr_storage addr{};
  socklen_t len = sizeof addr;
  return ::getpeername(sock, reinterpret_cast<sockaddr*>(&addr), &len) == 0 ? numeric_address(addr, len, port) : std::string();
}

// A socket stream whose reads fail once the current request's deadline has passed, whatever
// the pace of the bytes. Reads are buffered: cpp-httplib reads the request head a byte at a time.
class DeadlineStream final : public httplib::Stream {
 public:
  DeadlineStream(int sock, std::chrono::seconds io_timeout) : sock_(sock), io_timeout_(io_timeout) {}

  void start_request(std::chrono::seconds budget) { deadline_ = Clock::now() + budget; }

  bool is_readable() const override { return begin_ < end_ || wait_for(sock_, POLLIN, read_wait_ms()); }
  bool is_writable() const override {
    return wait_for(sock_, POLLOUT, int(std::chrono::milliseconds(io_timeout_).count())) && !peer_closed();
  }

  ssize_t read(char* ptr, size_t size) override {
    if (begin_ == end_) {
      if (!wait_for(sock_, POLLIN, read_wait_ms())) return -1;
      ssize_t n;
      do n = ::recv(sock_, buffer_.data(), buffer_.size(), 0);
      while (n < 0 && errno == EINTR);
      if (n <= 0) return n;
      begin_ = 0;
      end_ = std::size_t(n);
    }
    const std::size_t n = std::min(size, end_ - begin_);
    std::copy_n(buffer_.data() + begin_, n, ptr);
    begin_ += n;
    return ssize_t(n);
  }

  ssize_t write(const char* ptr, size_t size) override {
    if (!is_writable()) return -1;
    ssize_t n;
    do n = ::send(sock_, ptr, size, MSG_NOSIGNAL);
    while (n < 0 && errno == EINTR);
    return n;
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override { ip = peer_address(sock_, &port); }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    sockaddr_storage addr{};
    socklen_t len = sizeof addr;
    if (::getsockname(sock_, reinterpret_cast<sockaddr*>(&addr), &len) == 0) ip = numeric_address(addr, len, &port);
  }
  socket_t socket() const override { return sock_; }

  // Whether a request's bytes are already buffered (a pipelined request).
  bool has_buffered() const { return begin_ < end_; }

  bool peer_closed() const {
    char byte;
    const ssize_t n = ::recv(sock_, &byte, 1, MSG_PEEK | MSG_DONTWAIT);
    return n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR);
  }

 private:
  int read_wait_ms() const {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline_ - Clock::now());
    return int(std::min<std::chrono::milliseconds>(left, io_timeout_).count());
  }

  int sock_;
  std::chrono::seconds io_timeout_;
  Clock::time_point deadline_ = Clock::now();
  std::array<char, 4096> buffer_{};
  std::size_t begin_ = 0, end_ = 0;
};

// The connection this thread serves, for the handlers' questions about it.
struct CurrentConnection {
  const DeadlineStream* stream = nullptr;
  bool close_after_response = false;
};
thread_local CurrentConnection current;

// A refusal sent without waiting: the client may not be reading.
void refuse_busy(int sock, const std::string& message) {
  const std::string body = error_body("", message);
  const std::string answer =
      "HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/json\r\nRetry-After: 5\r\n"
      "Connection: close\r\nContent-Length: " +
      std::to_string(body.size()) + "\r\n\r\n" + body;
  [[maybe_unused]] const ssize_t sent = ::send(sock, answer.data(), answer.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
  // Closing with unread bytes would reset the connection, and the client could lose the answer.
  ::shutdown(sock, SHUT_WR);
  char drain[4096];
  for (int i = 0; i < 16 && ::recv(sock, drain, sizeof drain, MSG_DONTWAIT) > 0; ++i) {
  }
}

}  // namespace

GuardedHttpServer::GuardedHttpServer(ConnectionLimits limits) : limits_(limits) {
  set_read_timeout(limits.request_seconds, 0);
  set_keep_alive_timeout(limits.keep_alive_seconds);
  set_keep_alive_max_count(std::size_t(limits.keep_alive_requests));
}

bool GuardedHttpServer::client_gone() { return current.stream && current.stream->peer_closed(); }

void GuardedHttpServer::close_after_response() { current.close_after_response = true; }

bool GuardedHttpServer::admit(const std::string& address) {
  std::lock_guard<std::mutex> g(lock_);
  int& n = open_[address];
  if (n >= limits_.per_address) return false;
  ++n;
  return true;
}

void GuardedHttpServer::release(const std::string& address) {
  std::lock_guard<std::mutex> g(lock_);
  if (--open_[address] <= 0) open_.erase(address);
}

// cpp-httplib's keep-alive loop (process_server_socket_core), with the cap and the deadline.
bool GuardedHttpServer::process_and_close_socket(socket_t sock) {
  const std::string address = peer_address(sock);
  bool served = false;
  if (!admit(address)) {
    refuse_busy(sock, "too many connections from " + address + "; close some and retry");
  } else {
    DeadlineStream stream(sock, std::chrono::seconds(limits_.request_seconds));
    current = {&stream, false};
    const auto idle = std::chrono::seconds(limits_.keep_alive_seconds);
    for (int left = limits_.keep_alive_requests; left > 0 && svr_sock_ != INVALID_SOCKET; --left) {
      // Wait for the next request in short steps, so that stop() is not held up.
      const auto idle_until = Clock::now() + idle;
      bool ready = stream.has_buffered();
      while (!ready && svr_sock_ != INVALID_SOCKET && Clock::now() < idle_until) ready = wait_for(sock, POLLIN, 100);
      if (!ready || svr_sock_ == INVALID_SOCKET) break;
      stream.start_request(std::chrono::seconds(limits_.request_seconds));
      bool connection_closed = false;
      served = process_request(stream, left == 1, connection_closed, nullptr);
      if (!served || connection_closed || current.close_after_response) break;
    }
    current = {};
    release(address);
  }
  ::shutdown(sock, SHUT_RDWR);
  ::close(sock);
  return served;
}

}  // namespace de
