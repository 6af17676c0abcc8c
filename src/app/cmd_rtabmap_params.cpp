// fusionmap rtabmap-params --config FILE [--odom-rate HZ]: rtabmap_ros parameters synchronised
// with our fused odometry's rate (docs/rtabmap.md).
#include <spdlog/spdlog.h>

#include <iostream>

#include "app/commands.hpp"
#include "fusion/config.hpp"
#include "io/csv.hpp"
#include "mapping/rtabmap_params.hpp"

namespace fusionmap::app {

Runner add_rtabmap_params(CLI::App& app) {
  struct Opts {
    std::string config, mapper, out;
    double odom_rate = 0.0;
  };
  auto o = std::make_shared<Opts>();
  app.add_option("--config", o->config, "The fusion configuration whose frequency is the odometry's rate")->required();
  app.add_option("--odom-rate", o->odom_rate, "The odometry's rate, Hz, in place of the config's frequency");
  app.add_option("--mapper", o->mapper, "Mapper options (config/mapper.yaml): node thresholds and short-term memory");
  app.add_option("--out", o->out, "Write the rosparam YAML here (default: print it)");
  return [o]() {
    const fusion::FusionConfig cfg = fusion::load_fusion_config(o->config);
    mapping::RtabmapParamsInput in;
    in.odom_rate_hz = o->odom_rate > 0 ? o->odom_rate : cfg.frequency;
    in.rate_source = o->odom_rate > 0 ? "--odom-rate" : "frequency in " + o->config;
    in.base_link_frame = cfg.base_link_frame;
    in.odom_frame = cfg.odom_frame;
    if (!o->mapper.empty()) in.mapper = mapping::load_mapper_options(o->mapper);
    const std::string yaml = mapping::rtabmap_params_yaml(in);
    if (o->out.empty()) {
      std::cout << yaml;
    } else {
      write_text_file(o->out, yaml);
      spdlog::info("wrote {} (Rtabmap/DetectionRate {} Hz, Mem/STMSize {})", o->out, in.odom_rate_hz, mapping::stm_size(in));
    }
    return 0;
  };
}

}  // namespace fusionmap::app
