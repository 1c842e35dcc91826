#pragma once
/// The view's HTTP and WebSocket server (libwebsockets): the page's files from a folder, and a
/// stream of JSON frames on the WebSocket protocol "fleet-view". A frame is made only when a
/// client can take it, at most `rate` times a second: its socket took the previous one
/// (LWS_CALLBACK_SERVER_WRITEABLE) and it acknowledged all but one of those sent (the page sends a
/// message once it has drawn a frame). A slow browser gets fewer frames and nothing queues for it.
/// Everything runs on the thread that calls Run().

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>

#include "simulator/viewer/view_model.hpp"

struct lws;
struct lws_context;
struct lws_vhost;

namespace fleet::view {

class ServerError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class WebServer {
 public:
  struct Options {
    std::string host = "127.0.0.1";
    int port = 0;  ///< 0: any free port (port() says which)
    std::filesystem::path www;  ///< the built page: index.html and what it loads
    double rate = 15.0;         ///< frames per second per client at most
  };
  /// Called on the server's thread: `tick` once per frame period with the number of browser
  /// connections so far (e.g. to move a replay on), `frame` for a client that can take its next frame.
  using Tick = std::function<void(std::uint64_t clients_seen)>;
  using FrameFor = std::function<std::string(ClientCursor&)>;

  /// Listens on host:port. Throws ServerError: the port is in use, the address cannot be bound.
  WebServer(const Options& options, Tick tick, FrameFor frame);
  ~WebServer();
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  int port() const { return port_; }
  /// Serves until `stop` is set.
  void Run(const std::atomic<bool>& stop);

  std::uint64_t frames_sent() const { return frames_sent_; }
  std::uint64_t clients_seen() const { return clients_seen_; }

  // libwebsockets' callbacks (C), forwarded here.
  int OnWebSocket(lws* wsi, int reason, void* session);
  void OnTimer();

 private:
  Options options_;
  Tick tick_;
  FrameFor frame_;
  lws_context* context_ = nullptr;
  lws_vhost* vhost_ = nullptr;
  int port_ = 0;
  int clients_ = 0;
  std::uint64_t frames_sent_ = 0, clients_seen_ = 0;
  std::string buffer_;  // LWS_PRE bytes, then the frame (reused)

 public:
  struct Impl;  // libwebsockets' structures (web_server.cpp)

 private:
  Impl* impl_ = nullptr;
};

}  // namespace fleet::view
