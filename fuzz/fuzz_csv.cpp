// libFuzzer target: the dataset's CSV readers, TUM and EuRoC trajectories and the dashboard log.
// The first byte picks the reader; the rest is the file.
#include "core/error.hpp"
#include "fuzz_util.hpp"
#include "io/dataset.hpp"
#include "io/marvelmind_dashboard.hpp"
#include "io/trajectory_io.hpp"

using namespace fusionmap;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const int which = data[0] % 12;
  const std::string path = fuzz::write_scratch(data + 1, size - 1, which == 9 ? ".csv" : ".txt");
  try {
    switch (which) {
      case 0: (void)read_ips(path); break;
      case 1: (void)read_ips_ranges(path); break;
      case 2: (void)read_ips_heading(path); break;
      case 3: (void)read_wheels(path); break;
      case 4: (void)read_wheels(path, 16); break;
      case 5: (void)read_imu(path); break;
      case 6: (void)read_twist(path); break;
      case 7: (void)read_wheel_speeds(path); break;
      case 8: (void)read_tum(path); break;
      case 9: (void)read_euroc_groundtruth(path); break;
      case 10: (void)read_body_twist(path); break;
      case 11: (void)read_dashboard_log(path); break;
    }
  } catch (const Error&) {
  }
  return 0;
}
