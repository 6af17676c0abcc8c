// fusionmap map: the RGB-D mapper's front end over a dataset's images and an odometry
// trajectory: nodes at the detection rate, the assembled cloud (PLY) and occupancy grid (PGM +
// YAML), and stats.json.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "core/error.hpp"
#include "fusion/extrinsics.hpp"
#include "io/bag_rgbd.hpp"
#include "io/csv.hpp"
#include "io/rosbag.hpp"
#include "io/trajectory_io.hpp"
#include "mapping/map_export.hpp"
#include "mapping/mapper.hpp"
#include "mapping/ply.hpp"
#include "vo/vo_runner.hpp"

namespace fusionmap::app {

namespace fs = std::filesystem;

namespace {
/// A recorded camera streamed out of its bag into the TUM layout, with the camera's mounting from
/// /tf_static (or a static /tf) when base_frame reaches the colour images' frame. Memory: one
/// chunk and one image at a time, plus the transforms.
BagRgbdResult extract_rgbd_from_bag(const std::string& path, const BagRgbdTopics& topics, const std::string& into,
                                    const std::string& base_frame, std::optional<Eigen::Isometry3d>& T_base_camera) {
  BagReader reader(path);
  BagRgbdExtractor extract(topics, into);
  Bag transforms;  // Only /tf and /tf_static, for the mounting.
  uint64_t next_report = reader.size_bytes() / 10;
  while (const BagMessage* m = reader.next()) {
    const std::string& topic = reader.connection(m->connection).topic;
    if (topic == "/tf" || topic == "/tf_static") transforms.messages.push_back(*m);
    else extract.add(topic, m->data);
    if (reader.position() >= next_report) {
      spdlog::info("  {}: {:.0f} of {:.0f} MB read, {} colour and {} depth images", path, reader.position() / 1e6,
                   reader.size_bytes() / 1e6, extract.progress().color_frames, extract.progress().depth_frames);
      next_report += reader.size_bytes() / 10;
    }
  }
  if (reader.truncated_bytes() > 0) {
    spdlog::warn("{}: the bag is cut short: its last {} bytes are not a whole record and were dropped", path,
                 reader.truncated_bytes());
  }
  transforms.connections = reader.connections();
  const fusion::StaticTransforms tf(transforms);
  const std::string& frame = extract.progress().color_frame_id;
  if (!frame.empty()) T_base_camera = tf.lookup(base_frame, frame);
  return extract.finish(T_base_camera);
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::min<double>(v.size() - 1, std::floor(q * (v.size() - 1) + 0.5)))];
}

nlohmann::json stats_json(const mapping::MapRun& run, long points, const mapping::GlobalGrid& grid,
                          const mapping::MapperOptions& opt, const std::string& odom) {
  nlohmann::json j;
  j["odometry"] = odom;
  j["detection_rate_hz"] = run.detection_rate_hz;
  j["detection_rate_auto"] = run.rate_is_auto;
  j["linear_update_m"] = opt.nodes.linear_update_m;
  j["angular_update_rad"] = opt.nodes.angular_update_rad;
  j["frames"] = run.frames;
  j["nodes"] = run.nodes.size();
  j["frames_dropped"] = {{"detection_rate", run.too_soon}, {"not_moved", run.not_moved},
                         {"no_odometry_pose", run.no_pose}, {"heading_unknown", run.heading_unknown},
                         {"unreadable", run.bad_frames}};
  j["absolute_priors"] = run.priors;
  j["odometry_links_with_relative_covariance"] = run.relative_links - run.unknown_motion_links;
  j["odometry_links_of_unknown_motion"] = run.unknown_motion_links;
  j["points"] = {{"raw", run.raw_points()}, {"after_voxel_filter", points}, {"decimation", opt.cloud.decimation},
                 {"max_depth_m", opt.cloud.max_depth_m}, {"voxel_size_m", opt.cloud.voxel_size_m}};
  j["grid"] = {{"cell_size_m", grid.cell_size_m}, {"width", grid.width}, {"height", grid.height},
               {"occupied_cells", grid.occupied()}, {"free_cells", grid.free()}};
  j["update_ms"] = {{"median", percentile(run.update_ms, 0.5)}, {"p95", percentile(run.update_ms, 0.95)},
                    {"max", run.update_ms.empty() ? 0.0 : *std::max_element(run.update_ms.begin(), run.update_ms.end())}};
  j["links"] = {{"odometry", run.links_of(mapping::LinkType::kOdometry)},
                {"proximity", run.links_of(mapping::LinkType::kProximity)},
                {"loop", run.links_of(mapping::LinkType::kLoop)}};
  j["vocabulary_words"] = run.vocabulary_words;
  j["loop_closures"] = {{"proximity_candidates_verified", run.proximity_tried},
                        {"appearance_hypotheses_verified", run.loop_tried},
                        {"accepted", run.links_of(mapping::LinkType::kProximity) + run.links_of(mapping::LinkType::kLoop)},
                        {"rejected_after_optimisation", run.graph.rejected_links}};
  j["optimisation"] = {{"iterations", run.graph.iterations}, {"converged", run.graph.converged}, {"ms", run.optimize_ms}};
  j["peak_rss_mb"] = peak_rss_mb();
  j["resumed_nodes"] = run.resumed_nodes;
  const int wm_max = run.working_memory.empty() ? 0 : *std::max_element(run.working_memory.begin(), run.working_memory.end());
  j["memory"] = {{"time_threshold_ms", opt.memory.time_threshold_ms},
                 {"max_working_memory", opt.memory.max_working_memory},
                 {"working_memory_final", run.working_memory.empty() ? 0 : run.working_memory.back()},
                 {"working_memory_max", wm_max},
                 {"long_term_memory_final", static_cast<int>(run.nodes.size()) -
                                                (run.working_memory.empty() ? 0 : run.working_memory.back())},
                 {"transferred", run.transferred},
                 {"retrieved", run.retrieved}};
  return j;
}

