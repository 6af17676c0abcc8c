// Filter throughput on one core.
//  - Planar: predict + correct per measurement over a real IPS / wheel / IMU mix from a simulated
//    paper run (target: >= 1,000,000 measurements per second).
//  - Full3D: predict + correct with robot_localization-like inputs: an IMU message as its three
//    parts (orientation, angular velocity, linear acceleration; 3 variables each, as
//    robot_localization splits it) and a 4-variable wheel twist. robot_localization's EKF core takes about 13 us
//    per predict + correct on these machines; the target is 10x that rate. BM_Full3DDenseDynamicBaseline
//    runs that core's arithmetic on the same stream, for a ratio measured in the same run.
#include <benchmark/benchmark.h>

#include <algorithm>

#include "core/rng.hpp"
#include "fusion/ekf.hpp"
#include "fusion/engine.hpp"
#include "fusion/preprocess.hpp"
#include "sim/simulator.hpp"

namespace fusionmap::fusion {

namespace {
std::vector<Measurement> paper_mix() {
  const SimulationResult sim = simulate(load_scenario(resolve_scenario("paper_v030_w078")), 1);
  FusionConfig cfg = default_fusion_config();
  cfg.finalize();
  PreprocessReport rep;
  std::vector<Measurement> ms = make_measurements(sim.dataset, cfg, rep);
  std::stable_sort(ms.begin(), ms.end(), process_before);
  return ms;
}

template <class Model>
Ekf<Model> fresh_filter(const Vec<Model::N>& x0, double t0) {
  Ekf<Model> f;
  f.reset(x0, Mat<Model::N>::Identity() * 0.1, t0);
  f.set_process_noise(Mat<Model::N>::Identity() * 0.01);
  return f;
}
/// robot_localization-like 3D inputs at 200 Hz: an IMU message as its three parts (orientation,
/// angular velocity, linear acceleration; 3 variables each) and a 4-variable wheel twist.
std::vector<Measurement> full3d_stream() {
  using S = Full3DState;
  Rng rng(1);
  std::vector<Measurement> ms;
  for (int k = 0; k < 20000; ++k) {
    Measurement m;
    m.t = 0.005 * k;
    m.kind = MeasKind::kDirect;
    if (k % 4 != 3) {  // IMU parts: roll pitch yaw, or their rates, or linear accelerations.
      const int first[3] = {S::kRoll, S::kVroll, S::kAx};
      m.z.resize(3);
      for (int i = 0; i < 3; ++i) {
        m.z[i] = rng.normal(0.0, 0.01);
        m.index[i] = first[k % 4] + i;
      }
      m.R = MeasMat::Identity(3, 3) * 1e-3;
    } else {  // Wheel odometry twist: vx vy vz vyaw.
      const int idx[4] = {S::kVx, S::kVy, S::kVz, S::kVyaw};
      m.z.resize(4);
      for (int i = 0; i < 4; ++i) {
        m.z[i] = (i == 0 ? 0.5 : 0.0) + rng.normal(0.0, 0.01);
        m.index[i] = idx[i];
      }
      m.R = MeasMat::Identity(4, 4) * 1e-3;
    }
    ms.push_back(m);
  }
  return ms;
}

/// The arithmetic of robot_localization's EKF core, for a same-machine, same-run reference:
/// dynamic-size Eigen matrices, a dense J P J^T + Q dt predict, and a correction that builds the
/// measured subset, inverts H P H^T + R in full and applies the dense Joseph form
/// (I - KH) P (I - KH)^T + K R K^T. The Jacobian and state step are ours (the same model).
class DenseDynamicEkf {
 public:
  DenseDynamicEkf() : x_(Eigen::VectorXd::Zero(15)), P_(Eigen::MatrixXd::Identity(15, 15) * 0.1),
                      Q_(Eigen::MatrixXd::Identity(15, 15) * 0.01), I_(Eigen::MatrixXd::Identity(15, 15)) {}

  void predict_to(double t) {
    const double dt = t - t_;
    if (!(dt > 0)) return;
    Vec<15> x = x_;
    Mat<15> F;
    Full3DMotionModel::predict(x, dt, &F);
    x_ = x;
    const Eigen::MatrixXd J = F;
    P_ = J * P_ * J.transpose();
    P_.noalias() += dt * Q_;
    t_ = t;
  }

