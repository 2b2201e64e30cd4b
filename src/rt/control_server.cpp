#include "hydrosteer/rt/control_server.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace hydrosteer::rt {

namespace {

constexpr int kPollIntervalMs = 100;       ///< how soon stop() is noticed
constexpr int kClientIoTimeoutMs = 2000;   ///< a client that sends nothing is dropped
constexpr std::size_t kMaxRequestBytes = std::size_t{1} << 20;

sockaddr_un address_of(const std::filesystem::path& path) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  const std::string text = path.string();
  if (text.empty() || text.size() >= sizeof(address.sun_path)) {
    throw std::runtime_error("control socket path must be 1.." +
                             std::to_string(sizeof(address.sun_path) - 1) +
                             " characters: " + text);
  }
  std::memcpy(address.sun_path, text.c_str(), text.size() + 1);
  return address;
}

std::string sys_error(const std::string& what) { return what + ": " + std::strerror(errno); }

/// Reads until '\n' (not included) or EOF, waiting at most timeout_ms per chunk.
bool read_line(int fd, std::string& line, int timeout_ms) {
  char chunk[4096];
  while (line.size() < kMaxRequestBytes) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return false;
    const ssize_t n = ::read(fd, chunk, sizeof(chunk));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return !line.empty();
    line.append(chunk, static_cast<std::size_t>(n));
    if (const auto end = line.find('\n'); end != std::string::npos) {
      line.resize(end);
      return true;
    }
  }
  return false;
}

bool write_all(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::send(fd, text.data() + done, text.size() - done, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

int connect_to(const std::filesystem::path& path) {
  const sockaddr_un address = address_of(path);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error(sys_error("socket"));
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    const std::string message = sys_error("cannot connect to " + path.string());
    ::close(fd);
    throw std::runtime_error(message);
  }
  return fd;
}

}  // namespace

ControlServer::ControlServer(std::filesystem::path socket_path, Handler handler)
    : path_(std::move(socket_path)), handler_(std::move(handler)) {
  const sockaddr_un address = address_of(path_);
  std::error_code ec;
  if (std::filesystem::exists(path_, ec)) {
    bool live = false;
    try {
      ::close(connect_to(path_));
      live = true;
    } catch (const std::runtime_error&) {
    }
    if (live) throw std::runtime_error("a running loop already listens on " + path_.string());
    if (!std::filesystem::is_socket(path_, ec)) {
      throw std::runtime_error(path_.string() + " exists and is not a socket (not replaced)");
    }
    std::filesystem::remove(path_, ec);
  }
  listen_fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) throw std::runtime_error(sys_error("socket"));
  // A socket file takes 0777 & ~umask: with umask 0177 it is created 0600 (owner read and
  // write, what connect needs; no execute bit), so no other user can connect in between.
  const mode_t old_mask = ::umask(0177);
  const int bound = ::bind(listen_fd_, reinterpret_cast<const sockaddr*>(&address), sizeof(address));
  ::umask(old_mask);
  if (bound != 0 || ::chmod(path_.c_str(), 0600) != 0 || ::listen(listen_fd_, 8) != 0) {
    const std::string message = sys_error("cannot listen on " + path_.string());
    ::close(listen_fd_);
    listen_fd_ = -1;
    throw std::runtime_error(message);
  }
}

ControlServer::~ControlServer() { stop(); }

void ControlServer::start() { thread_ = std::thread([this] { serve(); }); }

void ControlServer::stop() {
  stopping_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
  if (listen_fd_ >= 0) {
    ::close(listen_fd_);
    listen_fd_ = -1;
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
}

void ControlServer::serve() {
  while (!stopping_.load(std::memory_order_acquire)) {
    pollfd p{listen_fd_, POLLIN, 0};
    if (::poll(&p, 1, kPollIntervalMs) <= 0) continue;
    const int client = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (client < 0) continue;
    std::string request;
    std::string reply;
    if (read_line(client, request, kClientIoTimeoutMs)) {
      try {
        reply = handler_(request);
      } catch (const std::exception& e) {
        reply = nlohmann::json{{"ok", false}, {"message", e.what()}}.dump();
      }
    } else {
      reply = nlohmann::json{{"ok", false}, {"message", "no request line received"}}.dump();
    }
    (void)write_all(client, reply + "\n");
    ::close(client);
  }
}

std::string control_request(const std::filesystem::path& socket_path,
                            const std::string& request_line, double timeout_s) {
  const int fd = connect_to(socket_path);
  std::string reply;
  const bool sent = write_all(fd, request_line + "\n");
  const bool got = sent && read_line(fd, reply, static_cast<int>(timeout_s * 1000.0));
  ::close(fd);
  if (!got) throw std::runtime_error("no reply from " + socket_path.string());
  return reply;
}

}  // namespace hydrosteer::rt
