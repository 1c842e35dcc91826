#include "simulator/viewer/web_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <algorithm>
#include <cstring>
#include <new>
#include <vector>

#include <libwebsockets.h>
#include <spdlog/spdlog.h>

namespace fleet::view {

namespace {

// Frames sent and not yet acknowledged that a browser may have: it acknowledges each frame once it
// has drawn it, so a busy page gets fewer frames, and none wait in the socket buffers for it
// (which the kernel would let grow to megabytes: seconds of stale frames).
constexpr int kMaxInFlight = 2;

struct Session {
  ClientCursor cursor;  // lws zeroes the session: a new client has seen nothing
  int in_flight = 0;
};

WebServer* ServerOf(lws* wsi) { return static_cast<WebServer*>(lws_context_user(lws_get_context(wsi))); }

int WebSocketCallback(lws* wsi, lws_callback_reasons reason, void* user, void* in, size_t len) {
  (void)in;
  (void)len;
  if (reason == LWS_CALLBACK_PROTOCOL_INIT || reason == LWS_CALLBACK_PROTOCOL_DESTROY) return 0;
  WebServer* server = ServerOf(wsi);
  return server != nullptr ? server->OnWebSocket(wsi, static_cast<int>(reason), user) : 0;
}

void LwsLog(int level, const char* line) {
  std::string text(line);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  if (level & LLL_ERR) {
    spdlog::error("libwebsockets: {}", text);
  } else {
    spdlog::debug("libwebsockets: {}", text);
  }
}

/// Why host:port cannot be listened on, or empty. libwebsockets only logs a failed bind; this
/// names it (the listener is made right after, so a race is possible, and then reported generally).
std::string BindProblem(const std::string& host, int port) {
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  if (inet_pton(AF_INET, host.c_str(), &address.sin_addr) != 1) return "'" + host + "' is not an IPv4 address";
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return std::string("cannot make a socket: ") + std::strerror(errno);
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);  // as libwebsockets does
  std::string problem;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
    problem = errno == EADDRINUSE ? "port " + std::to_string(port) + " on " + host +
                                        " is in use (another fleet_view? choose another with --port)"
                                  : "cannot listen on " + host + ":" + std::to_string(port) + ": " + std::strerror(errno);
  }
  ::close(fd);
  return problem;
}

}  // namespace

struct WebServer::Impl {
  lws_protocols protocols[3];
  lws_http_mount mount;
  std::string www;
  lws_sorted_usec_list_t timer;
  lws_context* context = nullptr;
  WebServer* server = nullptr;
  lws_usec_t period = 0;  // [us]
};

namespace {

// The frame period's work, then the next one scheduled from inside the timer, as libwebsockets
// wants it: a timer that is always pending also bounds each lws_service() call's wait (a timer
// scheduled from outside may fall due before the poll and leave it waiting for a socket event).
void TimerCallback(lws_sorted_usec_list_t* sul) {
  auto* impl = lws_container_of(sul, WebServer::Impl, timer);
  impl->server->OnTimer();
  lws_sul_schedule(impl->context, 0, &impl->timer, TimerCallback, impl->period);
}

}  // namespace

