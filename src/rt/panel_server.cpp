#include "hydrosteer/rt/panel.hpp"

#include <civetweb.h>
#include <fcntl.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "hydrosteer/rt/supervisor.hpp"

namespace hydrosteer::rt {

std::string_view panel_page_html() noexcept;  // panel_page.cpp

namespace {

constexpr const char* kDygraphsDir = "/usr/share/javascript/dygraphs";  // Debian libjs-dygraphs
constexpr std::size_t kTokenBytes = 32;
constexpr long long kMaxPostBytes = 64 * 1024;      ///< a gains file is a few hundred bytes
constexpr std::size_t kMaxClientMessageBytes = 1024;  ///< the page only sends {"type":"ping"}
constexpr std::size_t kHelloEvents = 1000;          ///< the history a new client gets
constexpr int kHttpWorkersBeyondClients = 4;        ///< worker threads for plain requests
constexpr int kMaxCatchUpPushes = 5;  ///< pushes the thread may send back to back after a delay
/// How long stop() waits for actions in flight to send their replies: a POST /api/stop ends the
/// run, and the run's end stops this server, so without the wait that very request's answer
/// raced civetweb's shutdown (which drops every write) and the client saw the connection close
/// unanswered. Bounded: a client that has not sent its body by then is cut off.
constexpr auto kActionDrainTimeout = std::chrono::seconds(2);

std::string hex_token() {
  unsigned char bytes[kTokenBytes];
  std::size_t got = 0;
  while (got < sizeof(bytes)) {
    const ssize_t n = ::getrandom(bytes + got, sizeof(bytes) - got, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("panel: getrandom failed: ") + std::strerror(errno));
    }
    got += static_cast<std::size_t>(n);
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string text;
  for (const unsigned char b : bytes) {
    text += kHex[b >> 4];
    text += kHex[b & 0xf];
  }
  return text;
}

/// Constant-time comparison (the time does not tell how much of a guess was right).
bool same_token(std::string_view given, std::string_view token) noexcept {
  if (given.size() != token.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < token.size(); ++i) {
    diff |= static_cast<unsigned char>(given[i] ^ token[i]);
  }
  return diff == 0;
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw std::runtime_error("panel: cannot read " + path.string() +
                             " (Debian package libjs-dygraphs; scripts/install-deps.sh)");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void write_token_file(const std::filesystem::path& path, const std::string& token) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0) {
    throw std::runtime_error("panel: cannot create token file " + path.string() + ": " +
                             std::strerror(errno));
  }
  const std::string line = token + "\n";
  const bool ok = ::fchmod(fd, 0600) == 0 &&
                  ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size());
  ::close(fd);
  if (!ok) throw std::runtime_error("panel: cannot write token file " + path.string());
}

std::string query_value(const char* query, const char* name) {
  if (query == nullptr) return {};
  char value[256];
  const int n = mg_get_var(query, std::strlen(query), name, value, sizeof(value));
  return n > 0 ? std::string(value, static_cast<std::size_t>(n)) : std::string();
}

std::string_view header_or_empty(const mg_connection* conn, const char* name) {
  const char* value = mg_get_header(conn, name);
  return value == nullptr ? std::string_view() : std::string_view(value);
}

const char* status_text(int status) {
  switch (status) {
    case 200: return "OK";
    case 400: return "Bad Request";
    case 401: return "Unauthorized";
    case 403: return "Forbidden";
    case 404: return "Not Found";
    case 405: return "Method Not Allowed";
    case 413: return "Payload Too Large";
    case 415: return "Unsupported Media Type";
    case 500: return "Internal Server Error";
    case 503: return "Service Unavailable";
    default: return "Error";
  }
}

nlohmann::json percentiles_json(const Percentiles& p) {
  return {{"p50", p.p50_us}, {"p99", p.p99_us}, {"p999", p.p999_us}, {"max", p.max_us}};
}

}  // namespace

