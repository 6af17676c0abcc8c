#pragma once
// The report's reading of itself: for each of the paper's four claims, whether our runs
// reproduce it, with the figure that decides it and why (docs/experiments.md, "Verdicts").
// Every ratio is a ratio of means with a paired bootstrap interval (report_stats.hpp).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "experiment/paper_experiment.hpp"

namespace fusionmap::experiment {

enum class Outcome { kReproduced, kPartly, kNot };
/// "reproduced", "partly", "not reproduced".
std::string to_string(Outcome o);

struct Verdict {
  std::string experiment;  ///< "1, at rest (Fig. 2)".
  std::string claim;       ///< The paper's claim, with its figure.
  Outcome outcome = Outcome::kNot;
  std::string figure;      ///< The figure that decides it, with its interval.
  std::string why;         ///< One sentence.
};

/// The verdicts on the groups of runs that ran (a group that did not run gives no verdict).
///  1. At rest the fused position is the steadier: base/proposed position std; reproduced when
///     its interval lies above 1, not when below, partly otherwise.
///  2. ATE 9-36x lower: base/proposed ATE per setting; reproduced when every setting's interval
///     lies above 1 and meets 9-36x, partly when every one lies above 1, not otherwise.
///  3. 2.24x the points: proposed/base points of the scan; reproduced when the interval lies
///     above 1 and holds 2.24, partly when it lies above 1, not otherwise.
///  4. Mapping 1.43x faster (158 s vs 110.4 s, data complete): with every run complete as
///     claim 3 with 1.43; a base that never completes makes the ratio a lower bound, partly
///     when that lies above 1; a proposed run that never completes, not.
std::vector<Verdict> paper_verdicts(const PaperResults& r);

/// The verdicts as a markdown table (four columns) and as JSON.
std::string verdicts_markdown(const std::vector<Verdict>& v);
nlohmann::json verdicts_json(const std::vector<Verdict>& v);

}  // namespace fusionmap::experiment
