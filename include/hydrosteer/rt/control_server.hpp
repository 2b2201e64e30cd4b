#pragma once
/// \file
/// The local control socket of a running loop (`hydrosteer ctl`): a Unix-domain stream socket,
/// mode 0600 (only its owner may talk to the loop). One request per connection: one line of
/// JSON in, one line of JSON out. The server runs on its own (non-real-time) thread and talks
/// to the loop only through LoopControl (atomics and the gain mailbox), so a client can never
/// block the loop. Requests (docs/cli.md, `ctl`):
///   {"command": "stats"}
///   {"command": "clear-fault"}
///   {"command": "stop"}
///   {"command": "set-gains", "source": "FILE.json", "text": "<the file's JSON text>"}
/// Replies: {"ok": true|false, "message": "...", ...command-specific keys}.

#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <thread>

namespace hydrosteer::rt {

class ControlServer {
 public:
  /// handler(request line) -> reply line; it may throw (the reply is then an error).
  using Handler = std::function<std::string(const std::string&)>;

  /// Binds and listens; throws std::runtime_error if the path is too long, a live server
  /// already answers there, or the socket cannot be created. A stale socket file (no server)
  /// is replaced.
  ControlServer(std::filesystem::path socket_path, Handler handler);
  ~ControlServer();
  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;

  void start();
  /// Stops the thread, closes and removes the socket file.
  void stop();
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

 private:
  void serve();
  std::filesystem::path path_;
  Handler handler_;
  int listen_fd_ = -1;
  std::thread thread_;
  std::atomic<bool> stopping_{false};
};

/// Client: sends one request line and returns the reply line. Throws std::runtime_error if no
/// server answers at `socket_path` within `timeout_s`.
[[nodiscard]] std::string control_request(const std::filesystem::path& socket_path,
                                          const std::string& request_line, double timeout_s = 5.0);

}  // namespace hydrosteer::rt