PanelAddress parse_panel_address(std::string_view text, bool allow_remote) {
  const auto colon = text.rfind(':');
  const auto bad = [&](const std::string& why) {
    return std::invalid_argument("--panel '" + std::string(text) + "': " + why +
                                 "; expected HOST:PORT, e.g. 127.0.0.1:8080 (port 0: any free)");
  };
  if (colon == std::string_view::npos || colon == 0) throw bad("no port");
  PanelAddress address;
  address.host = std::string(text.substr(0, colon));
  const std::string port_text(text.substr(colon + 1));
  if (port_text.empty() || port_text.size() > 5 ||
      port_text.find_first_not_of("0123456789") != std::string::npos ||
      std::stoi(port_text) > 65535) {
    throw bad("the port must be an integer in [0, 65535]");
  }
  address.port = std::stoi(port_text);
  int parts = 0;
  std::stringstream octets(address.host);
  std::string octet;
  while (std::getline(octets, octet, '.')) {
    ++parts;
    if (octet.empty() || octet.size() > 3 || octet.find_first_not_of("0123456789") != std::string::npos ||
        std::stoi(octet) > 255) {
      throw bad("the host must be an IPv4 address");
    }
  }
  if (parts != 4) throw bad("the host must be an IPv4 address");
  if (address.host != "127.0.0.1" && !allow_remote) {
    throw bad("the panel binds loopback (127.0.0.1) only; another address needs "
              "--panel-allow-remote (anyone who can reach it and has the token can stop the "
              "loop and change its gains)");
  }
  return address;
}

/// Shared by civetweb's worker threads (requests, WebSocket callbacks) and the push thread.
struct PanelServer::State {
  PanelServer& owner;
  std::optional<SessionView> view;  ///< the controller side (run --panel)
  const PlantFeed* plant = nullptr;  ///< or the plant side (plant-server --panel)
  std::string page;
  std::string dygraph_js;
  std::string dygraph_css;
  std::vector<std::string> allowed_hosts;  ///< Host header values of this server
  mg_context* context = nullptr;

  struct Client {
    mg_connection* connection = nullptr;
    bool greeted = false;
  };
  std::mutex clients_mutex;
  std::condition_variable client_arrived;
  std::vector<Client> clients;
  int reserved = 0;  ///< accepted at connect, counted until closed

  // The push thread's own data.
  std::deque<nlohmann::json> history;  ///< sample rows of the last history_s
  nlohmann::json events = nlohmann::json::array();  ///< the last kHelloEvents event rows
  std::size_t events_seen = 0;
  LinkCounters last_link;
  std::uint32_t last_stale_ticks = 0;
  std::int64_t last_plant_tick = -1;      ///< plant: the tick of the last scope row
  std::uint64_t last_plant_sessions = 0;  ///< plant: sessions begun at the last push
  std::uint8_t last_plant_state = 0;      ///< plant: PlantSessionState at the last push
  std::mutex latest_mutex;
  std::string latest_stats;  ///< the last push's statistics, for GET /state.json
  std::thread pusher;
  std::mutex wake_mutex;
  std::condition_variable wake;
  bool stopping = false;
  std::mutex actions_mutex;
  std::condition_variable action_finished;
  int actions_in_flight = 0;
  bool closing = false;  ///< stop() began: new actions are refused (503)

  State(PanelServer& o, const SessionView& v) : owner(o), view(v) {}
  State(PanelServer& o, const PlantFeed& f) : owner(o), plant(&f) {}

  bool host_allowed(std::string_view host) const {
    for (const auto& h : allowed_hosts) {
      if (host == h) return true;
    }
    return false;
  }
  /// Same origin: the Host header names this server and an Origin header (browsers send one
  /// with every POST and WebSocket) names it too.
  bool same_origin(const mg_connection* conn) const {
    const std::string_view host = header_or_empty(conn, "Host");
    if (!host_allowed(host)) return false;
    const std::string_view origin = header_or_empty(conn, "Origin");
    return origin.empty() || origin == "http://" + std::string(host);
  }
  /// 0: the token is right; else the status to refuse with (401 none, 403 wrong).
  int token_status(std::string_view given) const {
    if (given.empty()) return 401;
    return same_token(given, owner.token_) ? 0 : 403;
  }

  void refuse() { owner.refused_.fetch_add(1, std::memory_order_relaxed); }