  void correct(const Measurement& m) {
    const int n = static_cast<int>(m.z.size());
    Eigen::VectorXd z(n), hx(n);
    Eigen::MatrixXd R(n, n), H = Eigen::MatrixXd::Zero(n, 15);
    for (int i = 0; i < n; ++i) {
      z(i) = m.z[i];
      hx(i) = x_(m.index[i]);
      for (int j = 0; j < n; ++j) R(i, j) = m.R(i, j);
      H(i, m.index[i]) = 1.0;
    }
    const Eigen::MatrixXd PHt = P_ * H.transpose();
    const Eigen::MatrixXd S_inv = (H * PHt + R).inverse();
    const Eigen::MatrixXd K = PHt * S_inv;
    x_.noalias() += K * (z - hx);
    Eigen::MatrixXd gain_residual = I_;
    gain_residual.noalias() -= K * H;
    P_ = gain_residual * P_ * gain_residual.transpose();
    P_.noalias() += K * R * K.transpose();
  }

  const Eigen::VectorXd& x() const { return x_; }

 private:
  Eigen::VectorXd x_;
  Eigen::MatrixXd P_, Q_, I_;
  double t_ = 0.0;
};
}  // namespace

static void BM_PlanarEkfPredictCorrect(benchmark::State& state) {
  const std::vector<Measurement> ms = paper_mix();
  Vec<PlanarState::kDim> x0 = Vec<PlanarState::kDim>::Zero();
  x0[0] = 1.5;
  x0[1] = 1.2;
  std::size_t n = 0;
  for (auto _ : state) {
    Ekf<PlanarMotionModel> f = fresh_filter<PlanarMotionModel>(x0, ms.front().t);
    for (const Measurement& m : ms) {
      f.predict_to(m.t);
      benchmark::DoNotOptimize(f.correct(m, 4.0));
    }
    n += ms.size();
  }
  state.counters["measurements_per_s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PlanarEkfPredictCorrect)->Unit(benchmark::kMillisecond);

// The same mix through the full engine: history, snapshots and out-of-order handling included.
static void BM_PlanarEngineInOrder(benchmark::State& state) {
  const std::vector<Measurement> ms = paper_mix();
  EngineOptions o;
  o.sensor_names = kPlanarSensorNames;
  o.rejection_threshold = {4.0, 6.0, 8.0, 8.0};
  std::size_t n = 0;
  for (auto _ : state) {
    FusionEngine<PlanarMotionModel> e(o);
    Vec<PlanarState::kDim> x0 = Vec<PlanarState::kDim>::Zero();
    x0[0] = 1.5;
    x0[1] = 1.2;
    e.initialize(x0, Mat<PlanarState::kDim>::Identity() * 0.1, Mat<PlanarState::kDim>::Identity() * 0.01, ms.front().t);
    for (const Measurement& m : ms) benchmark::DoNotOptimize(e.push(m));
    n += ms.size();
  }
  state.counters["measurements_per_s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PlanarEngineInOrder)->Unit(benchmark::kMillisecond);

static void BM_Full3DEkfPredictCorrect(benchmark::State& state) {
  const std::vector<Measurement> ms = full3d_stream();
  std::size_t n = 0;
  for (auto _ : state) {
    Ekf<Full3DMotionModel> f = fresh_filter<Full3DMotionModel>(Vec<15>::Zero(), 0.0);
    for (const Measurement& m : ms) {
      f.predict_to(m.t);
      benchmark::DoNotOptimize(f.correct(m, kNoGate));
    }
    n += ms.size();
  }
  state.counters["predict_correct_per_s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Full3DEkfPredictCorrect)->Unit(benchmark::kMillisecond);

// The same stream through the robot_localization-style dense dynamic core above: run next to
// BM_Full3DEkfPredictCorrect, the ratio of the two rates is the speed-up on this machine now.
static void BM_Full3DDenseDynamicBaseline(benchmark::State& state) {
  const std::vector<Measurement> ms = full3d_stream();
  std::size_t n = 0;
  for (auto _ : state) {
    DenseDynamicEkf f;
    for (const Measurement& m : ms) {
      f.predict_to(m.t);
      f.correct(m);
    }
    benchmark::DoNotOptimize(f.x().data());
    n += ms.size();
  }
  state.counters["predict_correct_per_s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Full3DDenseDynamicBaseline)->Unit(benchmark::kMillisecond);

}  // namespace fusionmap::fusion
