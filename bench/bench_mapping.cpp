// The mapper's update time and memory as the map grows (issue 14's bounded-time goal: p95 <= 50 ms
// at 10 Hz on one core, flat to 5,000 nodes). Frames are rendered in memory at half resolution
// (320x240, the intrinsics halved) along the 12-minute coverage scenario, one node per 10 Hz
// frame (update thresholds 0), the ground truth as odometry, with the map database (a temporary
// file: every node committed, as `fusionmap map` does) and the default memory management
// with time_threshold_ms 50 (the default is 0, off). Prints one row per 500 nodes: update time median / p95 / max (add_node:
// cloud, grid, features, proximity search, visual words, PnP verification, the database write and
// the memory management), the resident memory, and working / long-term memory. Rendering is not
// timed. Args: nodes, database on/off, memory.max_working_memory, the resolution's divisor (2:
// 320x240, 1: the D435i's 640x480) and whether the graph is optimised at each update that found a
// loop or proximity link (as the live mapper does, warm-started; its time is part of that
// update's, and the "opt" columns give its mean per update and share of the block's time).
// /5000/1/1000/2/0 is the default, /5000/1/0/2/0 the time threshold alone, /5000/0/0/2/0 without
// the database (so without long-term memory), /5000/1/1000/1/1 full resolution with the
// optimisation. Run one at a time for its RSS: the allocator keeps a process's peak.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <unistd.h>

#include "mapping/mapper.hpp"
#include "sim/camera_sim.hpp"
#include "sim/pose_helpers.hpp"
#include "sim/scenario.hpp"
#include "sim/scene.hpp"

namespace fusionmap {
namespace {

double rss_mb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return -1.0;
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[static_cast<std::size_t>(q * (v.size() - 1))];
}

}  // namespace

static void BM_MapperGrowth(benchmark::State& state) {
  const int target = static_cast<int>(state.range(0));
  Scenario sc = load_scenario(resolve_scenario("coverage"));
  const GroundTruth gt = scenario_ground_truth(sc, 1);
  const Scene scene(sc.world);
  CameraIntrinsics K = sc.robot.camera;
  const int divisor = static_cast<int>(state.range(3));
  const bool optimise = state.range(4) != 0;
  K.width /= divisor;
  K.height /= divisor;
  K.fx /= divisor;
  K.fy /= divisor;
  K.cx /= divisor;
  K.cy /= divisor;
  mapping::MapperOptions opt;
  opt.nodes.linear_update_m = opt.nodes.angular_update_rad = 0.0;
  const bool with_db = state.range(1) != 0;
  opt.memory.max_working_memory = static_cast<int>(state.range(2));
  opt.memory.time_threshold_ms = 50.0;  // The bounded-time setting this benchmark measures (the default is off).
  const std::string db_path =
      (std::filesystem::temp_directory_path() / ("fusionmap_bench_" + std::to_string(::getpid()) + ".db")).string();
  for (auto _ : state) {
    std::filesystem::remove(db_path);
    std::unique_ptr<mapping::MapDatabase> db;
    if (with_db) db = std::make_unique<mapping::MapDatabase>(db_path);
    mapping::Mapper mapper(K, sc.robot, 10.0, opt, db.get());
    std::printf("%dx%d, %s\n", K.width, K.height, optimise ? "optimised at each closure" : "optimised only at the end");
    std::printf("%8s %10s %8s %8s %8s %8s %8s %8s %8s %8s %6s %6s %6s %6s %6s\n", "nodes", "t (s)", "median", "p95", "max",
                "RSS MB", "words", "words ms", "pnp ms", "opt ms", "opt %", "WM", "LTM", "moved", "back");
    double words_ms = 0, verify_ms = 0, opt_ms = 0;
    std::vector<double> update_ms;  // The mapper's own update time, plus the optimisation when it ran.
    auto closures = [](const mapping::MapRun& r) {
      return r.links_of(mapping::LinkType::kLoop) + r.links_of(mapping::LinkType::kProximity);
    };
    for (int k = 0; static_cast<int>(mapper.run().nodes.size()) < target && k / 10.0 <= sc.duration_s; ++k) {
      const double t = k / 10.0;
      const KinematicState s = gt.at(t);
      const Eigen::Isometry3d T = T_map_base(s);
      if (mapper.consider(t, T, -1.0) != mapping::FrameDecision::kNode) continue;
      const CleanRender clean = render_clean(scene, K, T * sc.robot.T_base_camera, sc.camera);
      const CameraFrame f = make_sensor_frame(clean, K, sc.camera, CameraTwist{}, 1, k);
      RgbdFrame frame;
      frame.t = t;
      frame.rgb = f.bgr;
      f.depth.convertTo(frame.depth, CV_32F, 1.0 / K.depth_scale);
      const int closures_before = closures(mapper.run());
      mapper.add_node(t, T, frame, nullptr);
      update_ms.push_back(mapper.run().update_ms.back());
      if (optimise && closures(mapper.run()) > closures_before) {
        const auto t0 = std::chrono::steady_clock::now();
        mapper.optimise();
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        update_ms.back() += ms;
        opt_ms += ms;
      }
      const std::vector<double>& ms = update_ms;
      if (ms.size() % 500 == 0) {
        const std::vector<double> block(ms.end() - 500, ms.end());
        double block_total = 0.0;
        for (double b : block) block_total += b;
        const mapping::MapRun& r = mapper.run();
        const int wm = mapper.working_memory_size();
        std::printf("%8zu %10.1f %8.1f %8.1f %8.1f %8.0f %8d %8.1f %8.1f %8.1f %6.1f %6d %6d %6d %6d\n", ms.size(), t,
                    quantile(block, 0.5), quantile(block, 0.95), *std::max_element(block.begin(), block.end()), rss_mb(),
                    r.vocabulary_words, (r.words_ms - words_ms) / 500, (r.verify_ms - verify_ms) / 500, opt_ms / 500,
                    100.0 * opt_ms / block_total, wm, static_cast<int>(r.nodes.size()) - wm, r.transferred, r.retrieved);
        words_ms = r.words_ms;
        verify_ms = r.verify_ms;
        opt_ms = 0.0;
        std::fflush(stdout);
      }
    }
    const mapping::MapRun& run = mapper.run();
    state.counters["nodes"] = static_cast<double>(run.nodes.size());
    state.counters["p95_ms"] = quantile(update_ms, 0.95);
    state.counters["median_ms"] = quantile(update_ms, 0.5);
    state.counters["proximity_links"] = run.links_of(mapping::LinkType::kProximity);
    state.counters["loop_links"] = run.links_of(mapping::LinkType::kLoop);
    state.counters["words"] = run.vocabulary_words;
    state.counters["rss_mb"] = rss_mb();
    state.counters["transferred"] = run.transferred;
    state.counters["retrieved"] = run.retrieved;
  }
  std::filesystem::remove(db_path);
  std::filesystem::remove(db_path + "-wal");
  std::filesystem::remove(db_path + "-shm");
}
// Args: nodes, with the database (and so long-term memory), memory.max_working_memory, the
// resolution's divisor, the optimisation at closures.
BENCHMARK(BM_MapperGrowth)
    ->Args({5000, 1, 1000, 2, 0})
    ->Args({5000, 1, 0, 2, 0})
    ->Args({5000, 0, 0, 2, 0})
    ->Args({5000, 1, 1000, 1, 1})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace fusionmap