  std::string event_text(const LogEvent& e) const {
    switch (e.kind) {
      case EventKind::kFaultLatched: return "fault latched: " + std::string(reason_name(e.code));
      case EventKind::kFaultCleared: return "fault cleared";
      case EventKind::kGainsApplied: return "gains #" + std::to_string(e.code) + " applied";
      case EventKind::kGainsRefused:
        return "gains #" + std::to_string(e.code) + " refused by the running controller";
      case EventKind::kFaultInjected:
      case EventKind::kFaultInjectionEnded: {
        const std::string name =
            e.code < view->faults.size() ? view->faults[e.code].name : std::to_string(e.code);
        return "injected fault '" + name +
               (e.kind == EventKind::kFaultInjected ? "' started" : "' ended");
      }
      case EventKind::kStopRequested:
        return "stop: " + std::string(stop_reason_name(static_cast<StopReason>(e.code)));
      case EventKind::kOverrun:
        return "overrun" + (e.detail > 0 ? " (" + std::to_string(e.detail) + " ticks skipped)"
                                         : std::string());
      case EventKind::kLoopStarted: return "loop started";
      case EventKind::kAppliedVoltage: return {};
    }
    return {};
  }
  static std::string_view event_kind(EventKind kind) {
    switch (kind) {
      case EventKind::kFaultLatched: return "fault_latched";
      case EventKind::kFaultCleared: return "fault_cleared";
      case EventKind::kGainsApplied: return "gains_applied";
      case EventKind::kGainsRefused: return "gains_refused";
      case EventKind::kFaultInjected: return "fault_injected";
      case EventKind::kFaultInjectionEnded: return "fault_injection_ended";
      case EventKind::kStopRequested: return "stop";
      case EventKind::kOverrun: return "overrun";
      case EventKind::kLoopStarted: return "loop_started";
      case EventKind::kAppliedVoltage: return "applied_voltage";
    }
    return "unknown";
  }

  nlohmann::json sample_row(const LogRecord& r) const {
    const double p1 = r.measurement.pressure1_Pa;
    const double p2 = r.measurement.pressure2_Pa;
    return nlohmann::json::array({r.tick, static_cast<double>(r.tick) * view->period_s,
                                  r.reference.position_m, r.measurement.position_m,
                                  r.reference.position_m - r.measurement.position_m, r.command_V,
                                  r.written_V, r.applied_V, p1, p2, p1 - p2});
  }

  nlohmann::json statistics() const {
    const RunStatistics s = view->writer.statistics();
    const LoopControl& c = view->control;
    const auto state = static_cast<SupervisorState>(c.supervisor_state.load(std::memory_order_relaxed));
    const std::uint32_t reason = c.supervisor_reason.load(std::memory_order_relaxed);
    const std::int64_t ticks = c.ticks.load(std::memory_order_relaxed);
    return {{"ticks", ticks},
            {"time_s", static_cast<double>(ticks) * view->period_s},
            {"overruns", c.overruns.load(std::memory_order_relaxed)},
            {"records_lost", c.records_lost.load(std::memory_order_relaxed)},
            {"dropped_samples", c.dropped_samples.load(std::memory_order_relaxed)},
            {"records_written", s.records_written},
            {"wakeup_latency_us", percentiles_json(s.wakeup_latency)},
            {"period_jitter_us", percentiles_json(s.period_jitter)},
            {"tet_us", percentiles_json(s.tet)},
            {"controller_tet_us", percentiles_json(s.controller_tet)},
            {"supervisor",
             {{"state", std::string(state_name(state))},
              {"reason", reason == 0 ? std::string() : std::string(reason_name(reason))},
              {"fault_tick", c.fault_tick.load(std::memory_order_relaxed)}}},
            {"link",
             {{"sent", last_link.sent},
              {"received", last_link.received},
              {"lost", last_link.lost},
              {"late", last_link.late},
              {"stale_reads", last_link.stale_reads},
              {"stale_ticks", last_stale_ticks},
              {"rejected",
               last_link.rejected_authentication + last_link.rejected_replay +
                   last_link.rejected_reorder + last_link.rejected_malformed},
              {"round_trip_us", last_link.round_trip_ns < 0
                                    ? nlohmann::json(nullptr)
                                    : nlohmann::json(static_cast<double>(last_link.round_trip_ns) * 1e-3)}}}};
  }

  /// One push: drains the tap and the new events, sends hello to new clients and the update
  /// to the others.
  void push_once() {
    nlohmann::json fresh = nlohmann::json::array();
    nlohmann::json new_events = nlohmann::json::array();
    const auto add = [&](nlohmann::json row) {
      new_events.push_back(row);
      events.push_back(std::move(row));
      if (events.size() > kHelloEvents) events.erase(events.begin());
    };
    if (plant != nullptr) {
      collect_plant(fresh, add);
    } else {
      collect_session(fresh, add);
    }
    const nlohmann::json stats = plant != nullptr ? plant_statistics() : statistics();
    {
      std::lock_guard lock(latest_mutex);
      latest_stats = stats.dump();
    }
    send(fresh, new_events, stats);
  }

