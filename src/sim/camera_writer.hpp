#pragma once
// Renders a scenario's camera stream into a dataset directory in the TUM RGB-D layout:
//   rgb/<t>.png (or .jpg), depth/<t>.png (16-bit, units of 1 / depth_scale m), rgb.txt, depth.txt.
// Frames are rendered in parallel; each frame's noise comes from its own seeded streams, so the
// files are byte-identical for any thread count.
#include <cstdint>
#include <functional>
#include <string>

#include "sim/scenario.hpp"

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
CameraWriteStats write_camera_stream(const Scenario& sc, uint64_t seed, const std::string& dir, int threads,
                                     const ProgressFn& progress = {}, double render_from_s = 0.0);

/// Stamps of the camera frames of a scenario: k / rate_hz up to its duration.
std::vector<double> camera_stamps(const Scenario& sc);

}  // namespace fusionmap
