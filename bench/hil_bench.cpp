/// The HIL link (issue 10): what authentication costs per packet, and the command-to-measurement
/// round trip on loopback against a plant server in a thread.
///
///   BM_PacketCodec<P>     encode + decode one payload, no cryptography (the baseline)
///   BM_LinkSeal<P>        seal one packet (XChaCha20-Poly1305, header as associated data)
///   BM_LinkSealOpen<P>    seal and open (authenticate, decrypt, replay window): both ends' cost
///     P = Measurement (208 B on the wire) or Command (88 B)
///   BM_HilRoundTrip/mode:free      1 kHz for 5 s (5000 commands): each tick sends a command and
///                                  waits for the measurement that echoes it.
///     rtt_*_us   command sent -> echoing measurement received, minus the time the command
///                waited in the plant for the plant's own next tick (the plant reports it): the
///                link's round trip (two loopback datagrams, two seals, two opens, two wake-ups)
///     gross_*_us the same without subtracting the wait (free mode: up to one period)
///   BM_HilRoundTrip/mode:lockstep  the same where the plant steps on the command: gross =
///                                  round trip plus one plant period's integration
#include <benchmark/benchmark.h>

#include <time.h>

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

#include "hydrosteer/rt/hil_backend.hpp"
#include "hydrosteer/rt/plant_server.hpp"
#include "support/nominal.hpp"

namespace hydrosteer::bench {
namespace {

using rt::CommandPayload;
using rt::MeasurementPayload;

template <class P>
constexpr rt::PacketType type_of() {
  return std::is_same_v<P, MeasurementPayload> ? rt::PacketType::kMeasurement
                                               : rt::PacketType::kCommand;
}

template <class P>
std::optional<P> decode(std::span<const std::uint8_t> bytes) {
  if constexpr (std::is_same_v<P, MeasurementPayload>) {
    return rt::decode_measurement(bytes);
  } else {
    return rt::decode_command(bytes);
  }
}

template <class P>
void BM_PacketCodec(benchmark::State& state) {
  P payload{};
  std::array<std::uint8_t, P::kWireSize> bytes{};
  for (auto _ : state) {
    ++payload.tick;
    rt::encode(payload, bytes);
    benchmark::DoNotOptimize(bytes);
    const auto back = decode<P>(bytes);
    benchmark::DoNotOptimize(back);
  }
  state.counters["wire_bytes"] = static_cast<double>(rt::kWireSizeOf<P>);
}

template <class P>
void BM_LinkSeal(benchmark::State& state) {
  rt::SecureLink link(rt::generate_key());
  link.begin_session(1, 2, link.derive_session_key(1, 2, {}, {}));
  P payload{};
  std::array<std::uint8_t, rt::kMaxWireSize> out{};
  for (auto _ : state) {
    ++payload.tick;
    benchmark::DoNotOptimize(link.seal(type_of<P>(), payload, out));
    benchmark::ClobberMemory();
  }
}

template <class P>
void BM_LinkSealOpen(benchmark::State& state) {
  const rt::PreSharedKey key = rt::generate_key();
  rt::SecureLink sender(key);
  rt::SecureLink receiver(key);
  const rt::SessionKey session = sender.derive_session_key(1, 2, {}, {});
  sender.begin_session(1, 2, session);
  receiver.begin_session(2, 1, session);
  P payload{};
  std::array<std::uint8_t, rt::kMaxWireSize> out{};
  std::size_t rejected = 0;
  for (auto _ : state) {
    ++payload.tick;
    const std::size_t size = sender.seal(type_of<P>(), payload, out);
    const auto opened = receiver.open(std::span<const std::uint8_t>(out.data(), size));
    if (!opened) ++rejected;
    const auto back = decode<P>(opened->payload());
    benchmark::DoNotOptimize(back);
  }
  if (rejected != 0) state.SkipWithError("an authentic packet was rejected");
}

BENCHMARK(BM_PacketCodec<MeasurementPayload>);
BENCHMARK(BM_PacketCodec<CommandPayload>);
BENCHMARK(BM_LinkSeal<MeasurementPayload>);
BENCHMARK(BM_LinkSeal<CommandPayload>);
BENCHMARK(BM_LinkSealOpen<MeasurementPayload>);
BENCHMARK(BM_LinkSealOpen<CommandPayload>);

double percentile_us(std::vector<std::int64_t> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto index = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return 1e-3 * static_cast<double>(v[std::min(index, v.size() - 1)]);
}

void BM_HilRoundTrip(benchmark::State& state) {
  const auto mode = state.range(0) == 0 ? rt::HilMode::kFree : rt::HilMode::kLockstep;
  constexpr std::int64_t kTicks = 5000;
  constexpr std::int64_t kPeriodNs = 1'000'000;
  NominalOptions nominal;
  nominal.duration_s = 10.0;  // longer than the measured ticks: the plant never runs out
  sim::Simulator simulator = make_nominal_simulator(nominal);
  const rt::PreSharedKey key = rt::generate_key();
  std::vector<std::int64_t> net;
  std::vector<std::int64_t> gross;
  for (auto _ : state) {
    rt::PlantServerOptions server_options;
    server_options.listen = rt::parse_endpoint("127.0.0.1:0");
    rt::PlantServer server(simulator, key, server_options);
    std::atomic<bool> stop{false};
    std::thread plant([&] { server.serve(stop); });
    {
      rt::HilBackendOptions options;
      options.plant = server.local_endpoint();
      options.mode = mode;
      options.period_count = 9000;
      options.round_trip_capacity = kTicks + 16;
      rt::HilBackend hil(key, options);
      rt::bring_up(hil);
      gross.clear();
      timespec next{};
      clock_gettime(CLOCK_MONOTONIC, &next);
      for (std::int64_t k = 0; k < kTicks; ++k) {
        next.tv_nsec += kPeriodNs;
        if (next.tv_nsec >= 1'000'000'000) {
          next.tv_nsec -= 1'000'000'000;
          ++next.tv_sec;
        }
        clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
        (void)hil.read(k);
        const std::int64_t sent = rt::monotonic_now_ns();
        (void)hil.write(k, 0.1);
        // Wait for the measurement that echoes this command (free: the plant's next tick;
        // lockstep: write already waited for the plant's answer).
        while (hil.last_measurement().echoed_command_time_ns < sent &&
               hil.await_measurement(0.01)) {
        }
        if (hil.last_measurement().echoed_command_time_ns >= sent) {
          gross.push_back(rt::monotonic_now_ns() - sent);
        }
      }
      const auto trips = hil.round_trips_ns();
      net.assign(trips.begin(), trips.end());
    }
    stop = true;
    plant.join();
  }
  state.counters["samples"] = static_cast<double>(net.size());
  state.counters["rtt_p50_us"] = percentile_us(net, 0.5);
  state.counters["rtt_p99_us"] = percentile_us(net, 0.99);
  state.counters["rtt_p999_us"] = percentile_us(net, 0.999);
  state.counters["rtt_max_us"] = percentile_us(net, 1.0);
  state.counters["gross_p50_us"] = percentile_us(gross, 0.5);
  state.counters["gross_p99_us"] = percentile_us(gross, 0.99);
}
BENCHMARK(BM_HilRoundTrip)->ArgName("mode")->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace hydrosteer::bench
