// Bag tools: `bag-info` (what a bag holds, read as a stream: any size), `dataset-to-bag` (an
// RGB-D dataset as the camera's ROS driver would have recorded it) and `sensors-to-bag` (its
// wheels, IMU and IPS as the robot's drivers would have).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <map>
#include <memory>

#include "app/commands.hpp"
#include "core/error.hpp"
#include "fusion/config.hpp"
#include "fusion/preprocess.hpp"
#include "io/dataset_bag.hpp"
#include "io/sensor_bag.hpp"
#include "io/rosbag.hpp"

namespace fusionmap::app {

namespace {
struct TopicCount {
  std::string type;
  long messages = 0;
  uint64_t bytes = 0;
  double first = 0, last = 0;
};
}  // namespace

Runner add_bag_info(CLI::App& app) {
  auto bag = std::make_shared<std::string>();
  app.add_option("bag", *bag, "ROS 1 bag (format 2.0)")->required();
  return [bag]() {
    BagReader reader(*bag);
    std::map<std::string, TopicCount> topics;
    long messages = 0;
    while (const BagMessage* m = reader.next()) {
      const BagConnection& c = reader.connection(m->connection);
      TopicCount& t = topics[c.topic];
      if (t.messages == 0) t.first = m->t_record;
      t.type = c.type;
      ++t.messages;
      t.bytes += m->data.size();
      t.last = m->t_record;
      ++messages;
    }
    fmt::print("{}: {:.1f} MB, {} chunks, {} messages on {} topics\n", *bag, reader.size_bytes() / 1e6, reader.chunks(),
               messages, topics.size());
    for (const auto& [name, t] : topics) {
      const double span = t.last - t.first;
      fmt::print("  {:<44} {:<36} {:>8} msgs {:>10.1f} MB  {:.3f}-{:.3f} s{}\n", name, t.type, t.messages, t.bytes / 1e6,
                 t.first, t.last, span > 0 && t.messages > 1 ? fmt::format(" ({:.1f} Hz)", (t.messages - 1) / span) : "");
    }
    if (reader.truncated_bytes() > 0) {
      fmt::print("  cut short: the last {} bytes are not a whole record\n", reader.truncated_bytes());
    }
    fmt::print("peak memory {:.0f} MB\n", peak_rss_mb());
    return 0;
  };
}

Runner add_dataset_to_bag(CLI::App& app) {
  struct Opts {
    std::string dataset, out;
    DatasetBagOptions opt;
  };
  auto o = std::make_shared<Opts>();
  app.add_option("dataset", o->dataset, "Dataset directory with rgb.txt, depth.txt and calibration.yaml")->required();
  app.add_option("--out", o->out, "Bag to write")->required();
  app.add_option("--compression", o->opt.write.compression, "Chunk compression: none, bz2 or lz4")->capture_default_str();
  app.add_option("--max-frames", o->opt.max_frames, "Stop after this many frames (0: all)")->capture_default_str();
  app.add_option("--color-topic", o->opt.topics.color, "Colour images' topic")->capture_default_str();
  app.add_option("--depth-topic", o->opt.topics.depth, "Aligned depth images' topic")->capture_default_str();
  app.add_option("--camera-info-topic", o->opt.topics.camera_info, "CameraInfo topic")->capture_default_str();
  return [o]() {
    const DatasetBagResult r = write_dataset_bag(o->dataset, o->out, o->opt);
    spdlog::info("wrote {}: {} frames ({:.1f} MB, {} compression){}", o->out, r.frames, r.bytes / 1e6,
                 o->opt.write.compression, r.skipped ? fmt::format("; {} frames could not be loaded", r.skipped) : "");
    if (r.skipped) spdlog::warn("{} frames of {} were skipped", r.skipped, o->dataset);
    return 0;
  };
}

Runner add_sensors_to_bag(CLI::App& app) {
  struct Opts {
    std::string dataset, out, fusion_config;
    SensorBagOptions opt;
  };
  auto o = std::make_shared<Opts>();
  app.add_option("dataset", o->dataset, "Dataset directory with ips.csv, wheels.csv, imu.csv and calibration.yaml")
      ->required();
  app.add_option("--out", o->out, "Bag to write")->required();
  app.add_option("--compression", o->opt.write.compression, "Chunk compression: none, bz2 or lz4")->capture_default_str();
  app.add_option("--odom-topic", o->opt.odom_topic, "Wheel odometry's topic")->capture_default_str();
  app.add_option("--imu-topic", o->opt.imu_topic, "IMU's topic")->capture_default_str();
  app.add_option("--ips-topic", o->opt.ips_topic, "IPS fixes' topic")->capture_default_str();
  app.add_option("--fusion-config", o->fusion_config,
                 "Write the wheels as this `fuse` config's own wheel measurements (de-jittered, stamped at each "
                 "interval's middle, its noise as covariance) and the IMU as separate gyro and accelerometer topics: "
                 "what fusionmap_node's planar engine needs to reproduce `fuse` on the dataset");
  app.add_option("--gyro-topic", o->opt.gyro_topic, "Gyro's topic (with --fusion-config)")->capture_default_str();
  app.add_option("--accel-topic", o->opt.accel_topic, "Accelerometer's topic (with --fusion-config)")->capture_default_str();
  return [o]() {
    if (!o->fusion_config.empty()) {
      fusion::FusionConfig cfg = fusion::load_fusion_config(o->fusion_config);
      cfg.finalize();
      DatasetReadOptions ro;
      ro.groundtruth = false;
      ro.ranges = false;
      ro.imu = false;
      ro.ips = false;
      ro.wheel_input = cfg.wheels.input == "speeds" ? WheelInput::kSpeeds
                       : cfg.wheels.input == "twist" ? WheelInput::kTwist
                                                     : WheelInput::kTicks;
      o->opt.wheel_twist = fusion::wheel_twists(read_dataset(o->dataset, ro), cfg);
      o->opt.imu_separate = true;
    }
    const SensorBagResult r = write_sensor_bag(o->dataset, o->out, o->opt);
    spdlog::info("wrote {}: {} odometry, {} imu and {} hedge_pos_a messages ({:.1f} MB, {} compression)", o->out,
                 r.odometry, r.imu, r.ips, r.bytes / 1e6, o->opt.write.compression);
    return 0;
  };
}

}  // namespace fusionmap::app