  /// The plant side's statistics: its session, its state and the link's counters.
  nlohmann::json plant_statistics() const {
    constexpr auto relaxed = std::memory_order_relaxed;
    const PlantFeed& f = *plant;
    const std::uint32_t ip = f.peer_ipv4.load(relaxed);
    const std::int64_t tick = f.tick.load(relaxed);
    const double p1 = f.pressure1_Pa.load(relaxed);
    const double p2 = f.pressure2_Pa.load(relaxed);
    const std::string peer = ip == 0 ? std::string()
                                     : std::to_string(ip >> 24) + "." + std::to_string((ip >> 16) & 0xff) +
                                           "." + std::to_string((ip >> 8) & 0xff) + "." +
                                           std::to_string(ip & 0xff) + ":" +
                                           std::to_string(f.peer_port.load(relaxed));
    return {{"ticks", tick},
            {"time_s", static_cast<double>(tick) * f.period_s},
            {"session",
             {{"state", plant_session_state_name(
                            static_cast<PlantSessionState>(f.session_state.load(relaxed)))},
              {"peer", peer},
              {"sessions", f.sessions.load(relaxed)},
              {"period_count", f.period_count.load(relaxed)}}},
            {"plant",
             {{"position_m", f.position_m.load(relaxed)},
              {"velocity_m_per_s", f.velocity_m_per_s.load(relaxed)},
              {"pressure1_Pa", p1},
              {"pressure2_Pa", p2},
              {"load_pressure_Pa", p1 - p2},
              {"applied_voltage_V", f.applied_voltage_V.load(relaxed)},
              {"load_force_N", f.load_force_N.load(relaxed)}}},
            {"link",
             {{"received", f.packets_received.load(relaxed)},
              {"sent", f.packets_sent.load(relaxed)},
              {"rejected", f.packets_rejected.load(relaxed)},
              {"dropped", f.packets_dropped.load(relaxed)},
              {"late", f.commands_late.load(relaxed)},
              {"commands_applied", f.commands_applied.load(relaxed)},
              {"periods_without_command", f.periods_without_command.load(relaxed)},
              {"periods_stepped", f.periods_stepped.load(relaxed)},
              {"plant_stops", f.plant_stops.load(relaxed)}}}};
  }

  /// The plant side: one scope row per push when the plant moved on (rows [tick, t_s,
  /// position_m, velocity_m_per_s, applied_V, pressure1_Pa, pressure2_Pa, load_pressure_Pa,
  /// load_force_N]), an event when its session changes state.
  template <class Add>
  void collect_plant(nlohmann::json& fresh, const Add& add) {
    constexpr auto relaxed = std::memory_order_relaxed;
    const PlantFeed& f = *plant;
    const std::uint64_t sessions = f.sessions.load(relaxed);
    const auto state = f.session_state.load(relaxed);
    const std::int64_t tick = f.tick.load(relaxed);
    if (sessions != last_plant_sessions) {
      history.clear();  // a new session starts its ticks at 0
      last_plant_tick = -1;
    }
    if (state != last_plant_state || sessions != last_plant_sessions) {
      add({{"tick", tick},
           {"kind", "session"},
           {"code", state},
           {"text", "session " + std::to_string(sessions) + ": " +
                        plant_session_state_name(static_cast<PlantSessionState>(state))}});
      last_plant_state = state;
      last_plant_sessions = sessions;
    }
    if (tick == last_plant_tick || sessions == 0) return;
    last_plant_tick = tick;
    const double p1 = f.pressure1_Pa.load(relaxed);
    const double p2 = f.pressure2_Pa.load(relaxed);
    nlohmann::json row = nlohmann::json::array(
        {tick, static_cast<double>(tick) * f.period_s, f.position_m.load(relaxed),
         f.velocity_m_per_s.load(relaxed), f.applied_voltage_V.load(relaxed), p1, p2, p1 - p2,
         f.load_force_N.load(relaxed)});
    fresh.push_back(row);
    history.push_back(std::move(row));
    trim_history();
  }

  void trim_history() {
    if (!history.empty()) {
      const double newest = history.back()[1].get<double>();
      while (history.front()[1].get<double>() < newest - owner.options_.history_s) history.pop_front();
    }
  }

