#pragma once
// Experiment 4's part of the report (mapping_time_report.cpp): its JSON, its summary rows, its
// HTML section and its plot. Internal to src/experiment.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "experiment/paper_experiment.hpp"
#include "experiment/paper_figures.hpp"

namespace fusionmap::experiment {

nlohmann::json mapping_time_json(const PaperResults& r);
/// The summary table's rows (markdown, five columns).
std::string mapping_time_rows(const PaperResults& r);
/// The report's section: the model's parameters, the runs, the interventions.
std::string mapping_time_html(const PaperResults& r);
/// Writes the coverage-over-time data and returns the gnuplot script (name, body).
std::pair<std::string, std::string> mapping_time_plot(const PaperResults& r, const std::filesystem::path& dir);

}  // namespace fusionmap::experiment
