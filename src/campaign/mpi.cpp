// The MPI engine (campaign_mpi.hpp) over the plug-in's byte-message transport.
#include "hydrosteer/campaign/mpi.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "hydrosteer/io/error.hpp"
#include "mpi_plugin_abi.h"
#include "plugin_loader.hpp"

#ifndef HYDROSTEER_MPI_PLUGIN_FILE
#error "HYDROSTEER_MPI_PLUGIN_FILE (the plug-in's file name) is set by src/io/CMakeLists.txt"
#endif

namespace hydrosteer::campaign {

struct MpiWorld::Impl {
  const hydrosteer_mpi_api* api = nullptr;
  int rank = 0;
  int size = 1;
};

namespace {

/// Message tags.
constexpr int kTagWork = 1;     ///< rank 0 -> worker: u64 count, count u64 run indices (0: stop)
constexpr int kTagResults = 2;  ///< worker -> rank 0: u64 count, count packed records
/// Runs per chunk handed to a worker: small, so the last runs spread over every rank, and
/// large enough that a message costs nothing next to the runs (a few ms each).
constexpr std::size_t kChunkRuns = 4;
/// Chunks a worker holds at once (the one it computes and the next).
constexpr int kChunksInFlight = 2;

void check(int rc, const char* what) {
  if (rc != 0) throw io::OutputError(fmt::format("MPI: {} failed (MPI error code {})", what, rc));
}

// --- packing: records as bytes (doubles bit for bit) ------------------------------------------

class Writer {
 public:
  template <class T>
  void put(const T& value) {
    const std::size_t at = bytes_.size();
    bytes_.resize(at + sizeof(T));
    std::memcpy(bytes_.data() + at, &value, sizeof(T));
  }
  void put_text(const std::string& text) {
    put(static_cast<std::uint64_t>(text.size()));
    const std::size_t at = bytes_.size();
    bytes_.resize(at + text.size());
    if (!text.empty()) std::memcpy(bytes_.data() + at, text.data(), text.size());
  }
  void put_values(const std::vector<double>& values) {
    put(static_cast<std::uint64_t>(values.size()));
    for (double v : values) put(v);
  }
  [[nodiscard]] const std::vector<unsigned char>& bytes() const noexcept { return bytes_; }

 private:
  std::vector<unsigned char> bytes_;
};

class Reader {
 public:
  explicit Reader(const std::vector<unsigned char>& bytes) : bytes_(bytes) {}
  template <class T>
  T get() {
    if (offset_ + sizeof(T) > bytes_.size()) throw std::runtime_error("MPI: truncated message");
    T value;
    std::memcpy(&value, bytes_.data() + offset_, sizeof(T));
    offset_ += sizeof(T);
    return value;
  }
  std::string get_text() {
    const auto n = static_cast<std::size_t>(get<std::uint64_t>());
    if (offset_ + n > bytes_.size()) throw std::runtime_error("MPI: truncated message");
    std::string text(reinterpret_cast<const char*>(bytes_.data() + offset_), n);
    offset_ += n;
    return text;
  }
  std::vector<double> get_values() {
    const auto n = static_cast<std::size_t>(get<std::uint64_t>());
    std::vector<double> values(n);
    for (double& v : values) v = get<double>();
    return values;
  }