  /// The controller side: the tap's records and the writer's events.
  template <class Add>
  void collect_session(nlohmann::json& fresh, const Add& add) {
    LogRecord record;
    while (view->scope.try_pop(record)) {
      nlohmann::json row = sample_row(record);
      fresh.push_back(row);
      history.push_back(std::move(row));
      last_link = record.link;
      last_stale_ticks = record.stale_ticks;
    }
    trim_history();
    // Every event, except that the overruns of one push become one line (a loaded host can
    // overrun thousands of times; the count is in the statistics): a latch or a gain change
    // is never crowded out.
    std::int64_t overruns = 0, first_overrun = -1, last_overrun = -1;
    for (const LogEvent& e : view->writer.events_since(events_seen)) {
      ++events_seen;
      if (e.kind == EventKind::kOverrun) {
        if (overruns++ == 0) first_overrun = e.tick;
        last_overrun = e.tick;
        continue;
      }
      const std::string text = event_text(e);
      if (text.empty()) continue;
      add({{"tick", e.tick}, {"kind", event_kind(e.kind)}, {"code", e.code}, {"text", text}});
    }
    if (overruns > 0) {
      add({{"tick", first_overrun},
           {"kind", "overrun"},
           {"code", 0},
           {"text", overruns == 1 ? std::string("overrun")
                                  : std::to_string(overruns) + " overruns, ticks " +
                                        std::to_string(first_overrun) + ".." +
                                        std::to_string(last_overrun)}});
    }
  }

  /// Sends hello to new clients and the update to the others.
  void send(const nlohmann::json& fresh, const nlohmann::json& new_events,
            const nlohmann::json& stats) {
    std::string update;
    std::string hello;
    std::lock_guard lock(clients_mutex);
    for (Client& client : clients) {
      const std::string* text = nullptr;
      if (!client.greeted) {
        if (hello.empty()) {
          nlohmann::json h{{"type", "hello"},
                           {"description", owner.options_.description},
                           {"samples", nlohmann::json(history)},
                           {"events", events},
                           {"stats", stats}};
          hello = h.dump();
        }
        text = &hello;
        client.greeted = true;
      } else {
        if (update.empty()) {
          update = nlohmann::json{{"type", "update"}, {"samples", fresh}, {"events", new_events},
                                  {"stats", stats}}
                       .dump();
        }
        text = &update;
      }
      (void)mg_websocket_write(client.connection, MG_WEBSOCKET_OPCODE_TEXT, text->data(),
                               text->size());
    }
  }

  void push_loop() {
    const auto interval = std::chrono::duration<double>(1.0 / owner.options_.push_rate_Hz);
    auto next = std::chrono::steady_clock::now();
    std::unique_lock lock(wake_mutex);
    while (!stopping) {
      lock.unlock();
      push_once();
      lock.lock();
      const auto step = std::chrono::duration_cast<std::chrono::steady_clock::duration>(interval);
      next += step;
      // An absolute schedule keeps the rate through short delays; after a long one (more than
      // kMaxCatchUpPushes behind) it starts afresh rather than burst.
      const auto now = std::chrono::steady_clock::now();
      if (now - next > kMaxCatchUpPushes * step) next = now;
      wake.wait_until(lock, next, [this] { return stopping; });
    }
    lock.unlock();
    push_once();  // the end of the run reaches the page
  }

  // --- HTTP ---
  static int reply(mg_connection* conn, int status, std::string_view type, std::string_view body,
                   const char* extra_headers = "") {
    // Formatted here, not by mg_printf: civetweb's worker threads have small stacks, and its
    // printf path overflowed one under AddressSanitizer.
    const std::string head = fmt::format(
        "HTTP/1.1 {} {}\r\n"
        "Content-Type: {}\r\n"
        "Content-Length: {}\r\n"
        "Cache-Control: no-store\r\n"
        "X-Content-Type-Options: nosniff\r\n"
        "X-Frame-Options: DENY\r\n"
        "Referrer-Policy: no-referrer\r\n"
        "Content-Security-Policy: default-src 'self'; script-src 'self' 'unsafe-inline'; "
        "style-src 'self' 'unsafe-inline'; connect-src 'self'; img-src 'self' data:\r\n"
        "{}"
        "Connection: close\r\n\r\n",
        status, status_text(status), type, body.size(), extra_headers);
    mg_write(conn, head.data(), head.size());
    mg_write(conn, body.data(), body.size());
    return status;
  }
  int refuse_with(mg_connection* conn, int status, const std::string& why,
                  const char* extra_headers = "") {
    refuse();
    return reply(conn, status, "application/json",
                 nlohmann::json{{"ok", false}, {"message", why}}.dump(), extra_headers);
  }

