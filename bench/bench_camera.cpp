// Rendering the D435i stream: one frame's stages, and a whole 60 s paper scenario with images
// written (target: under 2 minutes on the 2-core machine).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "io/png_writer.hpp"
#include "sim/camera_sim.hpp"
#include "sim/camera_writer.hpp"
#include "sim/pose_helpers.hpp"

namespace fusionmap {

namespace {
struct FrameSetup {
  Scenario sc = load_scenario(resolve_scenario("paper_v030_w078"));
  Scene scene{sc.world};
  Eigen::Isometry3d T_map_camera = T_map_base(KinematicState{0, 1.5, 1.2, 0.3}) * sc.robot.T_base_camera;
};
}  // namespace

static void BM_CameraRenderClean(benchmark::State& state) {
  FrameSetup s;
  for (auto _ : state) {
    CleanRender r = render_clean(s.scene, s.sc.robot.camera, s.T_map_camera, s.sc.camera);
    benchmark::DoNotOptimize(r.depth_m.data);
  }
}
BENCHMARK(BM_CameraRenderClean)->Unit(benchmark::kMillisecond);

/// The camera at 0.3 m/s forward (optical z) turning at 0.78 rad/s (about optical -y).
const CameraTwist kTurning{Eigen::Vector3d(0, 0, 0.3), Eigen::Vector3d(0, -0.78, 0)};

static void BM_CameraSensorFrame(benchmark::State& state) {
  FrameSetup s;
  const CleanRender r = render_clean(s.scene, s.sc.robot.camera, s.T_map_camera, s.sc.camera);
  int k = 0;
  for (auto _ : state) {
    CameraFrame f = make_sensor_frame(r, s.sc.robot.camera, s.sc.camera, kTurning, 1, k++);
    benchmark::DoNotOptimize(f.depth.data);
  }
}
BENCHMARK(BM_CameraSensorFrame)->Unit(benchmark::kMillisecond);

static void BM_CameraEncodePng(benchmark::State& state) {
  FrameSetup s;
  const CleanRender r = render_clean(s.scene, s.sc.robot.camera, s.T_map_camera, s.sc.camera);
  const CameraFrame f = make_sensor_frame(r, s.sc.robot.camera, s.sc.camera, kTurning, 1, 0);
  const auto dir = std::filesystem::temp_directory_path();
  for (auto _ : state) {
    if (state.range(0) != 1) {
      const PngCompression c = state.range(0) == 0 ? PngCompression::kHuffman : PngCompression::kStored;
      write_png_fast((dir / "fusionmap_bench_rgb.png").string(), f.bgr, c);
      write_png_fast((dir / "fusionmap_bench_depth.png").string(), f.depth, c);
    } else {
      cv::imwrite((dir / "fusionmap_bench_rgb.png").string(), f.bgr, {cv::IMWRITE_PNG_COMPRESSION, 1});
      cv::imwrite((dir / "fusionmap_bench_depth.png").string(), f.depth, {cv::IMWRITE_PNG_COMPRESSION, 1});
    }
  }
  state.SetLabel(state.range(0) == 0 ? "libpng Sub + Huffman (ours)" : state.range(0) == 1 ? "cv::imwrite level 1" : "libpng stored (ours, scratch)");
}
/// Colour + depth PNG of one frame: arg 0 = our writer, 1 = OpenCV's, 2 = ours uncompressed.
BENCHMARK(BM_CameraEncodePng)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

/// Reading the frame's two PNGs back (cv::imread, as the RGB-D reader does): arg 0 = written
/// Huffman-only, 2 = stored.
static void BM_CameraDecodePng(benchmark::State& state) {
  FrameSetup s;
  const CleanRender r = render_clean(s.scene, s.sc.robot.camera, s.T_map_camera, s.sc.camera);
  const CameraFrame f = make_sensor_frame(r, s.sc.robot.camera, s.sc.camera, kTurning, 1, 0);
  const auto dir = std::filesystem::temp_directory_path();
  const PngCompression c = state.range(0) == 0 ? PngCompression::kHuffman : PngCompression::kStored;
  write_png_fast((dir / "fusionmap_bench_rgb.png").string(), f.bgr, c);
  write_png_fast((dir / "fusionmap_bench_depth.png").string(), f.depth, c);
  for (auto _ : state) {
    cv::Mat bgr = cv::imread((dir / "fusionmap_bench_rgb.png").string(), cv::IMREAD_COLOR);
    cv::Mat depth = cv::imread((dir / "fusionmap_bench_depth.png").string(), cv::IMREAD_UNCHANGED);
    benchmark::DoNotOptimize(depth.data);
  }
  state.counters["bytes"] = static_cast<double>(std::filesystem::file_size(dir / "fusionmap_bench_rgb.png") +
                                                std::filesystem::file_size(dir / "fusionmap_bench_depth.png"));
}
BENCHMARK(BM_CameraDecodePng)->Arg(0)->Arg(2)->Unit(benchmark::kMillisecond);

/// Frames of the 60 s paper_v030_w078 stream at 30 Hz, in memory as the experiments' full-rate VO
/// reads them: one frame a second (straights, arcs and the start's turn), one thread. The figure
/// that decides the experiments' time (docs/experiments.md).
static void BM_CameraStreamFrames(benchmark::State& state) {
  Scenario sc = load_scenario(resolve_scenario("paper_v030_w078"));
  sc.camera.rate_hz = 30.0;
  const std::string dir = (std::filesystem::temp_directory_path() / "fusionmap_bench_stream").string();
  const CameraStream stream(sc, 1, dir, true);
  int frames = 0;
  for (auto _ : state) {
    for (int k = 0; k < stream.size(); k += 30, ++frames) {
      CameraFrame f = stream.render_frame(k);
      benchmark::DoNotOptimize(f.depth.data);
    }
  }
  state.counters["frames"] = frames;
  state.counters["s_per_frame"] = benchmark::Counter(frames, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_CameraStreamFrames)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

/// The whole 60 s scenario at 30 Hz, on every core, files written (arg: scenario duration, s).
static void BM_CameraWriteScenario(benchmark::State& state) {
  Scenario sc = load_scenario(resolve_scenario("paper_v030_w078"));
  sc.duration_s = static_cast<double>(state.range(0));
  const std::string dir = (std::filesystem::temp_directory_path() / "fusionmap_bench_camera").string();
  int frames = 0;
  for (auto _ : state) frames += write_camera_stream(sc, 1, dir, 0).frames;
  state.counters["frames_per_s"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_CameraWriteScenario)->Arg(60)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace fusionmap
