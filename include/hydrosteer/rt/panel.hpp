#pragma once
/// \file
/// The live instrument panel of a running loop, in the browser (`hydrosteer run --panel
/// 127.0.0.1:PORT`; docs/realtime.md "The browser panel"). An rt::SessionObserver: it reads the
/// loop's published counters, the writer's statistics and events and a tap of the log records
/// (session_observer.hpp) on its own threads, and acts only through the session's control
/// handler, the path `hydrosteer ctl` takes. The loop never waits for it.
///
/// Server: civetweb (Debian libcivetweb-dev: HTTP and WebSocket in one small C library with its
/// own worker threads); the page's plots: dygraphs (Debian libjs-dygraphs), served from the
/// installed files, read once at start, so nothing is fetched from the internet.
///
/// Security rules (each has a test, tests/rt/panel_test.cpp):
///  - it binds 127.0.0.1 unless `allow_remote` (the documented `--panel-allow-remote`);
///  - every request and the WebSocket need the token (32 random bytes, hex), printed at start
///    and written to a 0600 file: `?token=` on GET and on the WebSocket's URL, the
///    `X-Hydrosteer-Token` header on POST; none: 401, a wrong one: 403;
///  - actions (set-gains, clear-fault, stop, trigger-fault) are POST with a JSON body from the
///    same origin (Host is the bound address or localhost, an Origin header equals it); GET on
///    an action is 405; no CORS headers are sent;
///  - at most `max_clients` WebSocket clients; requests and client messages are bounded in
///    size; a malformed WebSocket frame closes that connection and nothing else.
///
/// WebSocket messages (server to page, JSON): one "hello" (the run's description, the last
/// 10 s of samples, every event so far), then "update" at `push_rate_Hz` with the new samples
/// (rows [tick, t_s, reference_m, position_m, error_m, command_V, written_V, applied_V,
/// pressure1_Pa, pressure2_Pa, load_pressure_Pa]), the statistics, the supervisor, the link
/// counters and the new events. GET /state.json (with the token) answers the last push's
/// statistics, for scripts and tests.
///
/// The plant side (`plant-server --panel`, start(const PlantFeed&)) is the same server and the
/// same page (the hello's description has "side": "plant"): its rows are [tick, t_s,
/// position_m, velocity_m_per_s, applied_V, pressure1_Pa, pressure2_Pa, load_pressure_Pa,
/// load_force_N], its statistics the plant's session, state and link counters; it has no
/// actions.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "hydrosteer/rt/plant_feed.hpp"
#include "hydrosteer/rt/session_observer.hpp"

namespace hydrosteer::rt {

/// Where the panel listens.
struct PanelAddress {
  std::string host = "127.0.0.1";  ///< an IPv4 literal
  int port = 0;                    ///< 0: any free port
};

/// Parses "HOST:PORT" (HOST an IPv4 literal, PORT 0..65535). Throws std::invalid_argument for
/// a malformed text, and for a host other than 127.0.0.1 unless `allow_remote`.
[[nodiscard]] PanelAddress parse_panel_address(std::string_view text, bool allow_remote);

struct PanelOptions {
  PanelAddress address;
  /// Written with the token (mode 0600) once the panel listens; removed when it stops. Empty:
  /// the token is only printed.
  std::filesystem::path token_file;
  int max_clients = 4;             ///< WebSocket clients at once
  /// Updates a second to each client: 30, so that a host that delays the push thread now and
  /// then still delivers the scope's 20 a second.
  double push_rate_Hz = 30.0;
  /// Samples a second in the scope: 1000 points in its 10 s, about one per pixel of the plot,
  /// which a browser redraws 25 times a second on a loaded 2-core host.
  double scope_rate_Hz = 100.0;
  double history_s = 10.0;         ///< the scope's window (a new client gets this much)
  /// Before the loop starts, wait this long for a browser to connect (0: not at all), so the
  /// page sees the run from its first tick (`--panel-wait`).
  double wait_for_client_s = 0.0;
  /// What the page shows about the run: backend, controller, limits, the starting gains, ...
  nlohmann::json description = nlohmann::json::object();
  /// Called once it listens with "panel      http://HOST:PORT/?token=... (token in FILE)".
  std::function<void(const std::string&)> on_listening;
};

class PanelServer final : public SessionObserver {
 public:
  /// Checks the options (throws std::invalid_argument); binds nothing yet.
  explicit PanelServer(PanelOptions options);
  ~PanelServer() override;
  PanelServer(const PanelServer&) = delete;
  PanelServer& operator=(const PanelServer&) = delete;

  [[nodiscard]] double scope_rate_Hz() const noexcept override { return options_.scope_rate_Hz; }
  /// Binds, makes the token, writes the token file, starts the server and the push thread.
  /// Throws std::runtime_error if the address cannot be bound or the page's files are missing.
  void start(const SessionView& view) override;
  /// The plant side's panel (`plant-server --panel`): the same server and page, showing the
  /// plant's state and the link from `feed` (read at push_rate_Hz; the scope gets a row per push
  /// when the plant moved on), with no actions (every POST /api/... is 404 after the token,
  /// method and origin checks). `feed` must outlive stop().
  void start(const PlantFeed& feed);
  /// Refuses new actions (503), lets those in flight send their replies (2 s at most: the
  /// POST /api/stop that ended the run is answered), then closes every connection. Not from
  /// one of the panel's own request handlers (it would wait out the 2 s for that very action
  /// and then stop the server under it): the session calls it from its thread after the loop.
  void stop() noexcept override;

  [[nodiscard]] int port() const noexcept { return port_; }
  [[nodiscard]] const std::string& token() const noexcept { return token_; }
  /// http://HOST:PORT/?token=TOKEN
  [[nodiscard]] std::string url() const;
  /// Requests refused so far (bad token, method, origin, size; rejected WebSocket clients and
  /// malformed client messages).
  [[nodiscard]] std::uint64_t refused() const noexcept {
    return refused_.load(std::memory_order_relaxed);
  }

  struct State;  ///< the server's threads' shared state (panel_server.cpp)

 private:
  void serve(std::unique_ptr<State> state);
  PanelOptions options_;
  std::unique_ptr<State> state_;
  int port_ = 0;
  std::string token_;
  std::atomic<std::uint64_t> refused_{0};
};

}  // namespace hydrosteer::rt
