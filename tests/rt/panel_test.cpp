// The browser panel's server rules (rt/panel.hpp), against a real session on the sim backend,
// over loopback TCP with a minimal client written here: the token (none 401, wrong 403, the
// 0600 file), loopback by default, actions only as same-origin POST with the token, the
// WebSocket stream (>= 20 updates a second), and that 1000 malformed WebSocket frames and 100
// concurrent connection attempts leave the loop's tick count and its log intact. The on-demand
// fault trigger the panel's button uses allocates nothing on the tick. The plant side's panel
// (plant-server --panel) against a lockstep HIL session on loopback: the same rules, the
// plant's values move, its counters match the session's, and it has no actions.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "hydrosteer/control/pid.hpp"
#include "hydrosteer/control/proportional.hpp"
#include "hydrosteer/rt/hil_backend.hpp"
#include "hydrosteer/rt/panel.hpp"
#include "hydrosteer/rt/plant_server.hpp"
#include "hydrosteer/rt/session.hpp"
#include "hydrosteer/rt/sim_backend.hpp"
#include "rt_test_support.hpp"
#include "support/allocation_counter.hpp"

namespace hydrosteer::rt {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

// --- a minimal loopback client (test only) ---

int connect_loopback(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  timeval timeout{5, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &timeout, sizeof(timeout));
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

void send_all(int fd, std::string_view data) {
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::send(fd, data.data() + done, data.size() - done, MSG_NOSIGNAL);
    if (n <= 0) return;
    done += static_cast<std::size_t>(n);
  }
}

/// Reads until the peer closes (or 5 s pass without data).
std::string read_all(int fd) {
  std::string text;
  char buffer[8192];
  for (;;) {
    const ssize_t n = ::recv(fd, buffer, sizeof(buffer), 0);
    if (n <= 0) break;
    text.append(buffer, static_cast<std::size_t>(n));
  }
  return text;
}

struct HttpReply {
  int status = 0;
  std::string head;
  std::string body;
};

HttpReply http(int port, const std::string& method, const std::string& target,
               const std::string& headers = "", const std::string& body = "") {
  const int fd = connect_loopback(port);
  if (fd < 0) return {};
  std::string request = method + " " + target + " HTTP/1.1\r\nHost: 127.0.0.1:" +
                        std::to_string(port) + "\r\n" + headers;
  if (!body.empty() || method == "POST") {
    request += "Content-Length: " + std::to_string(body.size()) + "\r\n";
  }
  request += "Connection: close\r\n\r\n" + body;
  send_all(fd, request);
  const std::string text = read_all(fd);
  ::close(fd);
  HttpReply reply;
  if (text.size() > 12) reply.status = std::atoi(text.substr(9, 3).c_str());
  const auto end = text.find("\r\n\r\n");
  reply.head = text.substr(0, end);
  if (end != std::string::npos) reply.body = text.substr(end + 4);
  return reply;
}

/// An open WebSocket (after the 101 handshake), or fd -1.
struct WebSocket {
  int fd = -1;
  int status = 0;
  std::string pending;  ///< bytes read past the handshake
};

WebSocket ws_open(int port, const std::string& token, const std::string& extra_headers = "") {
  WebSocket ws;
  ws.fd = connect_loopback(port);
  if (ws.fd < 0) return ws;
  send_all(ws.fd, "GET /ws?token=" + token + " HTTP/1.1\r\nHost: 127.0.0.1:" +
                      std::to_string(port) +
                      "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                      "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                      "Sec-WebSocket-Version: 13\r\n" +
                      extra_headers + "\r\n");
  std::string text;
  char buffer[4096];
  while (text.find("\r\n\r\n") == std::string::npos) {
    const ssize_t n = ::recv(ws.fd, buffer, sizeof(buffer), 0);
    if (n <= 0) break;
    text.append(buffer, static_cast<std::size_t>(n));
  }
  if (text.size() > 12) ws.status = std::atoi(text.substr(9, 3).c_str());
  if (const auto end = text.find("\r\n\r\n"); end != std::string::npos) {
    ws.pending = text.substr(end + 4);
  }
  if (ws.status != 101) {
    ::close(ws.fd);
    ws.fd = -1;
  }
  return ws;
}

/// One server-to-client text message (unmasked frames), or "" at EOF.
std::string ws_read(WebSocket& ws) {
  const auto need = [&](std::size_t n) {
    char buffer[65536];
    while (ws.pending.size() < n) {
      const ssize_t got = ::recv(ws.fd, buffer, sizeof(buffer), 0);
      if (got <= 0) return false;
      ws.pending.append(buffer, static_cast<std::size_t>(got));
    }
    return true;
  };
  for (;;) {
    if (!need(2)) return {};
    const auto b0 = static_cast<unsigned char>(ws.pending[0]);
    std::uint64_t length = static_cast<unsigned char>(ws.pending[1]) & 0x7fu;
    std::size_t header = 2;
    if (length == 126) {
      if (!need(4)) return {};
      length = (static_cast<std::uint64_t>(static_cast<unsigned char>(ws.pending[2])) << 8) |
               static_cast<unsigned char>(ws.pending[3]);
      header = 4;
    } else if (length == 127) {
      if (!need(10)) return {};
      length = 0;
      for (int i = 0; i < 8; ++i) {
        length = (length << 8) | static_cast<unsigned char>(ws.pending[2 + static_cast<std::size_t>(i)]);
      }
      header = 10;
    }
    if (!need(header + length)) return {};
    std::string payload = ws.pending.substr(header, length);
    ws.pending.erase(0, header + length);
    if ((b0 & 0x0f) == 0x1) return payload;
    if ((b0 & 0x0f) == 0x8) return {};
  }
}

/// A client frame: FIN + opcode, masked with a zero mask unless `masked` is false.
std::string frame(int opcode, std::string_view payload, bool masked = true, int rsv = 0) {
  std::string f;
  f += static_cast<char>(0x80 | (rsv << 4) | opcode);
  const char mask_bit = masked ? '\x80' : '\x00';
  if (payload.size() < 126) {
    f += static_cast<char>(mask_bit | static_cast<char>(payload.size()));
  } else {
    f += static_cast<char>(mask_bit | 126);
    f += static_cast<char>((payload.size() >> 8) & 0xff);
    f += static_cast<char>(payload.size() & 0xff);
  }
  if (masked) f += std::string(4, '\0');  // a zero mask leaves the payload as it is
  f += payload;
  return f;
}

// --- the session under test ---

/// A session on the sim backend with the panel attached, run on its own thread.
struct PanelRun {
  sim::Scenario scenario;
  testing::TempDir dir;
  SessionConfig config;
  std::shared_ptr<PanelServer> panel;
  std::unique_ptr<SimBackend> backend;
  std::unique_ptr<control::Pid> controller;
  LoopControl control;
  SessionResult result;
  std::thread loop;

