// The benchmark's robot_localization reference (bench/robot_localization_core.hpp) must compute
// the estimate our 3D filter computes, or the speed ratio would compare different work.
#include <gtest/gtest.h>

#include "fusion/ekf.hpp"
#include "robot_localization_core.hpp"

namespace fusionmap::fusion {

namespace {
Vec<15> run_ours(const std::vector<Measurement>& ms) {
  Ekf<Full3DMotionModel> f;
  f.reset(Vec<15>::Zero(), Mat<15>::Identity() * 0.1, 0.0);
  f.set_process_noise(Mat<15>::Identity() * 0.01);
  for (const Measurement& m : ms) {
    f.predict_to(m.t);
    EXPECT_TRUE(f.correct(m, kNoGate).accepted);
  }
  return f.x();
}
}  // namespace

TEST(RobotLocalizationReference, BothLevelsMatchOurFilterOnTheBenchmarkStream) {
  const std::vector<Measurement> ms = bench::full3d_stream(2000);
  const Vec<15> ours = run_ours(ms);
  bench::RobotLocalizationCore arithmetic(bench::RobotLocalizationCore::Level::kArithmetic);
  bench::RobotLocalizationCore core(bench::RobotLocalizationCore::Level::kFullCore);
  for (const Measurement& m : ms) {
    arithmetic.predict_to(m.t);
    arithmetic.correct(m);
  }
  for (const bench::FullSizeMeasurement& m : bench::to_full_size(ms)) {
    core.predict_to(m.t);
    core.correct(m);
  }
  // The robot moves (vx near 0.5 m/s for 10 s), so the comparison covers the position rows.
  EXPECT_GT(ours[Full3DState::kX], 1.0);
  EXPECT_LT((arithmetic.x() - ours).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((core.x() - ours).cwiseAbs().maxCoeff(), 1e-9);
}

}  // namespace fusionmap::fusion
