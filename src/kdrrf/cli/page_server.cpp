#include "kdrrf/cli/page_server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

namespace kdrrf::cli {
namespace {

constexpr size_t kMaxRequestBytes = 16 * 1024;  // a request line and headers; bodies are not read
constexpr int kPollMs = 200;                    // how often the loop looks at the stop flag
constexpr int kMaxClients = 32;

std::atomic<bool> g_stop{false};
void onStopSignal(int) { g_stop.store(true); }

// A file descriptor closed when it goes out of scope.
class Fd {
 public:
  explicit Fd(int fd = -1) : fd_(fd) {}
  Fd(Fd&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
  Fd& operator=(Fd&& o) noexcept {
    if (this != &o) {
      reset();
      fd_ = o.fd_;
      o.fd_ = -1;
    }
    return *this;
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() { reset(); }
  int get() const { return fd_; }
  void reset() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_;
};

// SIGINT and SIGTERM set g_stop while the server runs (without SA_RESTART, so poll returns).
class StopSignals {
 public:
  StopSignals() {
    g_stop.store(false);
    struct sigaction sa {};
    sa.sa_handler = onStopSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

struct Client {
  Fd fd;
  std::string request;
};

// Writes all of `data` (the socket is blocking); a client that went away is not an error.
void sendAll(int fd, const std::string& data) {
  size_t sent = 0;
  while (sent < data.size()) {
    const ssize_t n = ::send(fd, data.data() + sent, data.size() - sent, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    sent += static_cast<size_t>(n);
  }
}

std::string response(int status, const char* reason, const char* type, const std::string& body, bool head) {
  std::string out = fmt::format(
      "HTTP/1.1 {} {}\r\nContent-Type: {}\r\nContent-Length: {}\r\nCache-Control: no-store\r\n"
      "X-Content-Type-Options: nosniff\r\nConnection: close\r\n\r\n",
      status, reason, type, body.size());
  if (!head) out += body;
  return out;
}

// The answer to one request (its head, up to the blank line).
std::string answer(const std::string& request, const std::string& html) {
  const size_t line_end = request.find("\r\n");
  const std::string line = request.substr(0, line_end);
  const size_t sp1 = line.find(' ');
  const size_t sp2 = sp1 == std::string::npos ? std::string::npos : line.find(' ', sp1 + 1);
  if (sp2 == std::string::npos) return response(400, "Bad Request", "text/plain; charset=utf-8", "bad request\n", false);
  const std::string method = line.substr(0, sp1);
  std::string path = line.substr(sp1 + 1, sp2 - sp1 - 1);
  path = path.substr(0, path.find('?'));
  const bool head = method == "HEAD";
  if (method != "GET" && !head)
    return response(405, "Method Not Allowed", "text/plain; charset=utf-8", "only GET and HEAD\n", false);
  if (path == "/" || path == "/index.html") return response(200, "OK", "text/html; charset=utf-8", html, head);
  return response(404, "Not Found", "text/plain; charset=utf-8", "not found\n", head);
}

}  // namespace

void servePage(const std::string& html, int port, const std::function<void(const std::string& url)>& on_listening) {
  Fd listener(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0));
  if (listener.get() < 0) throw std::runtime_error(fmt::format("socket: {}", std::strerror(errno)));
  const int yes = 1;
  ::setsockopt(listener.get(), SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(listener.get(), reinterpret_cast<const sockaddr*>(&addr), sizeof addr) < 0)
    throw std::runtime_error(fmt::format("cannot listen on 127.0.0.1:{}: {}", port, std::strerror(errno)));
  if (::listen(listener.get(), 16) < 0) throw std::runtime_error(fmt::format("listen: {}", std::strerror(errno)));
  socklen_t len = sizeof addr;
  ::getsockname(listener.get(), reinterpret_cast<sockaddr*>(&addr), &len);

  const StopSignals signals;
  on_listening(fmt::format("http://127.0.0.1:{}/", ntohs(addr.sin_port)));

  // One poll over the listener and every open connection; a connection is answered and closed
  // as soon as its request head is complete.
  std::vector<Client> clients;
  while (!g_stop.load()) {
    // A full table of connections stops accepting (rather than spinning on a ready listener).
    const short accept_events = clients.size() < static_cast<size_t>(kMaxClients) ? POLLIN : 0;
    std::vector<pollfd> fds = {{listener.get(), accept_events, 0}};
    for (const Client& c : clients) fds.push_back({c.fd.get(), POLLIN, 0});
    const int ready = ::poll(fds.data(), fds.size(), kPollMs);
    if (ready < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(fmt::format("poll: {}", std::strerror(errno)));
    }
    std::vector<bool> done(clients.size(), false);
    for (size_t i = 0; i < clients.size(); ++i) {
      if (!(fds[i + 1].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      char buffer[4096];
      const ssize_t n = ::recv(clients[i].fd.get(), buffer, sizeof buffer, 0);
      if (n <= 0) {
        done[i] = true;
        continue;
      }
      clients[i].request.append(buffer, static_cast<size_t>(n));
      if (clients[i].request.find("\r\n\r\n") != std::string::npos) {
        sendAll(clients[i].fd.get(), answer(clients[i].request, html));
        done[i] = true;
      } else if (clients[i].request.size() > kMaxRequestBytes) {
        sendAll(clients[i].fd.get(),
                response(431, "Request Header Fields Too Large", "text/plain; charset=utf-8", "too large\n", false));
        done[i] = true;
      }
    }
    std::vector<Client> open;
    for (size_t i = 0; i < clients.size(); ++i)
      if (!done[i]) open.push_back(std::move(clients[i]));
    clients = std::move(open);
    if (fds[0].revents & POLLIN) {
      Fd fd(::accept4(listener.get(), nullptr, nullptr, SOCK_CLOEXEC));
      if (fd.get() >= 0) clients.push_back({std::move(fd), {}});
    }
  }
}

}  // namespace kdrrf::cli
