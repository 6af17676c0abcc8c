// The mapper's memory policy (RTAB-Map's idea, our rule): what leaves working memory when an
// update is too slow or working memory too large, and what a loop closure brings back.
#include <algorithm>

#include "mapping/mapper.hpp"

namespace fusionmap::mapping {

void Mapper::linked_to(int j) {
  ++run_.nodes[j].loop_links;
  run_.nodes[j].last_used_t = stamps_.back();
  // Its neighbours in time are likely to be seen next: bring them back from long-term memory.
  for (int k : {j - 1, j + 1}) {
    if (k >= 0 && k < static_cast<int>(run_.nodes.size()) && !run_.nodes[k].in_working_memory) retrieve(k);
  }
}

void Mapper::manage_memory(double update_ms, double t_now) {
  if (!db_) return;  // Long-term memory is the database.
  const MemoryOptions& m = opt_.memory;
  const bool slow = m.time_threshold_ms > 0 && update_ms > m.time_threshold_ms;
  // Candidates: in working memory, older than short-term memory and not retrieved or linked to
  // within that time either; fewest loop links first, then oldest.
  std::vector<int> candidates;
  const int newest = static_cast<int>(run_.nodes.size()) - 1;
  for (int i = 0; i < newest; ++i) {
    const MapNode& n = run_.nodes[i];
    if (n.in_working_memory && std::max(n.t, n.last_used_t) < t_now - opt_.graph.stm_seconds) candidates.push_back(i);
  }
  int excess = 0;
  if (m.max_working_memory > 0) excess = std::max(0, static_cast<int>(candidates.size()) - m.max_working_memory);
  const int count = std::min(static_cast<int>(candidates.size()), std::max(excess, slow ? m.transfer_batch : 0));
  if (count == 0) return;
  std::stable_sort(candidates.begin(), candidates.end(),
                   [&](int a, int b) { return run_.nodes[a].loop_links < run_.nodes[b].loop_links; });
  for (int k = 0; k < count; ++k) transfer(candidates[k]);
}

}  // namespace fusionmap::mapping
