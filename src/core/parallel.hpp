#pragma once
// Runs independent tasks on a few threads: the camera's frames, the experiments' runs.
#include <functional>
#include <vector>

namespace fusionmap {

/// The thread count to use for a `threads` option: itself when > 0, else every core (at least 1).
int resolve_threads(int threads);

/// Calls task(i) for every i in `order` on `threads` threads (resolve_threads), each thread
/// taking the next index of `order` as it becomes free: put the longest tasks first and the
/// threads finish together. The tasks must be independent. The first exception a task throws is
/// rethrown here after every running task has finished; the tasks not yet started are skipped.
void parallel_for(const std::vector<int>& order, int threads, const std::function<void(int)>& task);

/// The same over 0 .. n - 1 in that order.
void parallel_for(int n, int threads, const std::function<void(int)>& task);

}  // namespace fusionmap
