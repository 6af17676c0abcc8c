#include "fusion/source_health.hpp"

#include <fmt/format.h>

namespace fusionmap::fusion {

SourceHealthMonitor::SourceHealthMonitor(std::vector<std::string> topics, SourceHealthOptions o)
    : topics_(std::move(topics)), o_(o), counts_(topics_.size()) {}

void SourceHealthMonitor::received(int source, double t_receipt) {
  if (source < 0 || source >= static_cast<int>(counts_.size())) return;
  Counts& c = counts_[source];
  ++c.messages;
  c.last = std::max(c.last, t_receipt);
  c.recent.push_back(t_receipt);
  while (!c.recent.empty() && c.recent.front() < c.last - o_.rate_window_s) c.recent.pop_front();
}

std::vector<SourceHealth> SourceHealthMonitor::report(double now, const std::vector<SensorStats>& stats) const {
  std::vector<SourceHealth> out;
  for (std::size_t i = 0; i < counts_.size(); ++i) {
    const Counts& c = counts_[i];
    SourceHealth h;
    h.topic = topics_[i];
    h.messages = c.messages;
    if (i < stats.size()) h.stats = stats[i];
    long in_window = 0;
    for (double t : c.recent) in_window += t >= now - o_.rate_window_s;
    h.rate_hz = static_cast<double>(in_window) / o_.rate_window_s;
    h.silent_s = c.messages > 0 ? now - c.last : -1.0;
    const SensorStats& s = h.stats;
    const long outcomes = s.accepted + s.rejected_gate + s.rejected_other + s.too_old + s.duplicate + s.time_jump;
    const double gated = outcomes > 0 ? static_cast<double>(s.rejected_gate) / outcomes : 0.0;
    const double too_old = outcomes > 0 ? static_cast<double>(s.too_old) / outcomes : 0.0;
    if (c.messages == 0) {
      h.level = HealthLevel::kWarn;
      h.message = "no message yet";
    } else if (h.silent_s > o_.silent_after_s) {
      h.level = HealthLevel::kWarn;
      h.message = fmt::format("no message for {:.1f} s", h.silent_s);
    } else if (gated > o_.max_gated) {
      h.level = HealthLevel::kWarn;
      h.message = fmt::format("{:.0f} % of its measurements gated", 100.0 * gated);
    } else if (too_old > o_.max_too_old) {
      h.level = HealthLevel::kWarn;
      h.message = fmt::format("{:.0f} % of its measurements arrived too late (history_length)", 100.0 * too_old);
    } else {
      h.message = fmt::format("{:.1f} Hz", h.rate_hz);
    }
    out.push_back(h);
  }
  return out;
}

}  // namespace fusionmap::fusion