/// What survives what while mapping, as the file's durability mode says (docs/mapping.md).
std::string durability_line(const mapping::Durability& d) {
  const std::string mode = fmt::format("journal mode {}, nodes committed with synchronous={}", d.journal_mode,
                                       d.synchronous.empty() ? "normal (written before the setting was recorded)"
                                                             : d.synchronous);
  if (d.synchronous == "full") {
    return mode + "; while mapping, a killed process, an OS crash or a power loss loses at most the node being written";
  }
  return mode + "; while mapping, a killed process loses at most the node being written, an OS crash or a power loss "
                "the nodes since SQLite's last checkpoint (at every 1,000 WAL pages, 4 MB; a clean close checkpoints all)";
}
}  // namespace

/// Peak resident memory of this process, MB (VmHWM), or -1 where /proc does not say.
double peak_rss_mb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return -1.0;
}

Runner add_map(CLI::App& app) {
  struct Opts {
    std::string dataset, odom, odom_csv, config, out, db, rate = "auto", base_frame = "base_link";
    BagRgbdTopics topics;
  };
  auto o = std::make_shared<Opts>();
  app.add_option("DATASET", o->dataset,
                 "Directory with an RGB-D sequence (TUM layout or Open3D's rgbd.match), or a ROS 1 bag (.bag) with "
                 "sensor_msgs/Image colour and depth and CameraInfo")
      ->required();
  app.add_option("--color-topic", o->topics.color, "Bag input: the colour images")->capture_default_str();
  app.add_option("--depth-topic", o->topics.depth, "Bag input: the depth images aligned to colour (16UC1 mm or 32FC1 m)")
      ->capture_default_str();
  app.add_option("--camera-info-topic", o->topics.camera_info, "Bag input: the colour camera's CameraInfo")->capture_default_str();
  app.add_option("--base-frame", o->base_frame, "Bag input: base_link's name in /tf_static, for the camera's mounting")
      ->capture_default_str();
  app.add_option("--odom", o->odom, "Odometry (TUM, base_link poses): `fusionmap fuse` output or vo.tum")->required();
  app.add_option("--odom-csv", o->odom_csv,
                 "The odometry's covariance: the diagnostics CSV of `fusionmap fuse` (default: the CSV beside --odom, if it is one)");
  app.add_option("--detection-rate", o->rate, "Nodes per second: auto (the odometry's own rate) or a number, Hz")
      ->capture_default_str();
  app.add_option("--config", o->config, "Mapper options (config/mapper.yaml documents every key)");
  app.add_option("--out", o->out, "Output directory: map.db, optimized.tum, cloud.ply, grid.pgm + grid.yaml, stats.json")
      ->required();
  app.add_option("--db", o->db, "Map database to write, or to continue when it holds a map (default: OUT/map.db)");
  return [o]() {
    mapping::MapperOptions opt = o->config.empty() ? mapping::MapperOptions{} : mapping::load_mapper_options(o->config);
    if (o->rate != "auto") {
      double hz = 0;
      if (!parse_double(o->rate, hz) || !(hz > 0)) throw Error(fmt::format("--detection-rate: '{}' is neither auto nor a rate > 0", o->rate));
      opt.nodes.detection_rate_hz = hz;
    }
    opt.validate("command line");
    fs::path dir(o->dataset);
    if (dir.extension() == ".bag") {
      // A recorded camera: into the TUM layout under OUT/bag_rgbd, then mapped as any sequence.
      const fs::path into = fs::path(o->out) / "bag_rgbd";
      std::optional<Eigen::Isometry3d> T_base_camera;
      const BagRgbdResult r = extract_rgbd_from_bag(o->dataset, o->topics, into.string(), o->base_frame, T_base_camera);
      spdlog::info("{}: {} colour and {} depth images into {}; camera mounting {}", o->dataset, r.color_frames,
                   r.depth_frames, into.string(),
                   T_base_camera ? "from /tf_static (" + r.color_frame_id + ")" : "not in /tf_static: identity");
      for (const auto& [why, n] : r.skipped) spdlog::warn("  skipped {}: {}", n, why);
      if (r.distortion) spdlog::warn("  the CameraInfo has distortion; the mapper assumes rectified (pinhole) images");
      dir = into;
    }
    const RgbdSequence seq = read_rgbd_sequence(dir.string());
    Calibration calib;
    if (fs::exists(dir / "calibration.yaml")) calib = read_calibration((dir / "calibration.yaml").string());
    else spdlog::warn("{}: no calibration.yaml; the odometry is taken as the camera's pose", o->dataset);
    mapping::OdometrySource odom(read_trajectory(o->odom), o->odom);
    const std::string beside = fs::path(o->odom).replace_extension(".csv").string();
    if (!o->odom_csv.empty()) {
      odom.set_covariances(mapping::read_odometry_covariance(o->odom_csv, true));
    } else if (fs::exists(beside)) {
      odom.set_covariances(mapping::read_odometry_covariance(beside, false));
    }
    spdlog::info("map: odometry {} ({:.2f} Hz), {}", o->odom, odom.measured_rate_hz(),
                 !odom.has_covariance()            ? "without a covariance"
                 : odom.has_relative_covariance() ? "with the filter's covariance and relative-motion covariance"
                                                  : "with the filter's covariance (no relative-motion columns)");
    fs::create_directories(o->out);
    const fs::path out(o->out);
    mapping::MapDatabase db(o->db.empty() ? (out / "map.db").string() : o->db);
    const mapping::MapRun run = mapping::run_mapper(
        seq, calib, odom, opt,
        [](int done, int total) {
          if (done % 300 == 0 || done == total) spdlog::info("  map: {}/{} frames", done, total);
        },
        &db);
    if (run.resumed_nodes) spdlog::info("map: continued {} with its {} nodes", db.path(), run.resumed_nodes);
    const std::vector<Eigen::Isometry3d> poses = mapping::optimized_poses(run);
    Trajectory optimized;
    for (std::size_t i = 0; i < run.nodes.size(); ++i) {
      StampedPose p;
      p.t = run.nodes[i].t;
      p.p = poses[i].translation();
      p.q = Eigen::Quaterniond(poses[i].linear()).normalized();
      optimized.push_back(p);
    }
    write_tum((out / "optimized.tum").string(), optimized);
    const mapping::Cloud cloud = mapping::assemble_cloud(run.nodes, poses, opt.cloud, db, seq.intrinsics, calib.T_base_camera);
    mapping::write_ply((out / "cloud.ply").string(), cloud);
    const mapping::GlobalGrid grid = mapping::assemble_grid(
        [&] {
          std::vector<mapping::LocalGrid> g;
          for (const auto& n : run.nodes) g.push_back(n.grid);
          return g;
        }(),
        poses, opt.grid);
    mapping::write_grid((out / "grid").string(), grid);
    write_text_file((out / "stats.json").string(), stats_json(run, static_cast<long>(cloud.size()), grid, opt, o->odom).dump(2) + "\n");
    spdlog::info("map: {} frames, {} nodes at {:.2f} Hz{} ({} dropped by the rate, {} not moved {} m / {} rad, {} without an "
                 "odometry pose, {} while the heading was unknown, {} unreadable)",
                 run.frames, run.nodes.size(), run.detection_rate_hz, run.rate_is_auto ? " (auto: the odometry's rate)" : "",
                 run.too_soon, run.not_moved, opt.nodes.linear_update_m, opt.nodes.angular_update_rad, run.no_pose,
                 run.heading_unknown, run.bad_frames);
    if (run.no_pose) {
      spdlog::warn("  {} frames had no odometry pose within {} s (the first at t = {:.3f}); they made no node", run.no_pose,
                   opt.nodes.max_pose_gap_s, run.first_no_pose_t);
    }
    if (run.nodes.empty() && run.heading_unknown > 0) {
      spdlog::warn("  no node: the odometry's heading std never fell below nodes.max_heading_std_rad ({} rad)",
                   opt.nodes.max_heading_std_rad);
    }
    for (const std::string& r : run.bad_frame_reasons) spdlog::warn("  skipped: {}", r);
    spdlog::info("map: {} points ({} before the {} m voxel filter); grid {}x{} cells of {} m, {} occupied, {} free",
                 cloud.size(), run.raw_points(), opt.cloud.voxel_size_m, grid.width, grid.height, grid.cell_size_m,
                 grid.occupied(), grid.free());
    spdlog::info("map: {} odometry, {} proximity and {} loop links ({} proximity candidates and {} appearance "
                 "hypotheses verified, {} links rejected after optimising; {} visual words); optimised in {:.0f} ms, {} "
                 "iterations",
                 run.links_of(mapping::LinkType::kOdometry), run.links_of(mapping::LinkType::kProximity),
                 run.links_of(mapping::LinkType::kLoop), run.proximity_tried, run.loop_tried, run.graph.rejected_links,
                 run.vocabulary_words, run.optimize_ms, run.graph.iterations);
    spdlog::info("wrote {}, {}/optimized.tum, cloud.ply, grid.pgm, grid.yaml and stats.json; peak memory {:.0f} MB",
                 db.path(), o->out, peak_rss_mb());
    return 0;
  };
}

