// The live dashboard: an HTTP server (cpp-httplib, kept out of the public
// headers) serving the embedded page and a server-sent-event stream.
#pragma once

#include <memory>
#include <string>

namespace lyapcert::monitor {

/// Whether a request's Host header names this server: our port, and an IP
/// literal, localhost or the bound host (not a name some other site could
/// point here: DNS rebinding). Requests that do not are refused (421).
[[nodiscard]] bool AcceptedHost(const std::string& header, const std::string& bound_host, int port);

/// Serves at most this many event streams (open pages) at once; one more is
/// refused with 503 and a message, and the page and /state stay served.
inline constexpr int kMaxDashboardStreams = 16;

class Dashboard {
 public:
  /// Binds "HOST:PORT" (port 0: any free port) and starts serving on a
  /// background thread. Throws InputError if the address cannot be bound.
  explicit Dashboard(const std::string& address);
  ~Dashboard();
  Dashboard(const Dashboard&) = delete;
  Dashboard& operator=(const Dashboard&) = delete;

  [[nodiscard]] const std::string& host() const;
  [[nodiscard]] int port() const;

  /// Sends an evaluation to every connected page. `full` is the event with
  /// the window's recent data; `brief` its scalar fields, kept in the
  /// history that a newly connected page receives first.
  void Publish(const std::string& full, const std::string& brief);
  /// Stops serving; open event streams end.
  void Stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lyapcert::monitor
