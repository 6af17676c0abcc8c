#pragma once
// Renders a scenario's camera stream into a dataset directory in the TUM RGB-D layout:
//   rgb/<t>.png (or .jpg), depth/<t>.png (16-bit, units of 1 / depth_scale m), rgb.txt, depth.txt.
// Frames are rendered in parallel; each frame's noise comes from its own seeded streams, so the
// files are byte-identical for any thread count.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "io/png_writer.hpp"
#include "io/rgbd.hpp"
#include "sim/scenario.hpp"
#include "sim/scene.hpp"
#include "sim/trajectory.hpp"

namespace fusionmap {

struct CameraWriteStats {
  int frames = 0;
  double valid_depth_fraction = 0.0;  ///< Mean share of pixels with depth.
};

/// Called now and then with (frames done, frames in total).
using ProgressFn = std::function<void(int, int)>;

/// `threads` <= 0 uses every core. Throws Error when a file cannot be written.
/// `render_from_s` > 0 continues a stream: frames stamped before it must already be in `dir`,
/// rendered from the same seed and the same trajectory up to that time (a run extended at its
/// end), and are listed but not rendered again (each frame's noise depends only on the seed and
/// its index, so the result is the same as rendering everything). CameraWriteStats then counts
/// the frames rendered.
/// `png`: how the PNGs are deflated (io/png_writer.hpp; kStored for scratch datasets).
CameraWriteStats write_camera_stream(const Scenario& sc, uint64_t seed, const std::string& dir, int threads,
                                     const ProgressFn& progress = {}, double render_from_s = 0.0,
                                     PngCompression png = PngCompression::kHuffman);

/// Stamps of the camera frames of a scenario: k / rate_hz up to its duration.
std::vector<double> camera_stamps(const Scenario& sc);

/// One scenario's camera stream in a dataset directory: its file lists, and each frame rendered
/// when asked. write_camera_stream renders every frame through it. As a FrameProvider it renders
/// a frame the first time a method loads it, so the experiments render only the frames their
/// methods read; those files are byte-identical to a full render's (frame k's noise depends only
/// on the seed and k).
class CameraStream : public FrameProvider {
 public:
  /// Creates dir/rgb and dir/depth. The lists are written by write_lists(). `in_memory`: as a
  /// FrameProvider, hand each frame over rendered in memory and write no files (a method that
  /// reads every frame once, as the full-rate visual odometry does, then pays no image coding).
  /// `png`: how its PNG files are deflated (kStored: larger, several times faster to write and
  /// read, for a scratch dataset that is read back and removed).
  CameraStream(const Scenario& sc, uint64_t seed, const std::string& dir, bool in_memory = false,
               PngCompression png = PngCompression::kHuffman);
  int size() const { return static_cast<int>(stamps_.size()); }
  double stamp(int k) const { return stamps_[k]; }
  std::filesystem::path rgb_path(int k) const { return root_ / rgb_names_[k]; }
  std::filesystem::path depth_path(int k) const { return root_ / depth_names_[k]; }
  /// Renders frame k (safe to call from several threads).
  CameraFrame render_frame(int k) const;
  /// Renders frame k and writes its two files; returns its share of pixels with depth. Safe to
  /// call from several threads for different frames.
  double render(int k) const;
  /// rgb.txt and depth.txt, listing every frame.
  void write_lists() const;
  /// FrameProvider: renders the entry's frame (its index) unless its files exist.
  void ensure(const RgbdEntry& e) const override;
  /// FrameProvider: in memory, renders the entry's frame each time it is loaded (byte-identical to
  /// its files); otherwise false.
  bool provide(const RgbdEntry& e, cv::Mat& bgr, cv::Mat& depth_raw) const override;
  /// Frames rendered by ensure() and provide() so far.
  long rendered_on_demand() const { return on_demand_; }

 private:
  /// Throws Error naming the entry when its index is not a frame of this stream.
  void check_index(const RgbdEntry& e) const;

  Scenario sc_;
  uint64_t seed_;
  std::filesystem::path root_;
  GroundTruth gt_;
  Scene scene_;
  std::vector<double> stamps_;
  std::vector<std::string> rgb_names_, depth_names_;
  std::vector<int> rgb_params_;
  bool in_memory_ = false;
  PngCompression png_ = PngCompression::kHuffman;
  mutable std::mutex mutex_;
  mutable std::atomic<long> on_demand_{0};
};

/// Renders frames `ks` of the stream in parallel (`threads` <= 0: every core); returns each one's
/// share of pixels with depth, in the order of ks.
std::vector<double> render_frames(const CameraStream& stream, const std::vector<int>& ks, int threads,
                                  const ProgressFn& progress = {});

/// The stream's sequence with nothing rendered yet: each entry renders its frame when loaded.
/// Writes the lists. `stream` must outlive the sequence's use.
RgbdSequence on_demand_sequence(const std::shared_ptr<const CameraStream>& stream, const std::string& dir);

}  // namespace fusionmap