namespace fusionmap {

// The cost of a node's commit to the map database with synchronous=normal (0) and full (1): one
// iteration is what the mapper writes per node, MapDatabase::add_node (a 640x480 rendered frame
// encoded to JPEG and 16-bit PNG, its odometry link, 500 word ids and a local grid of 4,000
// points) and add_statistics, into a fresh database in the temporary directory (TMPDIR picks
// the disk). Wall time: an fsync waits for the disk without using the CPU. The difference of the
// two is the cost of flushing every node to the disk.
static void BM_NodeCommit(benchmark::State& state) {
  const mapping::Synchronous sync = state.range(0) ? mapping::Synchronous::kFull : mapping::Synchronous::kNormal;
  Scenario sc = load_scenario(resolve_scenario("coverage"));
  const GroundTruth gt = scenario_ground_truth(sc, 1);
  const Scene scene(sc.world);
  const CameraIntrinsics& K = sc.robot.camera;
  std::vector<RgbdFrame> frames;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Isometry3d T = T_map_base(gt.at(5.0 * k));
    const CameraFrame f = make_sensor_frame(render_clean(scene, K, T * sc.robot.T_base_camera, sc.camera), K, sc.camera,
                                            CameraTwist{}, 1, k);
    RgbdFrame frame;
    frame.rgb = f.bgr;
    f.depth.convertTo(frame.depth, CV_32F, 1.0 / K.depth_scale);
    frames.push_back(frame);
  }
  std::vector<int> words(500);
  for (int i = 0; i < 500; ++i) words[i] = (37 * i) % 20000;
  mapping::LocalGrid grid;
  for (int i = 0; i < 2000; ++i) {
    grid.obstacles.emplace_back(0.01f * i, 1.0f);
    grid.ground.emplace_back(0.01f * i, 0.5f);
  }
  mapping::NodeExtras extras;
  extras.words = &words;
  extras.grid = &grid;
  const std::string path =
      (std::filesystem::temp_directory_path() / ("fusionmap_commit_" + std::to_string(::getpid()) + ".db")).string();
  const auto remove_db = [&] {
    for (const char* ext : {"", "-wal", "-shm"}) std::filesystem::remove(path + ext);
  };
  remove_db();
  {
    mapping::MapDatabase db(path, sync);
    int id = 0;
    for (auto _ : state) {
      ++id;
      std::vector<mapping::Link> links;
      if (id > 1) links.push_back({id - 2, id - 1, mapping::LinkType::kOdometry, {0.1, 0.0, 0.0}, Eigen::Matrix3d::Identity()});
      db.add_node(id, 0.1 * id, Eigen::Isometry3d::Identity(), frames[id % frames.size()], 1000.0, links, extras);
      db.add_statistics(id, {20.0, id, 0});
    }
  }
  // Closed: the WAL is checkpointed into the file.
  state.counters["kB_per_node"] = static_cast<double>(std::filesystem::file_size(path)) / 1e3 / state.iterations();
  remove_db();
}
BENCHMARK(BM_NodeCommit)->Arg(0)->Arg(1)->Iterations(300)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace fusionmap