 private:
  const std::vector<unsigned char>& bytes_;
  std::size_t offset_ = 0;
};

void pack(Writer& w, const CampaignRunRecord& r) {
  w.put(static_cast<std::uint64_t>(r.run_index));
  w.put(static_cast<std::uint64_t>(r.sample_index));
  w.put(static_cast<std::uint64_t>(r.controller_index));
  w.put(r.seed);
  w.put(r.wall_time_s);
  w.put_values(r.parameters);
  w.put_values(r.metrics);
  w.put_text(r.status);
  w.put_text(r.message);
}

CampaignRunRecord unpack(Reader& in) {
  CampaignRunRecord r;
  r.run_index = static_cast<std::size_t>(in.get<std::uint64_t>());
  r.sample_index = static_cast<std::size_t>(in.get<std::uint64_t>());
  r.controller_index = static_cast<std::size_t>(in.get<std::uint64_t>());
  r.seed = in.get<std::uint64_t>();
  r.wall_time_s = in.get<double>();
  r.parameters = in.get_values();
  r.metrics = in.get_values();
  r.status = in.get_text();
  r.message = in.get_text();
  return r;
}

std::vector<unsigned char> receive(const hydrosteer_mpi_api& api, int source, int tag,
                                   std::size_t bytes) {
  std::vector<unsigned char> data(bytes);
  check(api.receive(data.data(), bytes, source, tag), "receive");
  return data;
}

void send(const hydrosteer_mpi_api& api, const Writer& w, int destination, int tag) {
  check(api.send(w.bytes().data(), w.bytes().size(), destination, tag), "send");
}

/// A worker: computes the chunks rank 0 sends until an empty one comes.
CampaignEngineResult work(const hydrosteer_mpi_api& api, const CampaignRunner& runner) {
  CampaignEngineResult result;
  for (;;) {
    int found = 0;
    int source = 0;
    int tag = 0;
    std::size_t bytes = 0;
    check(api.probe(1, &found, &source, &tag, &bytes), "probe");
    const std::vector<unsigned char> message = receive(api, source, tag, bytes);
    if (tag != kTagWork || source != 0) continue;  // nothing else is sent to a worker
    Reader in(message);
    const auto count = static_cast<std::size_t>(in.get<std::uint64_t>());
    if (count == 0) return result;
    Writer out;
    out.put(static_cast<std::uint64_t>(count));
    for (std::size_t i = 0; i < count; ++i) {
      pack(out, runner.run(static_cast<std::size_t>(in.get<std::uint64_t>())));
    }
    send(api, out, 0, kTagResults);
    result.stored_now += count;
  }
}

/// Rank 0: hands out chunks, computes runs itself in between, stores the results.
CampaignEngineResult coordinate(const hydrosteer_mpi_api& api, int ranks,
                                const CampaignRunner& runner, CampaignStore& store,
                                const CampaignEngineOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<std::size_t> pending = store.pending_runs();
  const std::size_t total = runner.run_count();
  const std::size_t batch = campaign_batch_runs(options);
  CampaignEngineResult result;
  result.stored_total = total - pending.size();
  auto stop_requested = [&] {
    return options.stop != nullptr && options.stop->load(std::memory_order_relaxed);
  };

  std::size_t next = 0;  // the first pending run not handed out yet
  std::vector<int> outstanding(static_cast<std::size_t>(ranks), 0);
  std::vector<bool> released(static_cast<std::size_t>(ranks), false);
  auto give = [&](int worker) {
    const auto w = static_cast<std::size_t>(worker);
    if (released[w]) return;
    Writer out;
    if (stop_requested() || next >= pending.size()) {
      out.put(std::uint64_t{0});  // no more work: the worker ends after its queued chunks
      send(api, out, worker, kTagWork);
      released[w] = true;
      return;
    }
    const std::size_t count = std::min(kChunkRuns, pending.size() - next);
    out.put(static_cast<std::uint64_t>(count));
    for (std::size_t i = 0; i < count; ++i) out.put(static_cast<std::uint64_t>(pending[next++]));
    send(api, out, worker, kTagWork);
    ++outstanding[w];
  };

  std::vector<CampaignRunRecord> buffer;
  auto flush = [&] {
    if (buffer.empty()) return;
    store.store(buffer);
    result.stored_now += buffer.size();
    result.stored_total += buffer.size();
    buffer.clear();
    if (options.progress) {
      options.progress(result.stored_total, total, result.stored_now,
                       std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
                           .count());
    }
  };
  auto receive_one = [&](bool blocking) {
    int found = 0;
    int source = 0;
    int tag = 0;
    std::size_t bytes = 0;
    check(api.probe(blocking ? 1 : 0, &found, &source, &tag, &bytes), "probe");
    if (found == 0) return false;
    const std::vector<unsigned char> message = receive(api, source, tag, bytes);
    if (tag != kTagResults) return true;
    Reader in(message);
    const auto count = static_cast<std::size_t>(in.get<std::uint64_t>());
    for (std::size_t i = 0; i < count; ++i) buffer.push_back(unpack(in));
    --outstanding[static_cast<std::size_t>(source)];
    give(source);
    return true;
  };
  auto all_done = [&] {
    for (int w = 1; w < ranks; ++w) {
      if (!released[static_cast<std::size_t>(w)] || outstanding[static_cast<std::size_t>(w)] > 0)
        return false;
    }
    return true;
  };

  for (int w = 1; w < ranks; ++w) {
    for (int c = 0; c < kChunksInFlight; ++c) give(w);
  }
  for (;;) {
    while (receive_one(false)) {
    }
    if (stop_requested()) {
      for (int w = 1; w < ranks; ++w) give(w);  // releases them
    }
    if (!stop_requested() && next < pending.size()) {
      buffer.push_back(runner.run(pending[next++]));
    } else if (all_done()) {
      break;
    } else {
      receive_one(true);
    }
    if (buffer.size() >= batch) flush();
  }
  flush();
  result.interrupted = result.stored_total < total;
  return result;
}

}  // namespace

bool started_by_mpi() noexcept {
  for (const char* variable : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"}) {
    if (const char* value = std::getenv(variable); value != nullptr && *value != '\0') return true;
  }
  return false;
}

MpiWorld::MpiWorld(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
MpiWorld::MpiWorld(MpiWorld&&) noexcept = default;
MpiWorld& MpiWorld::operator=(MpiWorld&&) noexcept = default;
MpiWorld::~MpiWorld() {
  if (impl_ && impl_->api != nullptr) impl_->api->finalize();
}

MpiWorld MpiWorld::start() {
  const io::detail::PluginSearch search{"HYDROSTEER_MPI_PLUGIN",          HYDROSTEER_MPI_PLUGIN_FILE,
                                    HYDROSTEER_PLUGIN_RELATIVE_DIR,   HYDROSTEER_PLUGIN_INSTALL_DIR,
                                    HYDROSTEER_PLUGIN_BUILD_DIR,      HYDROSTEER_MPI_PLUGIN_ABI_SYMBOL,
                                    HYDROSTEER_MPI_PLUGIN_ABI};
  std::string where;
  std::string tried;
  void* handle = io::detail::open_plugin(search, where, tried);
  const auto api_of = handle == nullptr ? nullptr
                                        : reinterpret_cast<hydrosteer_mpi_plugin_api_fn>(
                                              ::dlsym(handle, HYDROSTEER_MPI_PLUGIN_API_SYMBOL));
  if (api_of == nullptr) {
    throw io::OutputError(fmt::format(
        "this process runs under mpirun, but the MPI plug-in {} could not be loaded (it is "
        "built when CMake finds MPI, and installed in <prefix>/lib/hydrosteer/; "
        "HYDROSTEER_MPI_PLUGIN=FILE names it explicitly); looked in:{}",
        HYDROSTEER_MPI_PLUGIN_FILE, tried));
  }
  auto impl = std::make_unique<Impl>();
  const hydrosteer_mpi_api* api = api_of();
  check(api->init(&impl->rank, &impl->size), "MPI_Init");
  impl->api = api;
  return MpiWorld(std::move(impl));
}

int MpiWorld::rank() const noexcept { return impl_->rank; }
int MpiWorld::size() const noexcept { return impl_->size; }

bool MpiWorld::agree(bool ok_on_root) const {
  int ok = ok_on_root ? 1 : 0;
  check(impl_->api->broadcast(&ok, sizeof ok, 0), "broadcast");
  return ok != 0;
}

void MpiWorld::abort(int code) const noexcept {
  impl_->api->abort(code);
  std::_Exit(code);  // MPI_Abort does not return; should it, end this rank anyway
}

CampaignEngineResult run_campaign_mpi(const MpiWorld& world, const CampaignRunner& runner,
                                      CampaignStore* store, const CampaignEngineOptions& options) {
  const hydrosteer_mpi_api& api = *world.impl_->api;
  if (world.rank() != 0) return work(api, runner);
  if (store == nullptr) throw std::invalid_argument("run_campaign_mpi: rank 0 needs the store");
  return coordinate(api, world.size(), runner, *store, options);
}

}  // namespace hydrosteer::campaign
