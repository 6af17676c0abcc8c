// The Marvelmind stream decoder's throughput on a clean stream of 0x0011 position frames, fed in
// 64-byte reads as a serial port delivers them. A device sends at most a few kB/s.
#include <benchmark/benchmark.h>

#include "io/marvelmind.hpp"

namespace fusionmap::marvelmind {

static void BM_MarvelmindDecodePositions(benchmark::State& state) {
  std::vector<uint8_t> stream;
  constexpr int kFrames = 10000;
  for (int i = 0; i < kFrames; ++i) {
    HedgePosition h;
    h.device_timestamp = static_cast<uint32_t>(83 * i);
    h.p_m = Eigen::Vector3d(1.5 + 1e-4 * i, 2.0 - 1e-4 * i, 0.32);
    h.flags = 0x02;
    h.address = 5;
    const std::vector<uint8_t> f = encode(h);
    stream.insert(stream.end(), f.begin(), f.end());
  }
  std::vector<Packet> out;
  out.reserve(kFrames);
  for (auto _ : state) {
    StreamDecoder d;
    out.clear();
    for (std::size_t pos = 0; pos < stream.size(); pos += 64) {
      d.feed(stream.data() + pos, std::min<std::size_t>(64, stream.size() - pos), out);
    }
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(kFrames) * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["MB"] =
      benchmark::Counter(static_cast<double>(stream.size()) * state.iterations() / 1e6, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MarvelmindDecodePositions)->Unit(benchmark::kMillisecond);

}  // namespace fusionmap::marvelmind
