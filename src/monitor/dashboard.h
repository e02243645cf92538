// The live dashboard: an HTTP server (cpp-httplib, kept out of the public
// headers) serving the embedded page and a server-sent-event stream.
#pragma once

#include <memory>
#include <string>

namespace lyapcert::monitor {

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
