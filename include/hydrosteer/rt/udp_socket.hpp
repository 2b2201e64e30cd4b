#pragma once
/// \file
/// A UDP socket for the HIL link (IPv4, numeric addresses, e.g. 127.0.0.1:47000). Opening
/// (bind / connect) may throw std::runtime_error / std::invalid_argument with a clear message;
/// sending, receiving and waiting are noexcept, allocate nothing and never block longer than
/// asked (the real-time path).

#include <netinet/in.h>

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "hydrosteer/rt/clock.hpp"

namespace hydrosteer::rt {

struct UdpEndpoint {
  sockaddr_in address{};
  [[nodiscard]] std::string describe() const;
  [[nodiscard]] std::uint16_t port() const noexcept;
};

/// Parses "A.B.C.D:PORT" (PORT 0 in a listen address: any free port). Throws
/// std::invalid_argument naming what is wrong.
[[nodiscard]] UdpEndpoint parse_endpoint(const std::string& text);

// The link's timestamps use the loop's clock, rt::monotonic_now_ns (clock.hpp).

class UdpSocket {
 public:
  /// A socket bound to `local` (the plant server).
  [[nodiscard]] static UdpSocket bind(const UdpEndpoint& local);
  /// A socket on an ephemeral local port, connected to `remote` (the controller): it receives
  /// only from `remote`.
  [[nodiscard]] static UdpSocket connect(const UdpEndpoint& remote);

  UdpSocket(UdpSocket&& other) noexcept;
  UdpSocket& operator=(UdpSocket&& other) noexcept;
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;
  ~UdpSocket();

  [[nodiscard]] UdpEndpoint local_endpoint() const;

  /// Sends one datagram without blocking; false if the kernel did not take it.
  [[nodiscard]] bool send(std::span<const std::uint8_t> datagram) noexcept;
  [[nodiscard]] bool send_to(std::span<const std::uint8_t> datagram,
                             const UdpEndpoint& to) noexcept;
  /// Receives one datagram if one is queued (never blocks). The returned size may exceed
  /// `buffer.size()` (the datagram was longer and is cut: the caller rejects it).
  [[nodiscard]] std::optional<std::size_t> receive(std::span<std::uint8_t> buffer,
                                                   UdpEndpoint* from = nullptr) noexcept;
  /// Waits until a datagram is queued or `timeout_ns` passed; true if one is queued. Never
  /// returns early for a socket error (an ICMP error of a peer that is gone): it is read, counted
  /// (errors_seen) and the wait goes on, so waiting never spins.
  [[nodiscard]] bool wait_readable(std::int64_t timeout_ns) noexcept;
  /// Socket errors read by wait_readable (e.g. "port unreachable": nobody listens at the peer).
  [[nodiscard]] std::uint64_t errors_seen() const noexcept { return errors_seen_; }

 private:
  explicit UdpSocket(int fd) noexcept : fd_(fd) {}
  int fd_ = -1;
  std::uint64_t errors_seen_ = 0;
};

}  // namespace hydrosteer::rt