  /// duration_s 0: until stopped.
  explicit PanelRun(double duration_s, int max_clients = 4) : scenario(testing::nominal_scenario(duration_s > 0 ? duration_s : 60.0)) {
    config = testing::session_for(scenario, dir.path());
    if (duration_s == 0.0) config.loop.last_tick = -1;
    config.supervisor.max_velocity_m_per_s = 0.0;  // the PID catches up after a clear
    config.faults.push_back({"nan", SensorNanFault{SensorChannel::kPosition}, 1.0e6, 0.05});
    config.validate_gains = [](const std::string& text, const std::string& source) -> control::ControllerConfig {
      const json j = json::parse(text);
      control::PidGains g;
      g.proportional_V_per_m = j.at("proportional_V_per_m").get<double>();
      if (!(g.proportional_V_per_m >= 0.0)) {
        throw std::invalid_argument(source + ": proportional_V_per_m must lie in [0, inf] V/m");
      }
      return g;
    };
    PanelOptions options;
    options.token_file = dir.path() / "panel.token";
    options.max_clients = max_clients;
    options.description = {{"backend", "sim"}, {"controller", "pid"}};
    panel = std::make_shared<PanelServer>(options);
    config.observer = panel;
    backend = std::make_unique<SimBackend>(testing::make_simulator(scenario));
    controller = std::make_unique<control::Pid>(control::PidGains{}, scenario.simulation.control_period_s);
    loop = std::thread([this] {
      result = run_session(*backend, *controller, testing::make_reference(scenario), config, control);
    });
    for (int i = 0; i < 500 && panel->port() == 0; ++i) std::this_thread::sleep_for(10ms);
    while (control.ticks.load() < 10) std::this_thread::sleep_for(5ms);
  }
  ~PanelRun() {
    control.request_stop(StopReason::kControlCommand);
    if (loop.joinable()) loop.join();
  }
  void join() { loop.join(); }
  [[nodiscard]] int port() const { return panel->port(); }
  [[nodiscard]] std::string token() const { return panel->token(); }
  [[nodiscard]] std::string post_headers(const std::string& token_value) const {
    return "X-Hydrosteer-Token: " + token_value + "\r\nContent-Type: application/json\r\nOrigin: http://127.0.0.1:" +
           std::to_string(port()) + "\r\n";
  }
};

TEST(PanelAddress, LoopbackByDefaultOtherAddressesOnlyWhenAllowed) {
  EXPECT_EQ(parse_panel_address("127.0.0.1:0", false).port, 0);
  EXPECT_EQ(parse_panel_address("127.0.0.1:8080", false).port, 8080);
  for (const char* remote : {"0.0.0.0:8080", "192.168.1.5:80", "10.0.0.1:0"}) {
    try {
      (void)parse_panel_address(remote, false);
      ADD_FAILURE() << remote << " accepted without --panel-allow-remote";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("--panel-allow-remote"), std::string::npos) << e.what();
    }
    EXPECT_EQ(parse_panel_address(remote, true).host, std::string(remote).substr(0, std::string(remote).find(':')));
  }
  for (const char* bad : {"", "8080", "127.0.0.1", "127.0.0.1:", "127.0.0.1:65536", "localhost:80",
                          "127.0.0:80", "127.0.0.256:80", "127.0.0.1:-1", "[::1]:80"}) {
    EXPECT_THROW((void)parse_panel_address(bad, true), std::invalid_argument) << bad;
  }
}

