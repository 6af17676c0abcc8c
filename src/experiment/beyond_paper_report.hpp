#pragma once
// The report's rows beyond the paper (beyond_paper_report.cpp): the offline smoother, the
// tightly coupled raw ranges and the IPS stress runs; and the assumptions every run makes. Internal to src/experiment.
#include <nlohmann/json.hpp>
#include <string>

#include "experiment/paper_experiment.hpp"

namespace fusionmap::experiment {

nlohmann::json stress_json(const PaperResults& r);
/// The summary table's rows (markdown, five columns).
std::string beyond_paper_rows(const PaperResults& r);
/// The report's section.
std::string beyond_paper_html(const PaperResults& r);
/// The simulation's assumptions (room, sensors, rates, noise), from the default scenario settings.
std::string assumptions_html();

}  // namespace fusionmap::experiment