  /// Counts an action from its first byte read to its reply sent (stop() waits for none left).
  struct ActionInFlight {
    State& state;
    bool admitted = false;
    explicit ActionInFlight(State& s) : state(s) {
      std::lock_guard lock(state.actions_mutex);
      admitted = !state.closing;
      if (admitted) ++state.actions_in_flight;
    }
    ~ActionInFlight() {
      if (!admitted) return;
      {
        std::lock_guard lock(state.actions_mutex);
        --state.actions_in_flight;
      }
      state.action_finished.notify_all();
    }
  };

  int handle_action(mg_connection* conn, const mg_request_info& info, std::string_view action) {
    const ActionInFlight in_flight(*this);
    if (!in_flight.admitted) return refuse_with(conn, 503, "the session is ending");
    if (std::strcmp(info.request_method, "POST") != 0) {
      return refuse_with(conn, 405, "actions are POST requests", "Allow: POST\r\n");
    }
    if (const int status = token_status(header_or_empty(conn, "X-Hydrosteer-Token"))) {
      return refuse_with(conn, status, status == 401 ? "the X-Hydrosteer-Token header is missing"
                                                     : "wrong token");
    }
    if (!same_origin(conn)) return refuse_with(conn, 403, "cross-origin request refused");
    if (plant != nullptr) {
      return refuse_with(conn, 404,
                         "the plant side's panel has no actions (it only shows the plant and the "
                         "link; stop plant-server with SIGINT or SIGTERM)");
    }
    if (header_or_empty(conn, "Content-Type").substr(0, 16) != "application/json") {
      return refuse_with(conn, 415, "the body must be application/json");
    }
    if (info.content_length < 0 || info.content_length > kMaxPostBytes) {
      return refuse_with(conn, 413, "the body must have a Content-Length of at most 64 KiB");
    }
    std::string body(static_cast<std::size_t>(info.content_length), '\0');
    std::size_t got = 0;
    while (got < body.size()) {
      const int n = mg_read(conn, body.data() + got, body.size() - got);
      if (n <= 0) break;
      got += static_cast<std::size_t>(n);
    }
    if (got != body.size()) return refuse_with(conn, 400, "the body ended early");
    const nlohmann::json request = nlohmann::json::parse(body, nullptr, false);
    if (!request.is_object()) return refuse_with(conn, 400, "the body is not a JSON object");
    nlohmann::json line{{"command", std::string(action)}};
    if (action == "set-gains") {
      if (!request.contains("text") || !request["text"].is_string()) {
        return refuse_with(conn, 400, "set-gains needs {\"text\": \"<the gains JSON>\"}");
      }
      line["source"] = "panel";
      line["text"] = request["text"];
    } else if (action == "trigger-fault") {
      if (!request.contains("fault") || !request["fault"].is_string()) {
        return refuse_with(conn, 400, "trigger-fault needs {\"fault\": \"NAME\"}");
      }
      line["fault"] = request["fault"];
    } else if (action != "clear-fault" && action != "stop") {
      return refuse_with(conn, 404,
                         "unknown action; valid: set-gains, clear-fault, stop, trigger-fault");
    }
    // The session's handler parses and validates (gains JSON, the assembly's checks): deeper
    // than civetweb's small worker stacks allow (one overflowed under AddressSanitizer), so it
    // runs on a thread of its own with the default stack while this one waits.
    const std::string text = line.dump();
    std::string answer;
    bool failed = false;
    std::thread worker([&] {
      try {
        answer = view->request(text);
      } catch (const std::exception& e) {
        failed = true;
        answer = e.what();
      }
    });
    worker.join();
    if (failed) return refuse_with(conn, 500, answer);
    return reply(conn, 200, "application/json", answer);
  }