/// The listening socket of `port` in /proc/net/tcp: its local address (hex, network order as
/// the kernel prints it) or "".
std::string listening_address(int port) {
  std::ifstream tcp("/proc/net/tcp");
  std::string line;
  std::getline(tcp, line);
  char port_hex[8];
  std::snprintf(port_hex, sizeof(port_hex), "%04X", port);
  while (std::getline(tcp, line)) {
    std::istringstream fields(line);
    std::string slot, local, remote, state;
    fields >> slot >> local >> remote >> state;
    if (state == "0A" && local.substr(local.find(':') + 1) == port_hex) return local.substr(0, local.find(':'));
  }
  return {};
}

TEST(PanelServer, BindsLoopbackAndEveryRequestNeedsTheToken) {
  PanelRun run(0.0);
  ASSERT_GT(run.port(), 0);
  EXPECT_EQ(listening_address(run.port()), "0100007F");  // 127.0.0.1, nothing else
  // The token: 64 hex characters, in a 0600 file.
  const std::string token = run.token();
  EXPECT_EQ(token.size(), 64u);
  const auto file = run.dir.path() / "panel.token";
  struct stat st {};
  ASSERT_EQ(::stat(file.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  std::ifstream in(file);
  std::string stored;
  in >> stored;
  EXPECT_EQ(stored, token);
  const std::string wrong = std::string(64, '0');
  for (const char* path : {"/", "/dygraph.min.js", "/dygraph.min.css"}) {
    EXPECT_EQ(http(run.port(), "GET", path).status, 401) << path;
    EXPECT_EQ(http(run.port(), "GET", std::string(path) + "?token=" + wrong).status, 403) << path;
    EXPECT_EQ(http(run.port(), "GET", std::string(path) + "?token=" + token.substr(0, 63)).status, 403);
    const HttpReply ok = http(run.port(), "GET", std::string(path) + "?token=" + token);
    EXPECT_EQ(ok.status, 200) << path;
    EXPECT_EQ(ok.head.find("Access-Control"), std::string::npos) << ok.head;  // no CORS
  }
  EXPECT_NE(http(run.port(), "GET", "/?token=" + token).body.find("hydrosteer panel"), std::string::npos);
  // The WebSocket: no token or a wrong one, no connection.
  EXPECT_EQ(ws_open(run.port(), "").fd, -1);
  EXPECT_EQ(ws_open(run.port(), wrong).fd, -1);
  EXPECT_GT(run.panel->refused(), 10u);
  run.control.request_stop(StopReason::kControlCommand);
  run.join();
  EXPECT_FALSE(std::filesystem::exists(file));  // the token dies with the run
}

TEST(PanelServer, ActionsArePostWithTheTokenFromTheSameOrigin) {
  PanelRun run(0.0);
  const std::string token = run.token();
  const int port = run.port();
  // GET never acts (405), even with the token.
  EXPECT_EQ(http(port, "GET", "/api/stop?token=" + token).status, 405);
  EXPECT_EQ(http(port, "GET", "/api/clear-fault?token=" + token).status, 405);
  EXPECT_EQ(http(port, "POST", "/?token=" + token, run.post_headers(token), "{}").status, 405);
  // POST without the token, with a wrong one, from another origin, not JSON, too big.
  EXPECT_EQ(http(port, "POST", "/api/stop", "Content-Type: application/json\r\n", "{}").status, 401);
  EXPECT_EQ(http(port, "POST", "/api/stop", run.post_headers(std::string(64, 'f')), "{}").status, 403);
  EXPECT_EQ(http(port, "POST", "/api/stop",
                 "X-Hydrosteer-Token: " + token +
                     "\r\nContent-Type: application/json\r\nOrigin: http://evil.example\r\n",
                 "{}").status, 403);
  EXPECT_EQ(http(port, "POST", "/api/stop", "X-Hydrosteer-Token: " + token + "\r\nContent-Type: text/plain\r\n",
                 "{}").status, 415);
  EXPECT_EQ(http(port, "POST", "/api/set-gains", run.post_headers(token), std::string(70000, ' ')).status, 413);
  EXPECT_EQ(http(port, "POST", "/api/set-gains", run.post_headers(token), "not json").status, 400);
  EXPECT_EQ(http(port, "POST", "/api/fly", run.post_headers(token), "{}").status, 404);
  std::this_thread::sleep_for(100ms);
  EXPECT_FALSE(run.control.stop.load()) << "a refused request stopped the loop";
  // The ctl path: a refused gain says why, an accepted one is applied by the loop.
  const HttpReply bad = http(port, "POST", "/api/set-gains", run.post_headers(token),
                             json{{"text", R"({"proportional_V_per_m": -5})"}}.dump());
  EXPECT_EQ(bad.status, 200);
  EXPECT_FALSE(json::parse(bad.body)["ok"].get<bool>());
  EXPECT_NE(bad.body.find("proportional_V_per_m must lie in"), std::string::npos) << bad.body;
  const HttpReply good = http(port, "POST", "/api/set-gains", run.post_headers(token),
                              json{{"text", R"({"proportional_V_per_m": 3000})"}}.dump());
  EXPECT_TRUE(json::parse(good.body)["ok"].get<bool>()) << good.body;
  // The fault the run was started with, on demand; then cleared.
  const HttpReply injected = http(port, "POST", "/api/trigger-fault", run.post_headers(token),
                                  json{{"fault", "nan"}}.dump());
  EXPECT_TRUE(json::parse(injected.body)["ok"].get<bool>()) << injected.body;
  EXPECT_FALSE(json::parse(http(port, "POST", "/api/trigger-fault", run.post_headers(token),
                                json{{"fault", "nope"}}.dump()).body)["ok"].get<bool>());
  for (int i = 0; i < 400 && run.control.supervisor_state.load() == 0; ++i) std::this_thread::sleep_for(5ms);
  EXPECT_NE(run.control.supervisor_state.load(), 0u) << "the injected NaN did not latch";
  std::this_thread::sleep_for(100ms);  // the 50 ms fault is over
  EXPECT_TRUE(json::parse(http(port, "POST", "/api/clear-fault", run.post_headers(token), "{}").body)["ok"].get<bool>());
  for (int i = 0; i < 400 && run.control.supervisor_state.load() != 0; ++i) std::this_thread::sleep_for(5ms);
  EXPECT_EQ(run.control.supervisor_state.load(), 0u);
  EXPECT_EQ(http(port, "POST", "/api/stop", run.post_headers(token), "{}").status, 200);
  run.join();
  EXPECT_EQ(run.result.loop.stop_reason, StopReason::kControlCommand);
  EXPECT_EQ(run.controller->gains().proportional_V_per_m, 3000.0);
  ASSERT_EQ(run.result.gains.size(), 2u);
  EXPECT_NE(run.result.gains[0].outcome.find("rejected"), std::string::npos);
  EXPECT_EQ(run.result.gains[1].outcome, "applied");
  EXPECT_GT(run.result.gains[1].tick, 0);
  bool injected_event = false, latched = false;
  for (const auto& e : run.result.events) {
    injected_event |= e.kind == EventKind::kFaultInjected && e.code == 0;
    latched |= e.kind == EventKind::kFaultLatched && e.code == kReasonSensorNonFinite;
  }
  EXPECT_TRUE(injected_event);
  EXPECT_TRUE(latched);
}

// POST /api/stop ends the run and the run's end stops the panel: the stop's own reply used to
// race civetweb's shutdown, which drops every write, and the client saw the connection close
// unanswered (once in a CI run under ASan). Made deterministic here: the action's body is held
// back until stop() has begun, so stop() must wait for the action to reply before it shuts down.
TEST(PanelServer, AnActionInFlightWhenThePanelStopsStillGetsItsReply) {
  PanelRun run(0.0);
  const int fd = connect_loopback(run.port());
  ASSERT_GE(fd, 0);
  send_all(fd, "POST /api/clear-fault HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(run.port()) +
                   "\r\n" + run.post_headers(run.token()) +
                   "Content-Length: 2\r\nConnection: close\r\n\r\n");
  std::this_thread::sleep_for(300ms);  // the handler now waits in its read of the body
  std::atomic<bool> stopped{false};
  std::thread stopper([&] {
    run.panel->stop();
    stopped = true;
  });
  std::this_thread::sleep_for(300ms);
  EXPECT_FALSE(stopped.load()) << "stop() did not wait for the action in flight";
  send_all(fd, "{}");
  const std::string text = read_all(fd);
  ::close(fd);
  stopper.join();
  ASSERT_GT(text.size(), 12u) << "the action got no reply";
  EXPECT_EQ(text.substr(9, 3), "200") << text;
  EXPECT_NE(text.find("\"ok\":true"), std::string::npos) << text;
}

TEST(PanelServer, TheWebSocketStreamsTheScopeAtTwentyUpdatesASecondOrMore) {
  PanelRun run(0.0);
  WebSocket ws = ws_open(run.port(), run.token());
  ASSERT_NE(ws.fd, -1) << "status " << ws.status;
  const json hello = json::parse(ws_read(ws));
  EXPECT_EQ(hello["type"], "hello");
  EXPECT_EQ(hello["description"]["controller"], "pid");
  const auto start = std::chrono::steady_clock::now();
  int updates = 0;
  std::int64_t first_tick = -1, last_tick = -1;
  std::size_t samples = 0;
  while (std::chrono::steady_clock::now() - start < 2s) {
    const std::string text = ws_read(ws);
    ASSERT_FALSE(text.empty()) << "the stream ended";
    const json m = json::parse(text);
    ASSERT_EQ(m["type"], "update");
    ++updates;
    for (const auto& row : m["samples"]) {
      ASSERT_EQ(row.size(), 11u);
      if (first_tick < 0) first_tick = row[0].get<std::int64_t>();
      EXPECT_GT(row[0].get<std::int64_t>(), last_tick);  // in order, never repeated
      last_tick = row[0].get<std::int64_t>();
      ++samples;
    }
    EXPECT_TRUE(m["stats"].contains("tet_us"));
  }
  const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_GE(updates / elapsed_s, 20.0) << updates << " updates in " << elapsed_s << " s";
  // 100 samples a second of a 1 kHz loop: every 10th tick.
  EXPECT_GT(last_tick - first_tick, 1000);
  EXPECT_GT(samples, 150u);
  ::close(ws.fd);
}

TEST(PanelServer, MalformedFramesAndAConnectionStormLeaveTheLoopAndItsLogIntact) {
  constexpr double kDuration_s = 20.0;  // ends on its own: the tick count is known
  PanelRun run(kDuration_s, 4);
  const std::string token = run.token();
  const int port = run.port();
  const std::int64_t planned_ticks = run.config.loop.last_tick + 1;
  // 1000 malformed frames, each on an authenticated connection, in six kinds.
  const std::string kinds[] = {
      frame(0x1, "x", /*masked=*/false),               // a client frame must be masked
      frame(0x3, "reserved opcode"),                   // opcode 3 is reserved
      frame(0x1, "{{{{ not json"),                     // not the page's message
      frame(0x1, std::string(2000, 'a')),              // over the 1 KiB a client may send
      frame(0x1, "{\"type\":\"ping\"}", true, 0x7),    // RSV bits without an extension
      std::string("\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff", 14),  // 2^63 length
  };
  int malformed_sent = 0;
  int kept_open = 0;  ///< connections the server did not close within 2 s of a malformed frame
  for (int i = 0; i < 1000; ++i) {
    WebSocket ws = ws_open(port, token);
    if (ws.fd < 0) {  // all slots busy with connections the server has not yet seen close
      std::this_thread::sleep_for(5ms);
      --i;
      continue;
    }
    send_all(ws.fd, kinds[i % 6]);
    ++malformed_sent;
    // The server closes the connection: wait for it (at most 2 s; what it sent before is
    // discarded), then count a connection it kept open.
    timeval brief{0, 100000};
    ::setsockopt(ws.fd, SOL_SOCKET, SO_RCVTIMEO, &brief, sizeof(brief));
    const auto deadline = std::chrono::steady_clock::now() + 2s;
    bool closed = false;
    char sink[8192];
    while (!closed && std::chrono::steady_clock::now() < deadline) {
      const ssize_t n = ::recv(ws.fd, sink, sizeof(sink), 0);
      closed = n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK);
    }
    kept_open += closed ? 0 : 1;
    ::close(ws.fd);
  }
  EXPECT_EQ(malformed_sent, 1000);
  // Each kind closes its connection, except the 2^63-byte length, which civetweb waits on
  // until the client goes (its payload never comes): those are the only ones kept open.
  EXPECT_LE(kept_open, 167) << "a malformed frame other than the huge length kept its connection";
  // 100 concurrent connection attempts: never more than max_clients open at once.
  std::atomic<int> open_now{0}, most_open{0}, accepted{0}, refused{0};
  std::vector<std::thread> storm;
  for (int i = 0; i < 100; ++i) {
    storm.emplace_back([&, i] {
      WebSocket ws = ws_open(port, i % 10 == 9 ? std::string(64, '1') : token);  // a few bad tokens
      if (ws.fd < 0) {
        ++refused;
        return;
      }
      ++accepted;
      const int now = ++open_now;
      int seen = most_open.load();
      while (now > seen && !most_open.compare_exchange_weak(seen, now)) {
      }
      std::this_thread::sleep_for(200ms);
      --open_now;
      ::close(ws.fd);
    });
  }
  for (auto& t : storm) t.join();
  EXPECT_LE(most_open.load(), 4);
  EXPECT_GE(refused.load(), 10);
  EXPECT_EQ(accepted.load() + refused.load(), 100);
  // A well-behaved client still gets the stream.
  WebSocket good = ws_open(port, token);
  for (int i = 0; i < 200 && good.fd < 0; ++i) {
    std::this_thread::sleep_for(20ms);
    good = ws_open(port, token);
  }
  ASSERT_NE(good.fd, -1);
  EXPECT_EQ(json::parse(ws_read(good))["type"], "hello");
  ::close(good.fd);
  const std::int64_t ticks_when_done = run.control.ticks.load();
  ASSERT_LT(ticks_when_done, planned_ticks)
      << "the abuse outlasted the run: make the run longer, the test proves nothing otherwise";
  run.join();
  // The loop ran every tick to its planned end, and the log holds every one of them.
  EXPECT_EQ(run.result.loop.stop_reason, StopReason::kDurationReached);
  EXPECT_EQ(run.result.loop.ticks_run, planned_ticks);
  EXPECT_EQ(run.result.loop.records_lost, 0);
  EXPECT_TRUE(run.result.log_ok) << run.result.log_error;
  const LogContents log = read_log(run.config.log_file);
  ASSERT_EQ(static_cast<std::int64_t>(log.records.size()), planned_ticks);
  for (std::size_t i = 0; i < log.records.size(); ++i) {
    ASSERT_EQ(log.records[i].tick, static_cast<std::int64_t>(i));
  }
  EXPECT_EQ(run.result.stats.records_written, static_cast<std::uint64_t>(planned_ticks));
  // The three kinds the panel itself judges (not the page's JSON, too long, RSV bits) are
  // counted as refused (civetweb drops unmasked and impossible frames before the handler).
  EXPECT_GE(run.panel->refused(), 500u);
}

TEST(PanelFaultTrigger, AnOnDemandFaultStartsAtTheTickThatReadsItAndAllocatesNothing) {
  const sim::Scenario scenario = testing::nominal_scenario(0.4);
  const double period = scenario.simulation.control_period_s;
  SimBackend backend(testing::make_simulator(scenario));
  // Scheduled far beyond the run: only the trigger starts it (for its 50 ms, longer than the
  // supervisor's ride-through of bad samples: it latches, and the count covers that too).
  FaultInjector<SimBackend> hardware(
      backend, {{"nan", SensorNanFault{SensorChannel::kPosition}, 1.0e6, 0.05}}, period);
  LoopControl control;
  hardware.watch_triggers(control.fault_trigger);
  hardware.configure();
  hardware.activate();
  control::Proportional controller({}, period);
  SupervisorSettings relaxed;
  relaxed.max_stall_s = 1.0;
  Supervisor supervisor(relaxed, testing::plant_of(scenario), period, 0.0);
  SpscRing<LogRecord> records(1024);
  SpscRing<LogEvent> events(64);
  std::thread trigger([&] {
    while (control.ticks.load() < 100) std::this_thread::sleep_for(1ms);  // ends by tick 250
    control.fault_trigger.store((1u << 8) | 0u);
  });
  const sim::Reference reference = testing::make_reference(scenario);  // allocates: before
  LoopResult result;
  std::size_t allocations = 0;
  {
    hydrosteer::testing::AllocationScope scope;
    result = run_loop(hardware, controller, reference, supervisor,
                      LogSink{records, events}, control, {period, 400, OverrunPolicy::kContinue});
    allocations = scope.allocations();
  }
  trigger.join();
  hardware.deactivate();
  EXPECT_EQ(allocations, 0u);
  std::int64_t first = -1, last = -1;
  LogRecord r;
  while (records.try_pop(r)) {
    if (r.active_faults & 1u) {
      if (first < 0) first = r.tick;
      last = r.tick;
    }
  }
  ASSERT_GE(first, 100);
  ASSERT_LT(first, 350) << "the trigger thread came too late to see the whole window";
  EXPECT_EQ(last - first + 1, 50);  // 50 ms at 1 kHz
  EXPECT_EQ(result.supervisor_state, SupervisorState::kSafe);  // the NaN latched
}

/// GET /state.json with the token: the last push's statistics.
json plant_state(int port, const std::string& token) {
  const HttpReply reply = http(port, "GET", "/state.json?token=" + token);
  EXPECT_EQ(reply.status, 200) << reply.head;
  return json::parse(reply.body, nullptr, false);
}

/// plant_state once its "ticks" reads `ticks` and its session `state` (the push thread runs at
/// 30 Hz; a loaded host may delay it): bounded at 10 s, then the last reading.
json plant_state_at(int port, const std::string& token, std::int64_t ticks, const char* state) {
  json reading;
  for (int i = 0; i < 1000; ++i) {
    reading = plant_state(port, token);
    if (reading.is_object() && reading.contains("ticks") && reading.at("ticks") == ticks &&
        reading.at("session").at("state") == state) {
      break;
    }
    std::this_thread::sleep_for(10ms);
  }
  return reading;
}

TEST(PlantPanel, ShowsThePlantAndTheLinkOfALockstepSessionWithTheSameRulesAndNoActions) {
  const sim::Scenario scenario = testing::nominal_scenario(1.0);  // 1000 periods of 1 ms
  const double period = scenario.simulation.control_period_s;
  const std::int64_t periods = std::llround(scenario.simulation.duration_s / period);
  testing::TempDir dir;
  const PreSharedKey key = generate_key();
  sim::Simulator simulator = make_plant_simulator(scenario);
  PlantServer server(simulator, key, PlantServerOptions{parse_endpoint("127.0.0.1:0"), 2.0, 1, {}});
  PanelOptions options;
  options.token_file = dir.path() / "plant_panel.token";
  options.description = {{"side", "plant"}, {"scenario", scenario.name}, {"period_s", period}};
  PanelServer panel(options);
  panel.start(server.feed());
  const int port = panel.port();
  const std::string token = panel.token();
  ASSERT_GT(port, 0);
  EXPECT_EQ(listening_address(port), "0100007F");  // 127.0.0.1 only
  struct stat st {};
  ASSERT_EQ(::stat(options.token_file.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  std::atomic<bool> stop{false};
  std::thread serving([&] { server.serve(stop); });

  // The token: none 401, wrong 403, on the page, the state and the WebSocket.
  const std::string wrong(64, '0');
  for (const char* path : {"/", "/state.json"}) {
    EXPECT_EQ(http(port, "GET", path).status, 401) << path;
    EXPECT_EQ(http(port, "GET", std::string(path) + "?token=" + wrong).status, 403) << path;
  }
  EXPECT_EQ(ws_open(port, "").fd, -1);
  EXPECT_EQ(ws_open(port, wrong).fd, -1);
  const HttpReply page = http(port, "GET", "/?token=" + token);
  EXPECT_EQ(page.status, 200);
  EXPECT_NE(page.body.find("The plant side's panel has no actions"), std::string::npos);
  // POST only, with the token, and even then no action exists on the plant side.
  const std::string post_headers = "X-Hydrosteer-Token: " + token +
                                   "\r\nContent-Type: application/json\r\nOrigin: http://127.0.0.1:" +
                                   std::to_string(port) + "\r\n";
  EXPECT_EQ(http(port, "GET", "/api/stop?token=" + token).status, 405);
  EXPECT_EQ(http(port, "POST", "/api/stop", "Content-Type: application/json\r\n", "{}").status, 401);
  EXPECT_EQ(http(port, "POST", "/api/stop", post_headers, "{}").status, 404);
  EXPECT_EQ(http(port, "POST", "/api/stop",
                 "X-Hydrosteer-Token: " + token + "\r\nContent-Type: application/json\r\n"
                 "Origin: http://evil.example\r\n", "{}").status, 403);
  const json idle = plant_state(port, token);
  EXPECT_EQ(idle.at("session").at("state"), "idle");
  EXPECT_EQ(idle.at("link").at("received"), 0);

  // A lockstep session, a proportional controller on the controller's side.
  HilBackendOptions o;
  o.plant = server.local_endpoint();
  o.mode = HilMode::kLockstep;
  o.control_period_s = period;
  o.period_count = periods;
  o.reply_window_periods = 1000.0;  // this shared host may stall the plant for milliseconds
  HilBackend hil(key, o);
  bring_up(hil);
  control::Proportional controller({}, period);
  const sim::Reference reference = testing::make_reference(scenario);
  WebSocket ws;
  json middle_reading;
  double last_position_m = 0.0;
  for (std::int64_t k = 0; k <= periods; ++k) {
    const ReadResult r = hil.read(k);
    ASSERT_EQ(r.flags, kHardwareOk) << "tick " << k;
    last_position_m = hil.read_measurement().true_state[0];
    const double t = static_cast<double>(k) * period;
    ASSERT_EQ(hil.write(k, controller.update(r.measurement, sim::evaluate(reference, t)).voltage_V).flags,
              kHardwareOk);
    if (k == periods / 2) {
      // Mid-run (the plant waits for the next command: nothing moves while we look).
      middle_reading = plant_state_at(port, token, k + 1, "lockstep");
      ws = ws_open(port, token, "Origin: http://127.0.0.1:" + std::to_string(port) + "\r\n");
      ASSERT_NE(ws.fd, -1);
    }
  }
  hil.close();
  // The session ends with the goodbye; serve() returns after its one session (bounded).
  for (int i = 0; i < 1000 && server.feed().session_state.load() != 0; ++i) std::this_thread::sleep_for(10ms);
  stop = true;
  serving.join();
  const json end = plant_state_at(port, token, periods, "idle");
  const json& middle = middle_reading;

  // Mid-run the page showed the live session and a plant that had moved.
  EXPECT_EQ(middle.at("session").at("state"), "lockstep");
  EXPECT_EQ(middle.at("session").at("sessions"), 1);
  EXPECT_EQ(middle.at("session").at("period_count"), periods);
  EXPECT_EQ(middle.at("ticks"), periods / 2 + 1);
  EXPECT_EQ(middle.at("session").at("peer").dump().rfind("\"127.0.0.1:", 0), 0u) << middle.dump();
  EXPECT_GT(std::abs(middle.at("plant").at("position_m").get<double>()), 1e-4) << middle.dump();
  EXPECT_NE(middle.at("plant").at("applied_voltage_V").get<double>(), 0.0);
  EXPECT_GT(middle.at("plant").at("pressure1_Pa").get<double>(), 1e5);
  EXPECT_DOUBLE_EQ(middle.at("plant").at("load_pressure_Pa").get<double>(),
                   middle.at("plant").at("pressure1_Pa").get<double>() - middle.at("plant").at("pressure2_Pa").get<double>());
  // At the end: the plant's own counters, the session's length, the controller's last reading.
  const PacketCounters& packets = server.packet_counters();
  EXPECT_EQ(end.at("ticks"), periods);
  EXPECT_EQ(end.at("session").at("sessions"), 1);
  EXPECT_EQ(end.at("link").at("received"), packets.accepted);
  EXPECT_EQ(end.at("link").at("sent"), packets.sent);
  EXPECT_EQ(end.at("link").at("rejected"), 0);
  EXPECT_EQ(end.at("link").at("dropped"), 0);
  EXPECT_EQ(end.at("link").at("late"), server.stats().commands_late);
  EXPECT_EQ(end.at("link").at("commands_applied"), periods + 1);  // every command the controller wrote
  EXPECT_EQ(end.at("link").at("periods_stepped"), periods);
  EXPECT_EQ(end.at("link").at("periods_without_command"), 0);
  // Every measurement the controller accepted was one the plant sent (the handshake's answers too).
  EXPECT_GE(packets.sent, hil.packet_counters().accepted);
  EXPECT_GE(hil.packet_counters().accepted, static_cast<std::uint64_t>(periods + 1));
  EXPECT_EQ(end.at("plant").at("position_m").get<double>(), last_position_m);  // the state of instant K
  EXPECT_NE(end.at("plant").at("position_m").get<double>(), middle.at("plant").at("position_m").get<double>());

  // The WebSocket (opened mid-run): a hello with the plant's description, then rows of the
  // plant's scope whose ticks advance.
  const json hello = json::parse(ws_read(ws), nullptr, false);
  ASSERT_TRUE(hello.is_object() && hello.contains("type"));
  ASSERT_EQ(hello.at("type"), "hello") << hello.dump();
  EXPECT_EQ(hello.at("description").at("side"), "plant");
  std::int64_t first_tick = -1, last_tick = -1;
  for (const auto& row : hello.at("samples")) {
    ASSERT_EQ(row.size(), 9u);  // [tick, t, x, v, u_applied, p1, p2, pL, F_load]
    if (first_tick < 0) first_tick = row[0].get<std::int64_t>();
    last_tick = row[0].get<std::int64_t>();
  }
  for (int i = 0; i < 100 && last_tick < periods; ++i) {
    const json update = json::parse(ws_read(ws), nullptr, false);
    ASSERT_TRUE(update.is_object());
    for (const auto& row : update.at("samples")) {
      EXPECT_GT(row[0].get<std::int64_t>(), last_tick);
      last_tick = row[0].get<std::int64_t>();
    }
  }
  EXPECT_EQ(last_tick, periods);
  EXPECT_LT(first_tick, periods);
  ::close(ws.fd);
  panel.stop();
  EXPECT_FALSE(std::filesystem::exists(options.token_file));  // the token dies with the server
}

}  // namespace
}  // namespace hydrosteer::rt
