#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "eval/metrics.hpp"
#include "io/csv.hpp"
#include "io/trajectory_io.hpp"

namespace fusionmap::app {

namespace {
nlohmann::json stats_json(const ErrorStats& s) {
  return {{"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median}, {"std", s.std},
          {"min", s.min},   {"max", s.max},   {"sse", s.sse},       {"n", s.n}};
}
}  // namespace

Runner add_eval(CLI::App& app) {
  struct Opts {
    std::string gt;
    std::vector<std::string> est;
    std::string align = "se3";
    std::size_t n_align = 0;
    double max_diff = 0.01;
    double offset = 0.0;
    std::string out;
  };
  auto o = std::make_shared<Opts>();
  app.add_option("--gt", o->gt, "Ground-truth trajectory (TUM, or EuRoC .csv)")->required();
  app.add_option("--est", o->est, "Estimated trajectories (TUM, or EuRoC .csv); repeat for several")->required();
  app.add_option("--align", o->align, "Alignment: none, origin, se2, se3, sim3, posyaw")->capture_default_str();
  app.add_option("--n-align", o->n_align, "Align on the first N matched poses only (0 = all)")->capture_default_str();
  app.add_option("--max-diff", o->max_diff, "Largest time difference for matching poses, s")->capture_default_str();
  app.add_option("--offset", o->offset, "Time offset added to the estimates' stamps, s")->capture_default_str();
  app.add_option("--out", o->out, "Output directory for results.json");
  return [o]() {
    const Trajectory gt = read_trajectory(o->gt);
    AteOptions opt;
    opt.align = parse_align_mode(o->align);
    opt.n_align = o->n_align;
    opt.association.max_diff_s = o->max_diff;
    opt.association.offset_s = o->offset;
    nlohmann::json results = nlohmann::json::array();
    fmt::print("{:<28} {:>7} {:>10} {:>10} {:>10} {:>10} {:>10}\n", "estimate", "matched", "ATE mean", "rmse",
               "median", "std", "max");
    for (const auto& path : o->est) {
      const AteResult r = compute_ate(gt, read_trajectory(path), opt);
      const auto& s = r.translation_m;
      fmt::print("{:<28} {:>7} {:>9.4f}m {:>9.4f}m {:>9.4f}m {:>9.4f}m {:>9.4f}m\n",
                 std::filesystem::path(path).filename().string(), r.matched, s.mean, s.rmse, s.median, s.std, s.max);
      results.push_back({{"estimate", path},
                         {"matched", r.matched},
                         {"align", o->align},
                         {"scale", r.alignment.scale},
                         {"R", {{r.alignment.R(0, 0), r.alignment.R(0, 1), r.alignment.R(0, 2)},
                                {r.alignment.R(1, 0), r.alignment.R(1, 1), r.alignment.R(1, 2)},
                                {r.alignment.R(2, 0), r.alignment.R(2, 1), r.alignment.R(2, 2)}}},
                         {"t", {r.alignment.t.x(), r.alignment.t.y(), r.alignment.t.z()}},
                         {"ate_translation_m", stats_json(r.translation_m)},
                         {"ate_rotation_deg", stats_json(r.rotation_deg)}});
    }
    if (!o->out.empty()) {
      std::filesystem::create_directories(o->out);
      const nlohmann::json doc = {{"groundtruth", o->gt}, {"results", results}};
      write_text_file((std::filesystem::path(o->out) / "results.json").string(), doc.dump(2) + "\n");
      spdlog::info("wrote {}/results.json", o->out);
    }
    return 0;
  };
}

}  // namespace fusionmap::app