  int handle(mg_connection* conn) {
    const mg_request_info& info = *mg_get_request_info(conn);
    const std::string_view uri = info.local_uri == nullptr ? "" : info.local_uri;
    if (uri.substr(0, 5) == "/api/") return handle_action(conn, info, uri.substr(5));
    if (std::strcmp(info.request_method, "GET") != 0) {
      return refuse_with(conn, 405, "only GET here; actions are POST /api/...", "Allow: GET\r\n");
    }
    if (const int status = token_status(query_value(info.query_string, "token"))) {
      return refuse_with(conn, status, status == 401 ? "the page needs ?token=..." : "wrong token");
    }
    if (!host_allowed(header_or_empty(conn, "Host"))) {
      return refuse_with(conn, 403, "unexpected Host header");
    }
    if (uri == "/") return reply(conn, 200, "text/html; charset=utf-8", page);
    if (uri == "/state.json") {
      std::string text;
      {
        std::lock_guard lock(latest_mutex);
        text = latest_stats;
      }
      return reply(conn, 200, "application/json", text.empty() ? "{}" : text);
    }
    if (uri == "/dygraph.min.js") return reply(conn, 200, "text/javascript", dygraph_js);
    if (uri == "/dygraph.min.css") return reply(conn, 200, "text/css", dygraph_css);
    return refuse_with(conn, 404, "no such page");
  }

  // --- WebSocket ---
  static int marker;  ///< user data of an accepted connection (its slot is counted)
  int ws_connect(const mg_connection* conn) {
    const mg_request_info& info = *mg_get_request_info(conn);
    if (token_status(query_value(info.query_string, "token")) != 0 || !same_origin(conn)) {
      refuse();
      return 1;
    }
    std::lock_guard lock(clients_mutex);
    if (reserved >= owner.options_.max_clients) {
      refuse();
      return 1;
    }
    ++reserved;
    mg_set_user_connection_data(conn, &marker);
    return 0;
  }
  void ws_ready(mg_connection* conn) {
    {
      std::lock_guard lock(clients_mutex);
      clients.push_back({conn, false});
    }
    client_arrived.notify_all();
  }
  int ws_data(int bits, const char* data, std::size_t size) {
    const int opcode = bits & 0x0f;
    if (opcode == MG_WEBSOCKET_OPCODE_CONNECTION_CLOSE) return 0;
    constexpr int kReservedBits = 0x70;  // RSV1-3: no extension was negotiated
    if ((bits & kReservedBits) != 0) {
      refuse();
      return 0;
    }
    if (opcode == MG_WEBSOCKET_OPCODE_PONG || opcode == MG_WEBSOCKET_OPCODE_PING) return 1;
    if (opcode == MG_WEBSOCKET_OPCODE_TEXT && size <= kMaxClientMessageBytes) {
      const nlohmann::json message = nlohmann::json::parse(data, data + size, nullptr, false);
      if (message.is_object() && message.value("type", "") == "ping") return 1;
    }
    refuse();  // malformed, oversized or unexpected: this connection closes, nothing else
    return 0;
  }
  void ws_close(const mg_connection* conn) {
    std::lock_guard lock(clients_mutex);
    if (mg_get_user_connection_data(conn) == &marker) --reserved;
    std::erase_if(clients, [conn](const Client& c) { return c.connection == conn; });
  }
};

int PanelServer::State::marker = 0;

PanelServer::PanelServer(PanelOptions options) : options_(std::move(options)) {
  if (options_.max_clients < 1 || options_.max_clients > 64) {
    throw std::invalid_argument("panel: max_clients must lie in [1, 64]");
  }
  if (!(options_.push_rate_Hz >= 1.0 && options_.push_rate_Hz <= 200.0)) {
    throw std::invalid_argument("panel: push_rate_Hz must lie in [1, 200]");
  }
  if (!(options_.scope_rate_Hz >= 1.0 && options_.scope_rate_Hz <= 2000.0)) {
    throw std::invalid_argument("panel: scope_rate_Hz must lie in [1, 2000]");
  }
  if (!(options_.wait_for_client_s >= 0.0 && options_.wait_for_client_s <= 3600.0)) {
    throw std::invalid_argument("panel: --panel-wait must lie in [0, 3600] s");
  }
  if (!(options_.history_s > 0.0 && options_.history_s <= 60.0)) {
    throw std::invalid_argument("panel: history_s must lie in (0, 60]");
  }
}

PanelServer::~PanelServer() { stop(); }

std::string PanelServer::url() const {
  return "http://" + options_.address.host + ":" + std::to_string(port_) + "/?token=" + token_;
}

void PanelServer::start(const SessionView& view) { serve(std::make_unique<State>(*this, view)); }

void PanelServer::start(const PlantFeed& feed) { serve(std::make_unique<State>(*this, feed)); }