Runner add_map_info(CLI::App& app) {
  auto db_path = std::make_shared<std::string>();
  app.add_option("DB", *db_path, "A map database written by `fusionmap map`")->required();
  return [db_path]() {
    if (!fs::exists(*db_path)) throw Error(fmt::format("{}: no such file", *db_path));
    const mapping::MapDatabase db(*db_path);
    const mapping::MapCounts c = db.counts();
    fmt::print("{}: {} nodes from t = {:.3f} to {:.3f} s; links: {} odometry, {} proximity, {} loop; extent x {:.2f} .. "
               "{:.2f} m, y {:.2f} .. {:.2f} m; integrity {}\n",
               *db_path, c.nodes, c.t_first, c.t_last, c.links_odometry, c.links_proximity, c.links_loop, c.min_xy.x(),
               c.max_xy.x(), c.min_xy.y(), c.max_xy.y(), db.integrity());
    fmt::print("{}: {}\n", *db_path, durability_line(db.durability()));
    return 0;
  };
}

namespace {
/// A map's products into DIR: cloud.ply, grid.pgm + grid.yaml, optimized.tum.
void write_products(const fs::path& dir, const mapping::MapExport& e) {
  mapping::write_ply((dir / "cloud.ply").string(), e.cloud);
  mapping::write_grid((dir / "grid").string(), e.grid);
  write_tum((dir / "optimized.tum").string(), e.trajectory);
}
}  // namespace

