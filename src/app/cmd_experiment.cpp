// fusionmap experiment paper: the paper's experiments on the simulated robot and room.
#include <spdlog/spdlog.h>

#include <fmt/ranges.h>

#include <filesystem>

#include "app/commands.hpp"
#include "core/error.hpp"
#include "experiment/paper_experiment.hpp"

namespace fusionmap::app {

namespace fs = std::filesystem;

Runner add_experiment(CLI::App& app) {
  struct Opts {
    std::string which, out;
    int seeds = 5, density_seeds = 10, threads = 0;
    uint64_t first_seed = 1;
    bool quick = false;
    std::vector<std::string> only;
  };
  auto o = std::make_shared<Opts>();
  app.add_option("EXPERIMENT", o->which, "Which: paper (the paper's experiments 1-4, and the rows beyond it)")->required();
  app.add_option("--seeds", o->seeds, "Seeds per experiment and setting")->capture_default_str();
  app.add_option("--density-seeds", o->density_seeds, "Seeds of experiment 3 (map density; cheap), at least --seeds")
      ->capture_default_str();
  app.add_option("--first-seed", o->first_seed, "The first seed")->capture_default_str();
  app.add_flag("--quick", o->quick, "1 seed and short runs (CI)");
  app.add_option("--threads", o->threads, "Runs at once (0: every core); the results do not depend on it")
      ->capture_default_str();
  app.add_option("--only", o->only,
                 "Run only these groups of runs (rest, trajectory, density, stress, mapping_time, mapping_stress), to time or check a part: "
                 "their progress is logged, no report is written");
  app.add_option("--out", o->out, "Output directory: report.html, results.json, results.md, plots/, runs/ (the trajectories and clouds scored)")->required();
  return [o]() {
    if (o->which != "paper") throw Error(fmt::format("experiment: unknown experiment '{}' (there is: paper)", o->which));
    if (o->seeds < 1) throw Error(fmt::format("--seeds: {} is not a number of seeds >= 1", o->seeds));
    if (o->density_seeds < 1) throw Error(fmt::format("--density-seeds: {} is not a number of seeds >= 1", o->density_seeds));
    fs::create_directories(o->out);
    experiment::PaperOptions opt;
    opt.seeds = o->seeds;
    opt.density_seeds = o->density_seeds;
    opt.first_seed = o->first_seed;
    opt.quick = o->quick;
    opt.threads = o->threads;
    opt.only = {o->only.begin(), o->only.end()};
    opt.work_dir = (fs::path(o->out) / "scratch").string();
    const experiment::PaperResults r =
        experiment::run_paper_experiments(opt, [](const std::string& m) { spdlog::info("{}", m); });
    fs::remove_all(opt.work_dir);
    if (!opt.only.empty()) {
      spdlog::info("ran only {} in {:.0f} s: no report written (it needs every group)", fmt::join(o->only, ", "), r.wall_s);
      return 0;
    }
    std::string command = fmt::format("fusionmap experiment paper --seeds {} --density-seeds {} --first-seed {}{} --out {}",
                                      o->seeds, o->density_seeds, o->first_seed, o->quick ? " --quick" : "", o->out);
    experiment::write_paper_report(r, o->out, command);
    spdlog::info("wrote {0}/report.html, {0}/results.json and {0}/results.md in {1:.0f} s", o->out, r.wall_s);
    return 0;
  };
}

}  // namespace fusionmap::app
