// `fusionmap node-params`: what a fusionmap_node (robot_localization-named) parameter file
// configures, every problem at once, and the keys that do not act as in robot_localization.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <memory>

#include "app/commands.hpp"
#include "core/error.hpp"
#include "fusion/bag_measurements.hpp"
#include "fusion/live_fusion.hpp"
#include "fusion/rl_params.hpp"
#include "mapping/mapper_node_params.hpp"

namespace fusionmap::app {

namespace {

/// A source's gates for the log: one, or one per part where they differ.
std::string gates_text(const fusion::BagSource& s) {
  const char* parts[] = {"pose", "twist", "acceleration"};
  std::string out;
  for (int k = 0; k < 3; ++k) {
    if (std::isnan(s.part_rejection_threshold[k])) continue;
    out += fmt::format("{}{} gate {}", out.empty() ? "" : ", ", parts[k], s.part_rejection_threshold[k]);
  }
  return out.empty() ? fmt::format("gate {}", s.rejection_threshold) : out;
}

}  // namespace

Runner add_node_params(CLI::App& app) {
  struct Opts {
    std::string file, node;
    bool mapper = false;
  };
  auto o = std::make_shared<Opts>();
  app.add_option("file", o->file, "Parameter file: the node's keys, or a dump of several nodes with --node")->required();
  app.add_option("--node", o->node, "The node whose parameters to take from a dump (e.g. /fusionmap_node)");
  app.add_flag("--mapper", o->mapper, "They are fusionmap_mapper_node's (config/fusionmap_mapper_node.yaml)");
  return [o]() {
    YAML::Node file;
    try {
      file = YAML::LoadFile(o->file);
    } catch (const YAML::Exception& e) {
      throw Error(fmt::format("{}: not a readable YAML file: {}", o->file, e.what()));
    }
    const YAML::Node mine = o->node.empty() ? file : fusion::node_params_of_dump(file, o->file, o->node);
    if (o->mapper) {
      const mapping::MapperNodeParams p = mapping::read_mapper_node_params(mine, o->file);
      const double rate = p.mapper.nodes.detection_rate_hz;
      spdlog::info("{}: fusionmap_mapper_node on {} + {} ({}), odometry {}; detection {}; {}; {} -> {}{}", o->file,
                   p.rgb_topic, p.depth_topic, p.camera_info_topic, p.odom_topic,
                   rate > 0 ? fmt::format("{} Hz", rate) : std::string("at the odometry's rate"),
                   p.database.empty() ? std::string("no database") : "writing " + p.database, p.map_frame, p.odom_frame,
                   p.publish_tf ? " (on /tf)" : "");
      return 0;
    }
    if (mine.IsMap() && mine["engine"] && mine["engine"].IsScalar() && mine["engine"].as<std::string>() == "planar") {
      // The planar engine: its own keys, the fusion YAML and calibration.yaml they name.
      const fusion::LiveFusion live(mine, o->file, o->node.empty() ? "/fusionmap_node" : o->node);
      spdlog::info("{}: the planar filter of `fusionmap fuse` at {} Hz, publishing {} -> {}{}{}", o->file, live.frequency(),
                   live.odom_frame(), live.base_link_frame(), live.has_map() ? " and " + live.map_frame() + " -> " + live.odom_frame() : "",
                   !live.publish_tf() ? "" : live.has_map() && !live.publish_map_tf() ? " (on /tf but for map -> odom, left to a mapper)" : " (on /tf)");
      for (const auto& s : live.sources()) spdlog::info("  {:<28} {}; queue {}", s.topic, s.types, s.queue_size);
      for (const auto& line : live.defaults()) spdlog::info("  {}", line);
      for (const auto& line : live.warnings()) spdlog::warn("  {}", line);
      return 0;
    }
    const fusion::RlParams p = fusion::read_rl_params_file(o->file, o->node);
    const fusion::BagFusionConfig& c = p.fusion;
    spdlog::info("{}: the 3D filter{} at {} Hz, publishing {} -> {}{}; history {} s", o->file,
                 c.two_d_mode ? " in two_d_mode" : "", c.frequency, p.node.odom_frame, c.base_link_frame,
                 p.node.publish_tf ? " (and on /tf)" : "", c.history_length);
    const auto sources = fusion::configured_sources(c);
    for (std::size_t i = 0; i < sources.size(); ++i) {
      const fusion::BagSource& s = *sources[i].source;
      std::string vars;
      for (int k = 0; k < fusion::kRlCount; ++k) {
        if (s.config[k]) vars += std::string(vars.empty() ? "" : " ") + std::string(fusion::kRlNames[k]);
      }
      spdlog::info("  {:<28} {:<42} fuses {}{}; {}; queue {}", s.topic, fusion::source_type_names(sources[i].kind),
                   vars, s.differential ? " (differential)" : s.relative ? " (relative)" : "", gates_text(s),
                   p.node.queue_size[i]);
    }
    for (const auto& line : p.defaults) spdlog::info("  {}", line);
    for (const auto& line : p.warnings) spdlog::warn("  {}", line);
    return 0;
  };
}

}  // namespace fusionmap::app