Runner add_map_reprocess(CLI::App& app) {
  struct Opts {
    std::string db, config, out, out_db;
  };
  auto o = std::make_shared<Opts>();
  app.add_option("DB", o->db, "A map database written by `fusionmap map`")->required();
  app.add_option("--config", o->config,
                 "Mapper options to map it again with (config/mapper.yaml documents every key; default: the map's own)");
  app.add_option("--out", o->out, "Output directory: map.db, cloud.ply, grid.pgm + grid.yaml, optimized.tum")->required();
  app.add_option("--db", o->out_db, "The new map database (default: OUT/map.db; not the input)");
  return [o]() {
    if (!fs::exists(o->db)) throw Error(fmt::format("{}: no such file", o->db));
    const mapping::MapDatabase src(o->db);
    std::string note;
    const mapping::MapperOptions opt =
        o->config.empty() ? mapping::stored_options(src, note) : mapping::load_mapper_options(o->config);
    if (!o->config.empty()) note = "the options of " + o->config;
    fs::create_directories(o->out);
    const std::string out_path = o->out_db.empty() ? (fs::path(o->out) / "map.db").string() : o->out_db;
    if (fs::exists(out_path) && fs::equivalent(out_path, o->db)) {
      throw Error(fmt::format("{}: the new map must go to another database than the input", out_path));
    }
    mapping::MapDatabase out(out_path);
    spdlog::info("map-reprocess: {} with {}", o->db, note);
    const mapping::MapRun run = mapping::reprocess_map(src, opt, out, [](int done, int total) {
      if (done % 300 == 0 || done == total) spdlog::info("  map-reprocess: {}/{} nodes", done, total);
    });
    const mapping::MapExport e = mapping::export_map(out, opt);
    write_products(o->out, e);
    spdlog::info("map-reprocess: {} stored nodes -> {} nodes ({} priors); {} odometry, {} proximity and {} loop links, "
                 "{} rejected after optimising; cloud {} points, grid {}x{}",
                 run.frames, run.nodes.size(), run.priors, run.links_of(mapping::LinkType::kOdometry),
                 run.links_of(mapping::LinkType::kProximity), run.links_of(mapping::LinkType::kLoop),
                 run.graph.rejected_links, e.cloud.size(), e.grid.width, e.grid.height);
    spdlog::info("wrote {}, {}/cloud.ply, grid.pgm, grid.yaml and optimized.tum", out.path(), o->out);
    return 0;
  };
}

