#include "mapping/mapper.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <functional>
#include <sstream>
#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "mapping/loop_closure.hpp"

namespace fusionmap::mapping {

int MapRun::links_of(LinkType t) const {
  int n = 0;
  for (std::size_t k = 0; k < links.size(); ++k) {
    const bool rejected = std::find(graph.rejected.begin(), graph.rejected.end(), static_cast<int>(k)) != graph.rejected.end();
    n += links[k].type == t && !rejected;
  }
  return n;
}

Eigen::Isometry3d MapRun::optimized_pose(std::size_t i) const {
  const Eigen::Isometry3d& T = nodes[i].T_map_base;
  if (i >= graph.poses.size()) return T;
  return with_planar_pose(T, graph.poses[i]);
}

Eigen::Isometry3d with_planar_pose(const Eigen::Isometry3d& T, const Pose2& g) {
  const Pose2 o = planar(T);
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::AngleAxisd(g.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                 Eigen::AngleAxisd(-o.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * T.linear();
  out.translation() = Eigen::Vector3d(g.x, g.y, T.translation().z());
  return out;
}

namespace {
/// The odometry link from node a to the next one, b: the odometry's relative motion, weighted by
/// its relative-motion covariance when the odometry gives one, else by the configured stand-in.
Link odometry_link(const MapNode& a, const MapNode& b, int ia, const GraphLinkOptions& g,
                   const Eigen::Matrix3d* relative_covariance) {
  const Pose2 d = between(planar(a.T_map_base), planar(b.T_map_base));
  if (relative_covariance) {
    // 10 um and 10 urad added for the solver's sake: far below any motion the links carry.
    const Eigen::Matrix3d cov = *relative_covariance + 1e-10 * Eigen::Matrix3d::Identity();
    return {ia, ia + 1, LinkType::kOdometry, d, cov.inverse()};
  }
  const double st = g.odometry_sigma_floor_m + g.odometry_sigma_per_m * std::hypot(d.x, d.y);
  const double sr = g.odometry_sigma_floor_rad + g.odometry_sigma_per_rad * std::abs(d.yaw);
  return {ia, ia + 1, LinkType::kOdometry, d, Eigen::Vector3d(1 / (st * st), 1 / (st * st), 1 / (sr * sr)).asDiagonal()};
}

}  // namespace

long MapRun::raw_points() const {
  long n = 0;
  for (const MapNode& node : nodes) n += node.cloud_points;
  return n;
}

namespace {
/// A node from a decoded frame: its cloud, local grid and features.
MapNode make_node(int id, double t, const Eigen::Isometry3d& T, const RgbdFrame& f, const CameraIntrinsics& K,
                  const Calibration& calib, const MapperOptions& opt, const FeatureExtractor& extractor) {
  MapNode node;
  node.id = id;
  node.t = t;
  node.T_map_base = T;
  node.cloud_in_base = node_cloud(f.rgb, f.depth, K, calib.T_base_camera, opt.cloud);
  node.cloud_points = static_cast<long>(node.cloud_in_base.size());
  node.grid = make_local_grid(node.cloud_in_base, calib.T_base_camera.translation(), opt.grid);
  cv::Mat grey;
  cv::cvtColor(f.rgb, grey, cv::COLOR_BGR2GRAY);
  node.features = extractor.extract(grey, f.depth);
  return node;
}

/// Why a loaded frame cannot make a node (empty: it can).
std::string frame_problem(const RgbdEntry& e, const RgbdFrame& f, const FrameLoad& load, const CameraIntrinsics& K) {
  if (!load.ok) return load.reason;
  if (f.rgb.size() != f.depth.size() || f.rgb.cols != K.width || f.rgb.rows != K.height) {
    return fmt::format("{}: {}x{} but the intrinsics are for {}x{}", e.rgb_path, f.rgb.cols, f.rgb.rows, K.width, K.height);
  }
  return {};
}

/// The same camera, to what a calibration file keeps: 1e-6 relative in the intrinsics, 10 um and
/// 1e-5 rad in the mounting (calibration.yaml's decimals round what the simulator wrote).
bool same_camera(const MapCamera& a, const MapCamera& b) {
  auto near = [](double x, double y) { return std::abs(x - y) <= 1e-6 * std::max(1.0, std::abs(x)); };
  const Eigen::AngleAxisd turn(a.T_base_camera.linear().transpose() * b.T_base_camera.linear());
  return a.K.width == b.K.width && a.K.height == b.K.height && near(a.K.fx, b.K.fx) && near(a.K.fy, b.K.fy) &&
         near(a.K.cx, b.K.cx) && near(a.K.cy, b.K.cy) && near(a.K.depth_scale, b.K.depth_scale) &&
         (a.T_base_camera.translation() - b.T_base_camera.translation()).norm() <= 1e-5 && std::abs(turn.angle()) <= 1e-5;
}

std::string camera_text(const MapCamera& c) {
  const Eigen::Vector3d t = c.T_base_camera.translation();
  const Eigen::Vector3d rpy = c.T_base_camera.linear().eulerAngles(2, 1, 0);
  return fmt::format("{}x{} fx {} fy {} cx {} cy {} depth scale {}, mounted at [{:.6f}, {:.6f}, {:.6f}] m, ypr "
                     "[{:.6f}, {:.6f}, {:.6f}] rad",
                     c.K.width, c.K.height, c.K.fx, c.K.fy, c.K.cx, c.K.cy, c.K.depth_scale, t.x(), t.y(), t.z(), rpy.x(),
                     rpy.y(), rpy.z());
}

/// The map's camera against this session's: the same, or an Error (its nodes would be rebuilt,
/// and new ones made, with another camera). A map that has none yet gets this one.
void check_camera(MapDatabase& db, const CameraIntrinsics& K, const Eigen::Isometry3d& T_base_camera) {
  const MapCamera mine{K, T_base_camera};
  const std::optional<MapCamera> stored = db.camera();
  if (!stored) {
    db.set_camera(mine);
    return;
  }
  if (!same_camera(*stored, mine)) {
    throw Error(fmt::format("{}: the map was made with the camera {}; this session's is {}: continue a map with the "
                            "camera it was made with, or start a new map",
                            db.path(), camera_text(*stored), camera_text(mine)));
  }
}
}  // namespace

Mapper::Mapper(const CameraIntrinsics& K, const Calibration& calib, double rate_hz, const MapperOptions& opt,
               MapDatabase* db, bool localization)
    : K_(K), calib_(calib), opt_(opt), db_(db), localization_(localization), selector_(rate_hz, opt.nodes),
      extractor_(K, vo_) {
  run_.detection_rate_hz = rate_hz;
  if (localization_ && !db_) throw Error("localization needs a map database");
  if (!db_) return;
  check_camera(*db_, K_, calib_.T_base_camera);
  // This session's options: what map-export uses (a localization session writes nothing).
  if (!localization_) db_->set_meta("mapper_options", mapper_options_yaml(opt_));
  db_->set_synchronous(opt.database.synchronous == "normal" ? Synchronous::kNormal : Synchronous::kFull);
  std::vector<StoredNode> stored = db_->nodes(false);
  // A map with its vocabulary and every node's words and grid continues from long-term memory:
  // its nodes stay there until retrieved. An older map (schema 1) is rebuilt from its images.
  const bool from_ltm = !stored.empty() && std::all_of(stored.begin(), stored.end(), [](const StoredNode& n) {
    return n.has_words && n.has_grid;
  });
  if (from_ltm) vocabulary_.restore_words(db_->word_descriptors());
  // The sessions: their first nodes, from the map's meta table; the mapper's clock runs them one
  // after another, so that short-term memory and the detection rate mean the same in each.
  if (const std::optional<std::string> starts = db_->meta("session_starts")) {
    session_starts_.clear();
    std::istringstream in(*starts);
    for (int k; in >> k;) session_starts_.push_back(k);
    if (session_starts_.empty() || session_starts_.front() != 0) session_starts_.insert(session_starts_.begin(), 0);
  }
  for (StoredNode& n : stored) {
    const int index = static_cast<int>(run_.nodes.size());
    const int session = static_cast<int>(std::upper_bound(session_starts_.begin(), session_starts_.end(), index) -
                                         session_starts_.begin()) - 1;
    if (session > 0 && index == session_starts_[session]) {
      session_offset_ = stamps_.back() + opt_.graph.stm_seconds + 1.0 - n.t;
    }
    session_of_.push_back(session);
    if (from_ltm) {
      MapNode node;
      node.id = n.id;
      node.t = n.t;
      node.T_map_base = n.T_map_base;
      node.grid = std::move(n.grid);
      node.words = std::move(n.words);  // Kept for a new session's search (begin_session).
      node.in_working_memory = false;
      run_.nodes.push_back(std::move(node));
    } else {
      const StoredNode full = db_->load_node(n.id);
      run_.nodes.push_back(make_node(n.id, n.t, n.T_map_base, full.frame, K_, calib_, opt_, extractor_));
      run_.nodes.back().words = vocabulary_.quantise(run_.nodes.back().features.descriptors);
      vocabulary_.add_node(static_cast<int>(run_.nodes.size()) - 1, run_.nodes.back().words);
      ++in_working_memory_;
    }
    planar_.push_back(planar(n.T_map_base));
    stamps_.push_back(n.t + session_offset_);
    selector_.made_node(stamps_.back(), n.T_map_base);
  }
  run_.links = db_->links();
  for (const Link& l : run_.links) {
    if (l.type != LinkType::kOdometry && l.from >= 0 && l.from < static_cast<int>(run_.nodes.size())) {
      ++run_.nodes[l.from].loop_links;
    }
  }
  run_.resumed_nodes = static_cast<int>(run_.nodes.size());
  if (!localization_) return;
  // Localization: every node is a hypothesis, at the map's own optimised poses (optimised here
  // in memory when the map has none stored for every node).
  if (run_.nodes.empty()) throw Error(fmt::format("{}: localization needs a map with nodes", db_->path()));
  index_long_term_nodes();
  std::vector<Pose2> poses;
  for (const std::optional<Pose2>& p : db_->optimized()) {
    if (p) poses.push_back(*p);
  }
  if (poses.size() == run_.nodes.size()) {
    run_.graph.poses = poses;
  } else {
    optimise();
  }
}

bool Mapper::retrieve(int i) {
  MapNode& node = run_.nodes[i];
  if (node.in_working_memory) return true;
  if (!db_ || retrievals_left_ <= 0) return false;
  --retrievals_left_;
  StoredNode stored = db_->load_node(node.id);
  MapNode back = make_node(node.id, node.t, node.T_map_base, stored.frame, K_, calib_, opt_, extractor_);
  node.cloud_in_base = std::move(back.cloud_in_base);
  node.features = std::move(back.features);
  const bool indexed = i < static_cast<int>(indexed_in_ltm_.size()) && indexed_in_ltm_[i];
  if (!indexed) {
    node.words = stored.has_words ? std::move(stored.words) : vocabulary_.quantise(node.features.descriptors);
    vocabulary_.add_node(i, node.words);
  } else {
    indexed_in_ltm_[i] = false;  // Its words are in the index already (begin_session).
  }
  node.in_working_memory = true;
  node.last_used_t = stamps_.back();
  ++in_working_memory_;
  ++run_.retrieved;
  return true;
}

void Mapper::transfer(int i) {
  MapNode& node = run_.nodes[i];
  if (!node.in_working_memory) return;
  vocabulary_.remove_node(i, node.words);
  Cloud().swap(node.cloud_in_base);
  node.features = FrameFeatures{};
  std::vector<int>().swap(node.words);
  node.in_working_memory = false;
  --in_working_memory_;
  ++run_.transferred;
}

FrameDecision Mapper::consider(double t, const Eigen::Isometry3d& T, double heading_std) {
  if (heading_std >= 0 && opt_.nodes.max_heading_std_rad > 0 && heading_std > opt_.nodes.max_heading_std_rad) {
    ++run_.heading_unknown;
    return FrameDecision::kTooSoon;
  }
  if (pending_offset_) {
    session_offset_ = stamps_.back() + opt_.graph.stm_seconds + 1.0 - t;
    pending_offset_ = false;
  }
  const FrameDecision d = selector_.decide(t + session_offset_, T);
  if (d == FrameDecision::kTooSoon) {
    ++run_.too_soon;
    return d;
  }
  selector_.looked_at(t + session_offset_);
  if (d == FrameDecision::kNotMoved) ++run_.not_moved;
  return d;
}

void Mapper::add_node(double t, const Eigen::Isometry3d& T, const RgbdFrame& f, const Eigen::Matrix3d* cov,
                      const Eigen::Matrix3d* link_cov) {
  if (localization_) throw Error("a localization session makes no node");
  const auto t0 = std::chrono::steady_clock::now();
  retrievals_left_ = opt_.memory.max_retrieved;
  const int id = static_cast<int>(run_.nodes.size()) + 1;
  run_.nodes.push_back(make_node(id, t, T, f, K_, calib_, opt_, extractor_));
  ++in_working_memory_;
  if (cov) {
    run_.nodes.back().has_covariance = true;
    run_.nodes.back().covariance = *cov;
  }
  planar_.push_back(planar(T));
  stamps_.push_back(t + session_offset_);
  selector_.made_node(stamps_.back(), T);
  session_of_.push_back(static_cast<int>(session_starts_.size()) - 1);
  const std::size_t first_new_link = run_.links.size();
  // No odometry link into a session's first node: the odometry before it is another recording's.
  if (id > 1 && id - 1 != session_starts_.back()) {
    run_.links.push_back(odometry_link(run_.nodes[id - 2], run_.nodes[id - 1], id - 2, opt_.graph, link_cov));
    run_.relative_links += link_cov != nullptr;  // (unknown-motion links counted here too, and apart)
  }
  const int words_before = vocabulary_.words();
  link_by_proximity(id - 1);
  link_by_appearance(id - 1, first_new_link);
  if (db_) {
    NodeExtras extras;
    extras.words = &run_.nodes.back().words;
    extras.first_new_word = words_before;
    extras.new_word_descriptors = vocabulary_.descriptors_from(words_before);
    extras.grid = &run_.nodes.back().grid;
    extras.covariance = cov;
    extras.relative_covariance = link_cov;
    db_->add_node(id, t, T, f, 1000.0,
                  std::vector<Link>(run_.links.begin() + static_cast<std::ptrdiff_t>(first_new_link), run_.links.end()),
                  extras);
  }
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  manage_memory(ms, t);
  run_.update_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  run_.working_memory.push_back(in_working_memory_);
  if (db_) {
    db_->add_statistics(id, {run_.update_ms.back(), in_working_memory_,
                             static_cast<int>(run_.nodes.size()) - in_working_memory_});
  }
}

void Mapper::link_by_proximity(int i) {
  const GraphLinkOptions& g = opt_.graph;
  if (g.proximity_radius_m <= 0) return;
  // Across sessions the odometry frames differ, unless absolute priors put them all in the map.
  const bool shared_frame = run_.nodes[i].has_covariance && opt_.graph.absolute_priors;
  for (int j : proximity_candidates(planar_, stamps_, i, g)) {
    if (!shared_frame && session_of_[j] != session_of_[i]) continue;
    if (!retrieve(j)) continue;  // In long-term memory, and no retrieval left in this update.
    ++run_.proximity_tried;
    const Verification v = verify_link(run_.nodes[j].features, run_.nodes[i].features, K_, calib_.T_base_camera, vo_, g);
    if (!v.ok) continue;
    run_.links.push_back({j, i, LinkType::kProximity, v.measured, v.covariance.inverse()});
    linked_to(j);
  }
}

void Mapper::link_by_appearance(int i, std::size_t first_new_link) {
  auto t0 = std::chrono::steady_clock::now();
  const auto elapsed_ms = [&]() {
    const auto now = std::chrono::steady_clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - t0).count();
    t0 = now;
    return ms;
  };
  const std::vector<int> words = vocabulary_.quantise(run_.nodes[i].features.descriptors);
  if (opt_.graph.loop_min_score > 0) {
    // Searchable: the nodes older than short-term memory (stamps are in time order).
    const auto stm_start = std::upper_bound(stamps_.begin(), stamps_.begin() + i, stamps_[i] - opt_.graph.stm_seconds);
    const int searchable = static_cast<int>(stm_start - stamps_.begin());
    const LoopHypothesis h = vocabulary_.best_match(words, searchable);
    run_.words_ms += elapsed_ms();
    // Only this node's links can already join it to the hypothesis (proximity may have found it).
    const bool linked = std::any_of(run_.links.begin() + static_cast<std::ptrdiff_t>(first_new_link), run_.links.end(),
                                    [&](const Link& l) { return l.to == i && l.from == h.node; });
    // A hypothesis in long-term memory (an earlier session's) is brought back to be verified.
    const bool candidate = h.node >= 0 && h.score >= opt_.graph.loop_min_score && !linked;
    if (candidate && (run_.nodes[h.node].in_working_memory || retrieve(h.node))) {
      ++run_.loop_tried;
      const Verification v = verify_link(run_.nodes[h.node].features, run_.nodes[i].features, K_, calib_.T_base_camera,
                                         vo_, opt_.graph);
      if (v.ok) {
        run_.links.push_back({h.node, i, LinkType::kLoop, v.measured, v.covariance.inverse()});
        linked_to(h.node);
      }
      run_.verify_ms += elapsed_ms();
    }
  }
  vocabulary_.add_node(i, words);
  run_.nodes[i].words = words;
  run_.words_ms += elapsed_ms();
  run_.vocabulary_words = vocabulary_.words();
}

std::vector<int> Mapper::unjoined_sessions() const {
  // Union-find over the links: a session no link joins to the first one keeps its own frame,
  // held by its first node (the first session's is held by the optimiser).
  std::vector<int> parent(run_.nodes.size());
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
  const std::function<int(int)> find = [&](int i) { return parent[i] == i ? i : parent[i] = find(parent[i]); };
  for (const Link& l : run_.links) parent[find(l.from)] = find(l.to);
  std::vector<int> fixed;
  for (std::size_t k = 1; k < session_starts_.size(); ++k) {
    const int first = session_starts_[k];
    if (first < static_cast<int>(parent.size()) && find(first) != find(0)) fixed.push_back(first);
  }
  return fixed;
}

void Mapper::begin_session() {
  if (run_.nodes.empty() || session_starts_.back() == static_cast<int>(run_.nodes.size())) return;
  session_starts_.push_back(static_cast<int>(run_.nodes.size()));
  // The new session's first stamp is not known yet: its offset is set so that its first node
  // comes stm_seconds + 1 s after the last one on the mapper's clock (first_session_stamp).
  pending_offset_ = true;
  selector_ = NodeSelector(run_.detection_rate_hz, opt_.nodes);
  // The earlier sessions' nodes in long-term memory become loop hypotheses again (their stored
  // words, in the index; a match brings the node back to verify it): a new session can join the
  // map only by appearance, since its odometry frame is its own.
  index_long_term_nodes();
  if (db_) {
    std::string text;
    for (int k : session_starts_) text += (text.empty() ? "" : " ") + std::to_string(k);
    db_->set_meta("session_starts", text);
  }
}

void Mapper::index_long_term_nodes() {
  indexed_in_ltm_.assign(run_.nodes.size(), false);
  for (std::size_t i = 0; i < run_.nodes.size(); ++i) {
    MapNode& n = run_.nodes[i];
    if (n.in_working_memory || n.words.empty()) continue;
    vocabulary_.add_node(static_cast<int>(i), n.words);
    indexed_in_ltm_[i] = true;
  }
}

void Mapper::finish() { optimise(); }

void Mapper::optimise() {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Pose2> initial;
  std::vector<Prior> priors;
  // Warm-started: the nodes optimised before start where they were; the newer ones at their
  // odometry carried by the newest optimised node's correction.
  const std::size_t before = run_.graph.poses.size();
  for (std::size_t i = 0; i < run_.nodes.size(); ++i) {
    const MapNode& node = run_.nodes[i];
    if (i < before) {
      initial.push_back(run_.graph.poses[i]);
    } else if (before > 0) {
      initial.push_back(compose(run_.graph.poses[before - 1], between(planar_[before - 1], planar(node.T_map_base))));
    } else {
      initial.push_back(planar(node.T_map_base));
    }
    if (node.has_covariance && opt_.graph.absolute_priors) {
      const Eigen::Matrix3d cov = node.covariance + 1e-10 * Eigen::Matrix3d::Identity();
      priors.push_back({static_cast<int>(i), planar(node.T_map_base), cov.inverse()});
    }
  }
  GraphOptions go;
  go.max_error_sigmas = opt_.graph.max_error_sigmas;
  if (priors.empty()) go.fixed_nodes = unjoined_sessions();
  run_.priors = static_cast<int>(priors.size());
  run_.graph = initial.empty() ? GraphResult{} : optimize_graph(initial, run_.links, go, priors);
  run_.optimize_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (db_ && !localization_ && !run_.graph.poses.empty()) db_->set_optimized(run_.graph.poses);
}

namespace {
/// A link's covariance for motion the odometry does not know: 1 m and pi rad std.
const Eigen::Matrix3d kUnknownMotion = Eigen::Vector3d(1.0, 1.0, M_PI * M_PI).asDiagonal();
}  // namespace

bool offer_frame(Mapper& mapper, const OdometrySource& odom, double t, const std::function<std::string(RgbdFrame&)>& load) {
  MapRun& run = mapper.run();
  const std::optional<Eigen::Isometry3d> T = odom.pose_at(t, mapper.options().nodes.max_pose_gap_s);
  if (!T) {
    if (run.no_pose++ == 0) run.first_no_pose_t = t;
    return false;
  }
  const Eigen::Matrix3d cov = odom.has_covariance() ? odom.covariance_at(t) : Eigen::Matrix3d::Zero();
  if (mapper.consider(t, *T, odom.has_covariance() ? std::sqrt(cov(2, 2)) : -1.0) != FrameDecision::kNode) return false;
  RgbdFrame f;
  const std::string problem = load(f);
  if (!problem.empty()) {
    ++run.bad_frames;
    if (run.bad_frame_reasons.size() < 20) run.bad_frame_reasons.push_back(problem);
    return false;
  }
  // The odometry link's weight: the filter's relative-motion covariance since the last node.
  // Where the odometry has those but not over this span (its first heading hypotheses, which
  // lost), the link says the motion is unknown, rather than trusting a jump between two of them.
  std::optional<Eigen::Matrix3d> link_cov;
  if (mapper.last_node_t() > -1e299 && odom.has_relative_covariance()) {
    link_cov = odom.relative_covariance(mapper.last_node_t(), t);
    if (!link_cov) {
      link_cov = kUnknownMotion;
      ++run.unknown_motion_links;
    }
  }
  mapper.add_node(t, *T, f, odom.has_covariance() ? &cov : nullptr, link_cov ? &*link_cov : nullptr);
  return true;
}

MapRun run_mapper(const RgbdSequence& seq, const Calibration& calib, const OdometrySource& odom,
                  const MapperOptions& opt, const std::function<void(int, int)>& progress, MapDatabase* db) {
  const bool is_auto = opt.nodes.detection_rate_hz <= 0;
  Mapper mapper(seq.intrinsics, calib, is_auto ? odom.measured_rate_hz() : opt.nodes.detection_rate_hz, opt, db);
  MapRun& run = mapper.run();
  run.frames = static_cast<int>(seq.frames.size());
  run.rate_is_auto = is_auto;
  double t_resume = mapper.last_node_t();
  // Stamps that start at or before the map's last node, and none of them the last node's own: a
  // new recording, so a new session. (The recording the map was made from, given again, has the
  // last node's stamp among its frames: it continues after it.)
  const bool same_recording = std::any_of(seq.frames.begin(), seq.frames.end(),
                                          [&](const RgbdEntry& e) { return std::abs(e.t - t_resume) < 1e-6; });
  if (t_resume > -1e299 && !same_recording && !seq.frames.empty() && seq.frames.front().t <= t_resume) {
    mapper.begin_session();
    t_resume = -1e300;
  }
  for (int k = 0; k < run.frames; ++k) {
    const RgbdEntry& e = seq.frames[k];
    if (progress && (k % 100 == 0 || k + 1 == run.frames)) progress(k + 1, run.frames);
    if (e.t <= t_resume) continue;
    offer_frame(mapper, odom, e.t, [&](RgbdFrame& f) {
      const FrameLoad load = load_frame(e, seq.depth_scale, f);
      return frame_problem(e, f, load, seq.intrinsics);
    });
  }
  // Nodes continued from a database get their prior from this run's odometry.
  if (odom.has_covariance()) {
    for (MapNode& n : run.nodes) {
      if (n.has_covariance) continue;
      n.has_covariance = true;
      n.covariance = odom.covariance_at(n.t);
    }
  }
  mapper.finish();
  return std::move(run);
}

Cloud assemble_cloud(const NodeList& nodes, const std::vector<Eigen::Isometry3d>& poses,
                     const CloudOptions& opt) {
  Cloud all;
  for (std::size_t i = 0; i < nodes.size() && i < poses.size(); ++i) {
    if (!nodes[i].in_working_memory) {
      throw Error(fmt::format("node {} is in long-term memory: its cloud is in the database", nodes[i].id));
    }
    append_transformed(nodes[i].cloud_in_base, poses[i], all);
  }
  return voxel_filter(all, opt.voxel_size_m);
}

Cloud assemble_cloud(const NodeList& nodes, const std::vector<Eigen::Isometry3d>& poses, const CloudOptions& opt,
                     const MapDatabase& db, const CameraIntrinsics& K, const Eigen::Isometry3d& T_base_camera) {
  Cloud all;
  for (std::size_t i = 0; i < nodes.size() && i < poses.size(); ++i) {
    if (nodes[i].in_working_memory) {
      append_transformed(nodes[i].cloud_in_base, poses[i], all);
      continue;
    }
    const StoredNode n = db.load_node(nodes[i].id);
    append_transformed(node_cloud(n.frame.rgb, n.frame.depth, K, T_base_camera, opt), poses[i], all);
  }
  return voxel_filter(all, opt.voxel_size_m);
}

std::vector<Eigen::Isometry3d> optimized_poses(const MapRun& run) {
  std::vector<Eigen::Isometry3d> out;
  for (std::size_t i = 0; i < run.nodes.size(); ++i) out.push_back(run.optimized_pose(i));
  return out;
}

std::vector<Eigen::Isometry3d> node_poses(const NodeList& nodes) {
  std::vector<Eigen::Isometry3d> out;
  out.reserve(nodes.size());
  for (const MapNode& n : nodes) out.push_back(n.T_map_base);
  return out;
}

}  // namespace fusionmap::mapping
