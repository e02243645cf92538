#include "monitor/dashboard.h"

#include <arpa/inet.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <charconv>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <thread>

#include "lyapcert/error.h"
#include "monitor/assets.h"
#include "monitor/source.h"

namespace lyapcert::monitor {
namespace {

// Evaluations a newly connected page receives as its history.
constexpr std::size_t kHistory = 900;
// An SSE comment this often keeps proxies and the browser from timing out.
constexpr auto kKeepAlive = std::chrono::seconds(10);
// Bound on the wait for the server loop to start (1 ms polls).
constexpr int kStartupPolls = 5000;
// Each open page holds one server thread for its event stream. At most this
// many streams; the pool has kSpareThreads more, so the page itself and
// /state are always served, and a stream beyond the limit is refused (503).
constexpr int kMaxEventStreams = kMaxDashboardStreams;
constexpr int kSpareThreads = 4;

// The Host header's name and port ("[::1]:80" -> "::1", 80; no port: -1).
void SplitHost(const std::string& header, std::string* name, int* port) {
  *port = -1;
  std::size_t colon = header.rfind(':');
  const std::size_t bracket = header.rfind(']');
  if (colon != std::string::npos && (bracket == std::string::npos || colon > bracket)) {
    *name = header.substr(0, colon);
    const std::string digits = header.substr(colon + 1);
    int value = 0;
    const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (ec == std::errc() && ptr == digits.data() + digits.size()) *port = value;
  } else {
    *name = header;
  }
  if (name->size() >= 2 && name->front() == '[' && name->back() == ']') {
    *name = name->substr(1, name->size() - 2);
  }
}

bool IsIpLiteral(const std::string& name) {
  in6_addr v6{};
  in_addr v4{};
  return ::inet_pton(AF_INET, name.c_str(), &v4) == 1 ||
         ::inet_pton(AF_INET6, name.c_str(), &v6) == 1;
}

}  // namespace

// DNS rebinding: a page from another site that resolves its own name to
// this address could read the live data. Only requests naming this server
// by an address (an IP literal, localhost, the bound host) and our port are
// answered.
bool AcceptedHost(const std::string& header, const std::string& bound_host, int port) {
  std::string name;
  int named_port = 0;
  SplitHost(header, &name, &named_port);
  if (named_port != port && named_port != -1) return false;  // no port: an HTTP/1.0 client
  return name == "localhost" || name == bound_host || IsIpLiteral(name);
}

struct Dashboard::Impl {
  std::string host;
  int port = 0;
  httplib::Server server;
  std::thread thread;

  std::mutex mutex;
  std::condition_variable changed;
  std::deque<std::string> history;  // brief events
  std::string latest;               // full event
  std::uint64_t sequence = 0;       // events published so far
  bool stopping = false;
  int streams = 0;  // open event streams