Runner add_map_export(CLI::App& app) {
  struct Opts {
    std::string db, out;
    double voxel = -1, min_depth = -1, max_depth = -1, cell = -1;
    int decimation = 0;
  };
  auto o = std::make_shared<Opts>();
  app.add_option("DB", o->db, "A map database written by `fusionmap map`")->required();
  app.add_option("--out", o->out, "Output directory: cloud.ply, grid.pgm + grid.yaml, optimized.tum")->required();
  app.add_option("--voxel", o->voxel, "Cloud voxel size, m (0: none; default: the map's mapper.cloud.voxel_size_m)");
  app.add_option("--decimation", o->decimation, "Every N-th pixel of the stored images (default: the map's)");
  app.add_option("--min-depth", o->min_depth, "Nearest depth kept, m (default: the map's)");
  app.add_option("--max-depth", o->max_depth, "Farthest depth kept, m (default: the map's)");
  app.add_option("--cell", o->cell, "Grid cell size, m (default: the map's mapper.grid.cell_size_m)");
  return [o]() {
    if (!fs::exists(o->db)) throw Error(fmt::format("{}: no such file", o->db));
    const mapping::MapDatabase db(o->db);
    std::string note;
    mapping::MapperOptions opt = mapping::stored_options(db, note);
    if (o->voxel >= 0) opt.cloud.voxel_size_m = o->voxel;
    if (o->decimation > 0) opt.cloud.decimation = o->decimation;
    if (o->min_depth >= 0) opt.cloud.min_depth_m = o->min_depth;
    if (o->max_depth >= 0) opt.cloud.max_depth_m = o->max_depth;
    if (o->cell >= 0) opt.grid.cell_size_m = o->cell;
    opt.validate("command line");
    spdlog::info("map-export: {}: {}", o->db, note);
    const mapping::MapExport e = mapping::export_map(db, opt);
    fs::create_directories(o->out);
    write_products(o->out, e);
    spdlog::info("map-export: {} nodes ({} at their optimised pose); cloud {} points (voxel {} m, every {} px, depth "
                 "{}-{} m); grid {}x{} cells of {} m, {} occupied, {} free{}",
                 e.nodes, e.optimized, e.cloud.size(), opt.cloud.voxel_size_m, opt.cloud.decimation, opt.cloud.min_depth_m,
                 opt.cloud.max_depth_m, e.grid.width, e.grid.height, e.grid.cell_size_m, e.grid.occupied(), e.grid.free(),
                 e.grids_rebuilt ? fmt::format("; {} local grids rebuilt from the images", e.grids_rebuilt) : "");
    spdlog::info("wrote {}/cloud.ply, grid.pgm, grid.yaml and optimized.tum", o->out);
    return 0;
  };
}

}  // namespace fusionmap::app
