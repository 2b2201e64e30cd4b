#include "hydrosteer/rt/udp_socket.hpp"

#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <ctime>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

namespace hydrosteer::rt {

namespace {

std::runtime_error socket_error(const std::string& what) {
  return std::runtime_error(fmt::format("{}: {}", what, std::strerror(errno)));
}
}  // namespace

std::string UdpEndpoint::describe() const {
  std::array<char, INET_ADDRSTRLEN> text{};
  ::inet_ntop(AF_INET, &address.sin_addr, text.data(), text.size());
  return fmt::format("{}:{}", text.data(), port());
}

std::uint16_t UdpEndpoint::port() const noexcept { return ntohs(address.sin_port); }

UdpEndpoint parse_endpoint(const std::string& text) {
  const auto colon = text.rfind(':');
  const auto invalid = [&](const char* why) {
    return std::invalid_argument(fmt::format(
        "'{}' is not a UDP endpoint: {} (expected an IPv4 address and port, e.g. "
        "127.0.0.1:47000)",
        text, why));
  };
  if (colon == std::string::npos) throw invalid("no ':PORT'");
  const std::string host = text.substr(0, colon);
  const std::string port_text = text.substr(colon + 1);
  unsigned port = 0;
  const auto [end, error] =
      std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
  if (error != std::errc{} || end != port_text.data() + port_text.size() || port > 65535 ||
      port_text.empty()) {
    throw invalid("the port must be an integer in [0, 65535]");
  }
  UdpEndpoint endpoint;
  endpoint.address.sin_family = AF_INET;
  endpoint.address.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::inet_pton(AF_INET, host.c_str(), &endpoint.address.sin_addr) != 1) {
    throw invalid("the host must be a numeric IPv4 address");
  }
  return endpoint;
}

UdpSocket UdpSocket::bind(const UdpEndpoint& local) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw socket_error("cannot create a UDP socket");
  UdpSocket socket(fd);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&local.address), sizeof local.address) != 0) {
    throw socket_error(fmt::format("cannot listen on {}", local.describe()));
  }
  return socket;
}

UdpSocket UdpSocket::connect(const UdpEndpoint& remote) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw socket_error("cannot create a UDP socket");
  UdpSocket socket(fd);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&remote.address), sizeof remote.address) !=
      0) {
    throw socket_error(fmt::format("cannot connect to {}", remote.describe()));
  }
  return socket;
}

UdpSocket::UdpSocket(UdpSocket&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), errors_seen_(other.errors_seen_) {}

UdpSocket& UdpSocket::operator=(UdpSocket&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}

UdpSocket::~UdpSocket() {
  if (fd_ >= 0) ::close(fd_);
}

UdpEndpoint UdpSocket::local_endpoint() const {
  UdpEndpoint endpoint;
  socklen_t size = sizeof endpoint.address;
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&endpoint.address), &size) != 0) {
    throw socket_error("getsockname");
  }
  return endpoint;
}

bool UdpSocket::send(std::span<const std::uint8_t> datagram) noexcept {
  const ssize_t n = ::send(fd_, datagram.data(), datagram.size(), MSG_DONTWAIT);
  return n == static_cast<ssize_t>(datagram.size());
}

bool UdpSocket::send_to(std::span<const std::uint8_t> datagram, const UdpEndpoint& to) noexcept {
  const ssize_t n = ::sendto(fd_, datagram.data(), datagram.size(), MSG_DONTWAIT,
                             reinterpret_cast<const sockaddr*>(&to.address), sizeof to.address);
  return n == static_cast<ssize_t>(datagram.size());
}

std::optional<std::size_t> UdpSocket::receive(std::span<std::uint8_t> buffer,
                                              UdpEndpoint* from) noexcept {
  sockaddr_in source{};
  socklen_t source_size = sizeof source;
  // MSG_TRUNC: the return value is the datagram's real length, so an over-long one is seen.
  const ssize_t n = ::recvfrom(fd_, buffer.data(), buffer.size(), MSG_DONTWAIT | MSG_TRUNC,
                               reinterpret_cast<sockaddr*>(&source), &source_size);
  if (n < 0) return std::nullopt;  // EAGAIN (nothing queued) or an ICMP error: nothing read
  if (from != nullptr) from->address = source;
  return static_cast<std::size_t>(n);
}

bool UdpSocket::wait_readable(std::int64_t timeout_ns) noexcept {
  if (timeout_ns < 0) timeout_ns = 0;
  const std::int64_t deadline = monotonic_now_ns() + timeout_ns;
  for (;;) {
    pollfd entry{fd_, POLLIN, 0};
    const std::int64_t left = std::max<std::int64_t>(0, deadline - monotonic_now_ns());
    // ppoll takes nanoseconds; poll would round to milliseconds.
    const timespec timeout = ns_to_timespec(left);
    const int ready = ::ppoll(&entry, 1, &timeout, nullptr);
    if (ready <= 0) return false;  // the time is up (or a signal: the caller looks again)
    if ((entry.revents & POLLIN) != 0) return true;
    if ((entry.revents & POLLERR) == 0 || left == 0) return false;
    // A pending socket error (an ICMP "port unreachable": the peer is gone) makes ppoll return
    // at once until it is read; read it and wait out the rest of the time, so a dead peer
    // never turns a bounded wait into a busy one.
    int error = 0;
    socklen_t size = sizeof error;
    (void)::getsockopt(fd_, SOL_SOCKET, SO_ERROR, &error, &size);
    ++errors_seen_;
  }
}

}  // namespace hydrosteer::rt
