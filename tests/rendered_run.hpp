#pragma once
// A built-in scenario simulated and rendered for the tests, the rendering shared between test
// processes. ctest runs every test in a process of its own, and several tests of one executable
// map or track the same rendered run: rendering 50 s at 10 Hz costs about 48 s of CPU, more than
// most of those tests' own work. The dataset folder (the simulator's files and the camera stream)
// is written once per build of the test executable, into FUSIONMAP_TEST_CACHE_DIR/<executable>/,
// named by the scenario, duration, camera rate and seed, and by the executable's size and
// modification time: a rebuilt executable (a changed simulator) renders afresh and removes the
// entries an older build left for the same run. The first process takes a lock, renders into a
// temporary folder and renames it into place; the others wait for the lock and read the folder.
// The folder is read-only by contract: a test writes its own files into a TempDir.
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>

#include "core/error.hpp"
#include "sim/camera_writer.hpp"
#include "sim/scenario.hpp"
#include "sim/simulator.hpp"

namespace fusionmap::test {

struct RenderedRun {
  Scenario sc;
  SimulationResult sim;  ///< Simulated in this process (about 0.5 s), not read back from the files.
  std::string dir;       ///< The dataset folder with the camera stream (shared: read only).
};

namespace detail {

/// The running executable's path, and a stamp of its size and modification time.
inline std::pair<std::filesystem::path, std::string> executable_stamp() {
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe");
  struct stat st {};
  if (::stat(exe.c_str(), &st) != 0) throw Error(fmt::format("{}: cannot stat the test executable", exe.string()));
  return {exe, fmt::format("{:x}-{:x}", static_cast<unsigned long long>(st.st_size),
                           static_cast<unsigned long long>(st.st_mtim.tv_sec) * 1000000000ull + st.st_mtim.tv_nsec)};
}

/// Holds an exclusive flock on a file for its lifetime.
class FileLock {
 public:
  explicit FileLock(const std::string& path) : fd_(::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644)) {
    if (fd_ < 0 || ::flock(fd_, LOCK_EX) != 0) throw Error(fmt::format("{}: cannot lock the render cache", path));
  }
  ~FileLock() {
    ::flock(fd_, LOCK_UN);
    ::close(fd_);
  }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_;
};

}  // namespace detail

/// `name`'s built-in scenario shortened to duration_s, its camera at rate_hz, simulated with
/// `seed`; with `dir`, written there with its camera stream rendered on every core.
inline RenderedRun simulated_run(const std::string& name, double duration_s, double rate_hz, uint64_t seed,
                                 const std::string& dir = "") {
  RenderedRun r;
  r.sc = load_scenario(resolve_scenario(name));
  r.sc.duration_s = duration_s;
  r.sc.camera.rate_hz = rate_hz;
  r.sim = simulate(r.sc, seed);
  r.dir = dir;
  if (!dir.empty()) {
    write_simulation(dir, r.sim, name, seed);
    write_camera_stream(r.sc, seed, dir, 0);
  }
  return r;
}

/// simulated_run's scenario and camera stream, rendered once per build and run into the shared
/// cache (see above).
inline RenderedRun rendered_run(const std::string& name, double duration_s, double rate_hz, uint64_t seed) {
  namespace fs = std::filesystem;
  RenderedRun r = simulated_run(name, duration_s, rate_hz, seed);

  const auto [exe, stamp] = detail::executable_stamp();
  const fs::path root = fs::path(FUSIONMAP_TEST_CACHE_DIR) / exe.filename();
  fs::create_directories(root);
  const std::string key = fmt::format("{}_{:g}s_{:g}hz_seed{}", name, duration_s, rate_hz, seed);
  const fs::path entry = root / (key + "_" + stamp);
  r.dir = entry.string();
  const detail::FileLock lock((root / (key + ".lock")).string());
  if (fs::exists(entry / "complete")) return r;
  for (const fs::directory_entry& e : fs::directory_iterator(root)) {  // Older builds' and cut renders.
    const std::string f = e.path().filename().string();
    if (e.is_directory() && f.rfind(key + "_", 0) == 0) fs::remove_all(e.path());
  }
  const fs::path tmp = root / (key + "_" + stamp + ".tmp");
  fs::create_directories(tmp);
  write_simulation(tmp.string(), r.sim, name, seed);
  write_camera_stream(r.sc, seed, tmp.string(), 0);
  std::ofstream(tmp / "complete") << "rendered by " << exe.string() << "\n";
  fs::rename(tmp, entry);
  return r;
}

}  // namespace fusionmap::test