  // One event stream: first the history (as one "history" event) and the
  // latest full event, then each new full event as it is published.
  bool Stream(std::uint64_t* seen, httplib::DataSink& sink) {
    std::string out;
    {
      std::unique_lock lock(mutex);
      if (*seen == sequence && !stopping) {
        changed.wait_for(lock, kKeepAlive, [&] { return stopping || *seen != sequence; });
      }
      if (stopping) return false;
      if (*seen == sequence) {
        out = ": keep-alive\n\n";
      } else {
        if (*seen == 0 || sequence - *seen > 1) {
          out = "event: history\ndata: [";
          for (std::size_t i = 0; i < history.size(); ++i) {
            if (i > 0) out += ',';
            out += history[i];
          }
          out += "]\n\n";
        }
        out += "event: evaluation\ndata: " + latest + "\n\n";
        *seen = sequence;
      }
    }
    return sink.write(out.data(), out.size());
  }
};

Dashboard::Dashboard(const std::string& address) : impl_(std::make_unique<Impl>()) {
  int port = 0;
  ParseAddress(address, "serve", &impl_->host, &port);
  Impl* impl = impl_.get();
  // The page may talk to this server only (no other network requests).
  impl->server.set_default_headers(
      {{"Content-Security-Policy",
        "default-src 'self'; connect-src 'self'; img-src 'self' data:; style-src 'self'"},
       {"X-Content-Type-Options", "nosniff"},
       {"Cache-Control", "no-store"}});
  // SO_REUSEADDR only: httplib's default also sets SO_REUSEPORT, which would
  // let a second monitor silently share the port instead of failing.
  impl->server.set_socket_options([](socket_t sock) {
    const int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  for (std::size_t i = 0; i < kEmbeddedAssetCount; ++i) {
    const EmbeddedAsset asset = kEmbeddedAssets[i];
    auto handler = [asset](const httplib::Request&, httplib::Response& response) {
      response.set_content(reinterpret_cast<const char*>(asset.data), asset.size, asset.mime);
    };
    impl->server.Get(asset.path, handler);
    if (std::string(asset.path) == "/index.html") impl->server.Get("/", handler);
  }
  impl->server.Get("/state", [impl](const httplib::Request&, httplib::Response& response) {
    std::lock_guard lock(impl->mutex);
    response.set_content(impl->latest.empty() ? "{}" : impl->latest, "application/json");
  });
  impl->server.Get("/events", [impl](const httplib::Request&, httplib::Response& response) {
    {
      std::lock_guard lock(impl->mutex);
      if (impl->streams >= kMaxEventStreams) {
        response.status = 503;
        response.set_content("too many live views open (" + std::to_string(kMaxEventStreams) +
                                 "): close one and reload\n",
                             "text/plain");
        return;
      }
      ++impl->streams;
    }
    auto seen = std::make_shared<std::uint64_t>(0);
    response.set_header("Cache-Control", "no-cache");
    response.set_chunked_content_provider(
        "text/event-stream",
        [impl, seen](std::size_t, httplib::DataSink& sink) {
          return impl->Stream(seen.get(), sink);
        },
        [impl](bool) {
          std::lock_guard lock(impl->mutex);
          --impl->streams;
        });
  });
  impl->server.new_task_queue = [] {
    return new httplib::ThreadPool(kMaxEventStreams + kSpareThreads);
  };
  impl->server.set_pre_routing_handler(
      [impl](const httplib::Request& request, httplib::Response& response) {
        if (AcceptedHost(request.get_header_value("Host"), impl->host, impl->port)) {
          return httplib::Server::HandlerResponse::Unhandled;
        }
        response.status = 421;
        // The header is not echoed: it is the requester's text.
        response.set_content(
            "this dashboard answers only to requests that name it by its address and port\n",
            "text/plain");
        return httplib::Server::HandlerResponse::Handled;
      });

  bool bound = false;
  if (port == 0) {
    port = impl->server.bind_to_any_port(impl->host);
    bound = port > 0;
  } else {
    bound = impl->server.bind_to_port(impl->host, port);
  }
  if (!bound) {
    throw InputError("", 0, "serve", "cannot serve the dashboard on '" + address + "'");
  }
  impl->port = port;
  impl->thread = std::thread([impl] { impl->server.listen_after_bind(); });
  // httplib's stop() does nothing before the loop runs: wait for it, so
  // that a Stop() right after construction cannot be lost.
  for (int i = 0; i < kStartupPolls && !impl->server.is_running(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

Dashboard::~Dashboard() { Stop(); }

const std::string& Dashboard::host() const { return impl_->host; }
int Dashboard::port() const { return impl_->port; }

void Dashboard::Publish(const std::string& full, const std::string& brief) {
  {
    std::lock_guard lock(impl_->mutex);
    impl_->latest = full;
    impl_->history.push_back(brief);
    if (impl_->history.size() > kHistory) impl_->history.pop_front();
    ++impl_->sequence;
  }
  impl_->changed.notify_all();
}

void Dashboard::Stop() {
  if (!impl_->thread.joinable()) return;
  {
    std::lock_guard lock(impl_->mutex);
    impl_->stopping = true;
  }
  impl_->changed.notify_all();
  impl_->server.stop();
  impl_->thread.join();
}

}  // namespace lyapcert::monitor