WebServer::WebServer(const Options& options, Tick tick, FrameFor frame)
    : options_(options), tick_(std::move(tick)), frame_(std::move(frame)), impl_(new Impl{}) {
  if (options_.port != 0) {
    if (const std::string problem = BindProblem(options_.host, options_.port); !problem.empty()) {
      delete impl_;
      throw ServerError(problem);
    }
  }
  lws_set_log_level(LLL_ERR | LLL_WARN, LwsLog);
  impl_->www = options_.www.string();
  impl_->protocols[0] = {"http", lws_callback_http_dummy, 0, 0, 0, nullptr, 0};
  impl_->protocols[1] = {"fleet-view", WebSocketCallback, sizeof(Session), 0, 0, nullptr, 0};
  impl_->protocols[2] = {nullptr, nullptr, 0, 0, 0, nullptr, 0};
  std::memset(&impl_->mount, 0, sizeof impl_->mount);
  impl_->mount.mountpoint = "/";
  impl_->mount.mountpoint_len = 1;
  impl_->mount.origin = impl_->www.c_str();
  impl_->mount.def = "index.html";
  impl_->mount.origin_protocol = LWSMPRO_FILE;

  lws_context_creation_info info;
  std::memset(&info, 0, sizeof info);
  info.options = LWS_SERVER_OPTION_EXPLICIT_VHOSTS | LWS_SERVER_OPTION_DISABLE_IPV6;
  info.user = this;
  context_ = lws_create_context(&info);
  if (context_ == nullptr) {
    delete impl_;
    throw ServerError("cannot start libwebsockets");
  }
  lws_context_creation_info vhost;
  std::memset(&vhost, 0, sizeof vhost);
  vhost.port = options_.port;  // 0: the kernel picks a free port
  vhost.iface = options_.host.c_str();
  vhost.protocols = impl_->protocols;
  vhost.mounts = &impl_->mount;
  vhost.vhost_name = "fleet_view";
  vhost.options = LWS_SERVER_OPTION_DISABLE_IPV6;
  vhost_ = lws_create_vhost(context_, &vhost);
  if (vhost_ == nullptr) {
    lws_context_destroy(context_);
    delete impl_;
    throw ServerError("cannot listen on " + options_.host + ":" + std::to_string(options_.port) +
                      " (libwebsockets' log above says why)");
  }
  port_ = lws_get_vhost_listen_port(vhost_);
  impl_->context = context_;
  impl_->server = this;
  impl_->period = static_cast<lws_usec_t>(1e6 / (options_.rate > 0.0 ? options_.rate : 15.0));
}

WebServer::~WebServer() {
  if (context_ != nullptr) {
    lws_sul_cancel(&impl_->timer);
    lws_context_destroy(context_);
  }
  delete impl_;
}

void WebServer::OnTimer() {
  if (tick_) tick_(clients_seen_);
  lws_callback_on_writable_all_protocol(context_, &impl_->protocols[1]);
}

void WebServer::Run(const std::atomic<bool>& stop) {
  lws_sul_schedule(context_, 0, &impl_->timer, TimerCallback, impl_->period);
  // lws_service returns after each timer period at the latest, and after a signal (SIGINT/SIGTERM).
  while (!stop.load()) {
    if (lws_service(context_, 0) < 0) break;
  }
}

int WebServer::OnWebSocket(lws* wsi, int reason, void* user) {
  auto* session = static_cast<Session*>(user);
  switch (reason) {
    case LWS_CALLBACK_ESTABLISHED: {
      new (session) Session{};
      ++clients_;
      ++clients_seen_;
      char peer[64] = "?";
      lws_get_peer_simple(wsi, peer, sizeof peer);
      spdlog::info("browser connected from {} ({} now)", peer, clients_);
      lws_callback_on_writable(wsi);
      return 0;
    }
    case LWS_CALLBACK_CLOSED:
      --clients_;
      spdlog::info("browser gone after {} frames ({} now)", session->cursor.frames, clients_);
      return 0;
    case LWS_CALLBACK_SERVER_WRITEABLE: {
      // The previous frame has left (lws holds back WRITEABLE until a partial send is out), and
      // the browser has drawn enough of them; else this period's frame is dropped for it.
      if (session->in_flight >= kMaxInFlight || lws_send_pipe_choked(wsi)) return 0;
      const std::string frame = frame_(session->cursor);
      buffer_.assign(LWS_PRE, '\0');
      buffer_ += frame;
      const int n = lws_write(wsi, reinterpret_cast<unsigned char*>(buffer_.data()) + LWS_PRE, frame.size(), LWS_WRITE_TEXT);
      if (n < 0) return -1;  // closes this connection
      ++session->in_flight;
      ++frames_sent_;
      return 0;
    }
    case LWS_CALLBACK_RECEIVE:
      // The page's acknowledgement of a frame it has drawn (whatever it says).
      if (lws_is_final_fragment(wsi) && session->in_flight > 0) --session->in_flight;
      return 0;
    default:
      return 0;
  }
}

}  // namespace fleet::view
