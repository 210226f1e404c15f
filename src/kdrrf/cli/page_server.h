// A tiny HTTP server for `kdrrf view --serve`: one page, on the loopback interface only, until
// Ctrl-C (SIGINT) or SIGTERM. GET or HEAD of "/" or "/index.html" answers with the page; other paths
// get 404, other methods 405. Connections are served one request each, several at a time through
// poll(), so that a browser's idle speculative connections block nobody.
#pragma once

#include <functional>
#include <string>

namespace kdrrf::cli {

// Listens on 127.0.0.1:port (0: a free port the system picks), calls on_listening with the URL once
// the socket accepts connections, and serves until SIGINT or SIGTERM (the previous handlers are
// restored before returning). Throws std::runtime_error when the port cannot be bound.
void servePage(const std::string& html, int port, const std::function<void(const std::string& url)>& on_listening);

}  // namespace kdrrf::cli