void PanelServer::serve(std::unique_ptr<State> state) {
  const std::filesystem::path dygraphs(kDygraphsDir);
  state->dygraph_js = read_file(dygraphs / "dygraph.min.js");
  state->dygraph_css = read_file(dygraphs / "dygraph.min.css");
  token_ = hex_token();
  std::string page(panel_page_html());
  for (auto at = page.find("{{TOKEN}}"); at != std::string::npos; at = page.find("{{TOKEN}}")) {
    page.replace(at, 9, token_);
  }
  state->page = std::move(page);

  static std::once_flag library_once;
  std::call_once(library_once, [] { mg_init_library(0); });
  const std::string listen = options_.address.host + ":" + std::to_string(options_.address.port);
  const std::string threads = std::to_string(options_.max_clients + kHttpWorkersBeyondClients);
  const char* civet_options[] = {"listening_ports", listen.c_str(),
                                 "num_threads", threads.c_str(),
                                 "request_timeout_ms", "10000",
                                 "websocket_timeout_ms", "30000",
                                 "max_request_size", "16384",
                                 "enable_keep_alive", "no",
                                 "enable_directory_listing", "no",
                                 "access_control_allow_origin", "",
                                 "access_control_allow_methods", "",
                                 "access_control_allow_headers", "",
                                 nullptr};
  mg_callbacks callbacks{};
  callbacks.log_message = [](const mg_connection*, const char*) { return 1; };  // quiet
  mg_init_data init{&callbacks, state.get(), civet_options};
  mg_error_data error{};
  char error_text[256] = "";
  error.text = error_text;
  error.text_buffer_size = sizeof(error_text);
  state->context = mg_start2(&init, &error);
  if (state->context == nullptr) {
    throw std::runtime_error("panel: cannot listen on " + listen + ": " + error_text);
  }
  mg_server_port ports[1]{};
  if (mg_get_server_ports(state->context, 1, ports) < 1) {
    mg_stop(state->context);
    throw std::runtime_error("panel: no listening port on " + listen);
  }
  port_ = ports[0].port;
  const std::string host_port = ":" + std::to_string(port_);
  state->allowed_hosts = {options_.address.host + host_port, "localhost" + host_port};
  mg_set_request_handler(
      state->context, "/",
      [](mg_connection* conn, void* data) { return static_cast<State*>(data)->handle(conn); },
      state.get());
  mg_set_websocket_handler(
      state->context, "/ws",
      [](const mg_connection* conn, void* data) { return static_cast<State*>(data)->ws_connect(conn); },
      [](mg_connection* conn, void* data) { static_cast<State*>(data)->ws_ready(conn); },
      [](mg_connection*, int bits, char* text, std::size_t size, void* data) {
        return static_cast<State*>(data)->ws_data(bits, text, size);
      },
      [](const mg_connection* conn, void* data) { static_cast<State*>(data)->ws_close(conn); },
      state.get());
  try {
    if (!options_.token_file.empty()) write_token_file(options_.token_file, token_);
  } catch (...) {
    mg_stop(state->context);
    throw;
  }
  State* s = state.get();
  s->pusher = std::thread([s] { s->push_loop(); });
  state_ = std::move(state);
  if (options_.on_listening) {
    options_.on_listening("panel      " + url() +
                          (options_.token_file.empty()
                               ? std::string()
                               : " (token also in " + options_.token_file.string() + ", mode 0600)"));
  }
  if (options_.wait_for_client_s > 0.0) {
    std::unique_lock lock(s->clients_mutex);
    (void)s->client_arrived.wait_for(lock, std::chrono::duration<double>(options_.wait_for_client_s),
                                     [s] { return !s->clients.empty(); });
  }
}

void PanelServer::stop() noexcept {
  if (!state_) return;
  {
    std::lock_guard lock(state_->wake_mutex);
    state_->stopping = true;
  }
  state_->wake.notify_all();
  if (state_->pusher.joinable()) state_->pusher.join();
  {
    std::unique_lock lock(state_->actions_mutex);
    state_->closing = true;
    (void)state_->action_finished.wait_for(lock, kActionDrainTimeout,
                                           [this] { return state_->actions_in_flight == 0; });
  }
  mg_stop(state_->context);  // closes the connections, joins civetweb's threads
  if (!options_.token_file.empty()) {
    std::error_code ec;
    std::filesystem::remove(options_.token_file, ec);  // the token dies with the run
  }
  state_.reset();
}

}  // namespace hydrosteer::rt
