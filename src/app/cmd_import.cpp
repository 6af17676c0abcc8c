// `import-rsf`: a libRSF text recording (range2 / odom2diff / point2 lines, e.g. the Labyrinth
// UWB dataset) as a fusionmap dataset directory (io/librsf.hpp, docs/dataset_format.md).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <memory>
#include <optional>

#include "app/commands.hpp"
#include "io/librsf.hpp"

namespace fusionmap::app {

Runner add_import_rsf(CLI::App& app) {
  struct Opts {
    std::string input, truth, out;
    bool force = false;
  };
  auto o = std::make_shared<Opts>();
  app.add_option("input", o->input, "libRSF text file (range2 and odom2diff lines; point2 lines are the ground truth)")
      ->required();
  app.add_option("--truth", o->truth, "Ground truth in its own libRSF file (point2 lines)");
  app.add_option("--out", o->out, "Dataset directory to write")->required();
  app.add_flag("--force", o->force, "Write into an output directory that is not empty");
  return [o]() {
    RsfImportOptions opt;
    if (!o->truth.empty()) opt.truth = o->truth;
    opt.force = o->force;
    const RsfImport imp = import_librsf(o->input, o->out, opt);
    const Dataset& d = imp.dataset;
    spdlog::info("{}: {} ranges to {} anchors, {} wheel-speed rows, {} ground-truth poses", o->input,
                 d.ips_ranges.size(), imp.anchors.size(), d.wheel_speeds.size(), d.groundtruth.size());
    for (const auto& [id, p] : imp.anchors) spdlog::info("  anchor {}: [{}, {}, {}] m", id, p.x(), p.y(), p.z());
    if (imp.wheelbase_m) spdlog::info("  wheelbase {} m", *imp.wheelbase_m);
    if (imp.lateral_speeds_dropped > 0) {
      spdlog::warn("{} odom2diff lines have a lateral speed v_y other than 0: the dataset has no v_y, it was dropped",
                   imp.lateral_speeds_dropped);
    }
    spdlog::info("wrote {}: {}", o->out, fmt::join(imp.files, ", "));
    return 0;
  };
}

}  // namespace fusionmap::app
