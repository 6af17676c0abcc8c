// The map database: it round-trips nodes and links, a map is continued where it stopped, a
// kill -9 during mapping leaves a database that opens, passes PRAGMA integrity_check and has
// lost at most the node being written, so do the files a power loss leaves (copied before any
// checkpoint, and with the WAL torn), and files that are not our maps are refused with a reason.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <thread>

#include "core/error.hpp"
#include "io/ros_msgs.hpp"
#include "io/rosbag_writer.hpp"
#include "io/trajectory_io.hpp"
#include "mapping/map_export.hpp"
#include "mapping/ply.hpp"
#include "mapping/mapper.hpp"
#include "sim/camera_writer.hpp"
#include "sim/simulator.hpp"
#include "rendered_run.hpp"
#include "test_util.hpp"
#include "vo/vo_runner.hpp"

namespace fusionmap::mapping {
namespace {

namespace fs = std::filesystem;

/// 8 s of the scan scenario at 10 Hz, rendered once per build (rendered_run.hpp: six tests here
/// share it), with its ground truth as a TUM file of this process.
struct DbScan {
  test::RenderedRun run = test::rendered_run("scan", 8.0, 10.0, 4);
  const std::string& dir = run.dir;  ///< Shared between processes: read only.
  const SimulationResult& sim = run.sim;
  test::TempDir own;
  const std::string gt_tum = own.file("gt.tum");
  DbScan() { write_tum(gt_tum, sim.dataset.groundtruth); }
};

const DbScan& db_scan() {
  static const DbScan s;
  return s;
}

MapperOptions every_frame() {
  MapperOptions opt;
  opt.nodes.detection_rate_hz = 10.0;
  opt.nodes.linear_update_m = opt.nodes.angular_update_rad = 0.0;
  return opt;
}

TEST(MapDatabase, StoresNodesAndLinksAndContinuesAMap) {
  const DbScan& s = db_scan();
  RgbdSequence seq = read_rgbd_sequence(s.dir);
  const OdometrySource odom(s.sim.dataset.groundtruth, "gt");
  test::TempDir out;
  const std::string path = out.file("map.db");
  RgbdSequence first = seq;
  first.frames.resize(40);
  int words = 0;
  {
    MapDatabase db(path);
    const MapRun a = run_mapper(first, s.sim.dataset.calibration, odom, every_frame(), {}, &db);
    EXPECT_EQ(a.nodes.size(), 40u);
    words = a.vocabulary_words;
    EXPECT_EQ(db.word_descriptors().rows, words);  // The vocabulary is stored as it grows.
  }
  MapDatabase db(path);
  EXPECT_EQ(db.counts().nodes, 40);
  EXPECT_EQ(db.counts().links_odometry, 39);
  const MapRun b = run_mapper(seq, s.sim.dataset.calibration, odom, every_frame(), {}, &db);
  EXPECT_EQ(b.resumed_nodes, 40);
  EXPECT_EQ(b.nodes.size(), seq.frames.size());
  // Continued from long-term memory: the stored vocabulary grew on, and the resumed nodes came
  // back only as proximity candidates needed them.
  EXPECT_GT(b.vocabulary_words, words);
  EXPECT_EQ(db.word_descriptors().rows, b.vocabulary_words);
  int resumed_in_ltm = 0;
  for (int i = 0; i < 40; ++i) resumed_in_ltm += !b.nodes[i].in_working_memory;
  EXPECT_GT(resumed_in_ltm, 0);
  const MapCounts c = db.counts();
  EXPECT_EQ(c.nodes, static_cast<int>(seq.frames.size()));
  EXPECT_EQ(c.links_odometry, c.nodes - 1);
  EXPECT_EQ(db.integrity(), "ok");
  // The stored poses and images come back.
  const std::vector<StoredNode> nodes = db.nodes(true);
  ASSERT_EQ(nodes.size(), seq.frames.size());
  EXPECT_TRUE(nodes[10].T_map_base.isApprox(b.nodes[10].T_map_base, 1e-9));
  EXPECT_EQ(nodes[10].frame.rgb.cols, seq.intrinsics.width);
  EXPECT_EQ(nodes[10].frame.depth.type(), CV_32FC1);
}

int count_nodes(const std::string& path) {
  sqlite3* db = nullptr;
  int n = -1;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_busy_timeout(db, 200);
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db, "SELECT count(*) FROM node", -1, &st, nullptr) == SQLITE_OK && sqlite3_step(st) == SQLITE_ROW) {
      n = sqlite3_column_int(st, 0);
    }
    sqlite3_finalize(st);
  }
  sqlite3_close(db);
  return n;
}

std::string fusionmap_binary() { return (fs::read_symlink("/proc/self/exe").parent_path() / "fusionmap").string(); }

TEST(MapDatabase, AKillDuringMappingLosesAtMostTheNodeBeingWritten) {
  const DbScan& s = db_scan();
  test::TempDir out;
  test::write_file(out.file("every.yaml"), "mapper:\n  nodes: {detection_rate_hz: 10, linear_update_m: 0, angular_update_rad: 0}\n");
  const std::string db = out.file("map.db");
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const std::string bin = fusionmap_binary(), cfg = out.file("every.yaml"), odom = s.gt_tum;
    execl(bin.c_str(), bin.c_str(), "map", s.dir.c_str(), "--odom", odom.c_str(), "--config", cfg.c_str(), "--out",
          out.str().c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  int seen = 0;
  for (int i = 0; i < 600 && seen < 20; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    seen = std::max(seen, count_nodes(db));
  }
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the mapper finished before it could be killed (" << seen << " nodes seen)";
  ASSERT_GE(seen, 20) << "the mapper did not get going";
  MapDatabase reopened(db);
  EXPECT_EQ(reopened.integrity(), "ok");
  const MapCounts c = reopened.counts();
  std::printf("killed after %d nodes were seen: the database has %d nodes and %d odometry links\n", seen, c.nodes,
              c.links_odometry);
  EXPECT_GE(c.nodes, seen);
  EXPECT_LT(c.nodes, 81);
  EXPECT_EQ(c.links_odometry, c.nodes - 1);
  EXPECT_EQ(reopened.nodes(true).size(), static_cast<std::size_t>(c.nodes));  // Every node has its images.
  EXPECT_EQ(reopened.durability().synchronous, "full");  // As `fusionmap map` wrote it, by default.
  // And the map continues from there.
  const MapRun more = run_mapper(read_rgbd_sequence(s.dir), s.sim.dataset.calibration,
                                 OdometrySource(s.sim.dataset.groundtruth, "gt"), every_frame(), {}, &reopened);
  EXPECT_EQ(more.resumed_nodes, c.nodes);
  EXPECT_EQ(reopened.counts().nodes, 81);
}

// A map written by the schema-1 build (nodes, images, links only) opens, is upgraded to schema 2
// in place, and continues: its nodes are rebuilt from their images into working memory.
TEST(MapDatabase, ASchemaOneMapIsUpgradedAndContinued) {
  const DbScan& s = db_scan();
  RgbdSequence seq = read_rgbd_sequence(s.dir);
  const OdometrySource odom(s.sim.dataset.groundtruth, "gt");
  test::TempDir out;
  const std::string path = out.file("v1.db");
  RgbdSequence first = seq;
  first.frames.resize(20);
  {
    MapDatabase db(path);
    run_mapper(first, s.sim.dataset.calibration, odom, every_frame(), {}, &db);
  }
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw,
                         "DROP TABLE word; DROP TABLE node_words; DROP TABLE local_grid; DROP TABLE node_stats; "
                         "PRAGMA user_version = 1;",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(raw);
  MapDatabase db(path);
  EXPECT_EQ(db.statistics().size(), 0u);  // The tables are back, empty.
  const MapRun b = run_mapper(seq, s.sim.dataset.calibration, odom, every_frame(), {}, &db);
  EXPECT_EQ(b.resumed_nodes, 20);
  EXPECT_EQ(b.nodes.size(), seq.frames.size());
  EXPECT_TRUE(b.nodes[0].in_working_memory);
  EXPECT_EQ(db.statistics().size(), seq.frames.size() - 20);
  EXPECT_EQ(db.integrity(), "ok");
}

/// A small node whose images say which node it is (noise seeded by its id), so a node that came
/// back is known to be the one written. Depth in whole millimetres: it round-trips exactly.
RgbdFrame numbered_frame(int id) {
  cv::RNG rng(static_cast<uint64_t>(id));
  RgbdFrame f;
  f.rgb = cv::Mat(48, 64, CV_8UC3);
  rng.fill(f.rgb, cv::RNG::UNIFORM, 0, 256);
  cv::Mat mm(48, 64, CV_16UC1);
  rng.fill(mm, cv::RNG::UNIFORM, 300, 4000);
  mm.convertTo(f.depth, CV_32F, 1e-3);
  return f;
}

void add_numbered_node(MapDatabase& db, int id) {
  std::vector<Link> links;
  if (id > 1) links.push_back({id - 2, id - 1, LinkType::kOdometry, {0.1, 0.0, 0.01 * id}, Eigen::Matrix3d::Identity()});
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.1 * id, -0.05 * id, 0.0);
  db.add_node(id, 0.1 * id, T, numbered_frame(id), 1000.0, links);
}

/// The stored nodes of `a` and `b` are the same: stamps, poses and the images, pixel for pixel.
void expect_same_nodes(const std::vector<StoredNode>& a, const std::vector<StoredNode>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].id, b[i].id);
    EXPECT_EQ(a[i].t, b[i].t);
    EXPECT_TRUE(a[i].T_map_base.isApprox(b[i].T_map_base, 1e-12)) << "node " << a[i].id;
    EXPECT_EQ(cv::norm(a[i].frame.rgb, b[i].frame.rgb, cv::NORM_INF), 0.0) << "node " << a[i].id;
    EXPECT_EQ(cv::norm(a[i].frame.depth, b[i].frame.depth, cv::NORM_INF), 0.0) << "node " << a[i].id;
  }
}

/// Copies the database's files as a crash leaves them: the main file, the WAL, and the shared
/// memory index, which is stale after a crash (the first connection to open the copy rebuilds it).
void copy_as_a_crash_leaves_it(const std::string& from, const std::string& to) {
  for (const char* ext : {"", "-wal", "-shm"}) fs::copy_file(from + ext, to + ext);
}

// A power loss leaves the main file and the WAL as the disk has them. With synchronous=full every
// node commit is on the disk when add_node returns, so what is in the files then is what a power
// loss leaves: the files are copied while the writer still has the map open, nothing
// checkpointed, and the copy must open with every node intact, and continue.
TEST(MapDatabase, APowerLossAfterTheCommitsKeepsEveryNode) {
  test::TempDir dir;
  const std::string path = dir.file("map.db"), copy = dir.file("crash.db"), main_only = dir.file("main_only.db");
  constexpr int kNodes = 12;
  std::vector<StoredNode> written;
  {
    MapDatabase db(path);
    EXPECT_EQ(db.connection_synchronous(), "full");  // The default: what makes the copy the disk's state.
    for (int id = 1; id <= kNodes; ++id) {
      add_numbered_node(db, id);
      db.add_statistics(id, {10.0 + id, id, 0});
    }
    written = db.nodes(true);
    ASSERT_EQ(written.size(), static_cast<std::size_t>(kNodes));
    copy_as_a_crash_leaves_it(path, copy);
    fs::copy_file(path, main_only);
  }
  // The nodes were in the WAL only (no checkpoint yet): the main file alone has none of them. So
  // the copy below has them only if every commit had reached the WAL file.
  EXPECT_GT(fs::file_size(copy + "-wal"), 32u);
  { EXPECT_EQ(MapDatabase(main_only).counts().nodes, 0); }
  MapDatabase reopened(copy);
  EXPECT_EQ(reopened.integrity(), "ok");
  expect_same_nodes(reopened.nodes(true), written);
  EXPECT_EQ(reopened.counts().links_odometry, kNodes - 1);
  // A node's statistics are flushed with the next node's commit: all but the last are certain.
  EXPECT_GE(reopened.statistics().size(), static_cast<std::size_t>(kNodes - 1));
  EXPECT_EQ(reopened.durability().journal_mode, "wal");
  EXPECT_EQ(reopened.durability().synchronous, "full");
  add_numbered_node(reopened, kNodes + 1);  // And the map continues.
  EXPECT_EQ(reopened.counts().nodes, kNodes + 1);
  EXPECT_EQ(reopened.integrity(), "ok");
}

// A power loss while a node is being written leaves its WAL frames torn: the last frame cut short,
// or whole frames without the transaction's commit frame. The map opens without complaint, with
// every node committed before, intact, and continues.
TEST(MapDatabase, APowerLossDuringACommitLosesOnlyThatNode) {
  test::TempDir dir;
  const std::string path = dir.file("map.db");
  constexpr int kNodes = 8;
  std::vector<StoredNode> written;
  std::uintmax_t wal_before_last = 0, wal_after_last = 0;
  {
    MapDatabase db(path);
    for (int id = 1; id <= kNodes; ++id) {
      if (id == kNodes) wal_before_last = fs::file_size(path + "-wal");
      add_numbered_node(db, id);
    }
    wal_after_last = fs::file_size(path + "-wal");
    written = db.nodes(true);
    written.pop_back();
    copy_as_a_crash_leaves_it(path, dir.file("cut.db"));
    copy_as_a_crash_leaves_it(path, dir.file("frames.db"));
  }
  // The last node's commit appended two or more whole frames (24-byte header + a 4096-byte page).
  constexpr std::uintmax_t kFrame = 24 + 4096;
  ASSERT_EQ((wal_after_last - wal_before_last) % kFrame, 0u);
  ASSERT_GE((wal_after_last - wal_before_last) / kFrame, 2u) << "the last node fits in one frame: nothing to tear";
  fs::resize_file(dir.file("cut.db-wal"), wal_after_last - kFrame / 2);      // its commit frame cut in half
  fs::resize_file(dir.file("frames.db-wal"), wal_before_last + kFrame);      // its first frame only
  for (const char* name : {"cut.db", "frames.db"}) {
    SCOPED_TRACE(name);
    std::unique_ptr<MapDatabase> db;
    ASSERT_NO_THROW(db = std::make_unique<MapDatabase>(dir.file(name)));
    EXPECT_EQ(db->integrity(), "ok");
    expect_same_nodes(db->nodes(true), written);
    EXPECT_EQ(db->counts().links_odometry, kNodes - 2);
    add_numbered_node(*db, kNodes);  // Written again, it continues.
    EXPECT_EQ(db->counts().nodes, kNodes);
  }
}

// mapper.database.synchronous reaches the node commits, and the map records it for map-info.
TEST(MapDatabase, TheMapperCommitsWithItsSynchronousSetting) {
  const DbScan& s = db_scan();
  RgbdSequence seq = read_rgbd_sequence(s.dir);
  seq.frames.resize(5);
  const OdometrySource odom(s.sim.dataset.groundtruth, "gt");
  test::TempDir out;
  MapperOptions opt = every_frame();
  opt.database.synchronous = "normal";
  {
    MapDatabase db(out.file("map.db"));
    run_mapper(seq, s.sim.dataset.calibration, odom, opt, {}, &db);
    EXPECT_EQ(db.connection_synchronous(), "normal");
    EXPECT_EQ(db.durability().synchronous, "normal");
  }
  MapDatabase db(out.file("map.db"));
  EXPECT_EQ(db.durability().synchronous, "normal");  // Opening (map-info) does not change it,
  seq = read_rgbd_sequence(s.dir);
  seq.frames.resize(10);
  run_mapper(seq, s.sim.dataset.calibration, odom, every_frame(), {}, &db);
  EXPECT_EQ(db.durability().synchronous, "full");  // writing a node does.
}

std::string error_of(const std::string& path) {
  try {
    MapDatabase db(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(MapDatabase, FilesThatAreNotOurMapsAreRefusedWithAReason) {
  test::TempDir dir;
  test::write_file(dir.file("text.db"), "this is not a database, just some text that is long enough to have a header........");
  EXPECT_NE(error_of(dir.file("text.db")).find("text.db"), std::string::npos) << error_of(dir.file("text.db"));
  // Another program's SQLite database.
  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open(dir.file("other.db").c_str(), &other), SQLITE_OK);
  sqlite3_exec(other, "CREATE TABLE t (a INTEGER); INSERT INTO t VALUES (1);", nullptr, nullptr, nullptr);
  sqlite3_close(other);
  EXPECT_NE(error_of(dir.file("other.db")).find("not a fusionmap map"), std::string::npos) << error_of(dir.file("other.db"));
  // A map from a newer schema.
  { MapDatabase fresh(dir.file("new.db")); }
  sqlite3* newer = nullptr;
  ASSERT_EQ(sqlite3_open(dir.file("new.db").c_str(), &newer), SQLITE_OK);
  sqlite3_exec(newer, "PRAGMA user_version = 99;", nullptr, nullptr, nullptr);
  sqlite3_close(newer);
  EXPECT_NE(error_of(dir.file("new.db")).find("newer"), std::string::npos) << error_of(dir.file("new.db"));
  // A truncated map.
  {
    MapDatabase db(dir.file("cut.db"));
    RgbdFrame f;
    f.rgb = cv::Mat(48, 64, CV_8UC3, cv::Scalar(10, 20, 30));
    f.depth = cv::Mat(48, 64, CV_32FC1, cv::Scalar(1.5f));
    for (int id = 1; id <= 20; ++id) db.add_node(id, 0.1 * id, Eigen::Isometry3d::Identity(), f, 1000.0, {});
  }
  const std::string bytes = test::read_file(dir.file("cut.db"));
  test::write_file(dir.file("cut.db"), bytes.substr(0, bytes.size() / 2));
  const std::string cut = error_of(dir.file("cut.db"));
  EXPECT_NE(cut.find("cut.db"), std::string::npos) << cut;
  EXPECT_FALSE(cut.empty()) << "a truncated map opened without complaint";
}

}  // namespace
/// The scan's camera as the D435i's ROS driver records it: bgr8 colour, 16UC1 depth in mm,
/// CameraInfo, and the camera's mounting in /tf_static.
Bag scan_as_bag(const DbScan& s) {
  const RgbdSequence seq = read_rgbd_sequence(s.dir);
  const Calibration& c = s.sim.dataset.calibration;
  Bag bag;
  bag.connections[1] = {1, "/camera/color/image_raw", "sensor_msgs/Image", "*", ""};
  bag.connections[2] = {2, "/camera/aligned_depth_to_color/image_raw", "sensor_msgs/Image", "*", ""};
  bag.connections[3] = {3, "/camera/color/camera_info", "sensor_msgs/CameraInfo", "*", ""};
  bag.connections[4] = {4, "/tf_static", "tf2_msgs/TFMessage", "*", ""};
  ros::TfMessage tf;
  ros::TransformStamped t;
  t.header.frame_id = "base_link";
  t.child_frame_id = "camera_color_optical_frame";
  t.translation = c.T_base_camera.translation();
  t.rotation = Eigen::Quaterniond(c.T_base_camera.linear());
  tf.transforms.push_back(t);
  bag.messages.push_back({4, 0.0, ros::encode(tf)});
  ros::CameraInfo info;
  info.width = static_cast<uint32_t>(c.camera.width);
  info.height = static_cast<uint32_t>(c.camera.height);
  info.K = {c.camera.fx, 0, c.camera.cx, 0, c.camera.fy, c.camera.cy, 0, 0, 1};
  bag.messages.push_back({3, 0.0, ros::encode(info)});
  for (const RgbdEntry& e : seq.frames) {
    RgbdFrame f;
    EXPECT_TRUE(load_frame(e, seq.depth_scale, f).ok);
    ros::Image rgb;
    rgb.header.stamp = e.t;
    rgb.header.frame_id = "camera_color_optical_frame";
    rgb.height = static_cast<uint32_t>(f.rgb.rows);
    rgb.width = static_cast<uint32_t>(f.rgb.cols);
    rgb.encoding = "bgr8";
    rgb.step = rgb.width * 3;
    rgb.data.assign(f.rgb.data, f.rgb.data + rgb.step * rgb.height);
    bag.messages.push_back({1, e.t, ros::encode(rgb)});
    ros::Image depth = rgb;
    depth.header.stamp = e.t_depth;
    depth.encoding = "16UC1";
    depth.step = depth.width * 2;
    cv::Mat mm;
    f.depth.convertTo(mm, CV_16UC1, 1000.0);
    depth.data.assign(mm.data, mm.data + depth.step * depth.height);
    bag.messages.push_back({2, e.t_depth, ros::encode(depth)});
  }
  return bag;
}

int run_cli(const std::vector<std::string>& args) {
  std::string cmd = fusionmap_binary();
  for (const auto& a : args) cmd += " '" + a + "'";
  return std::system((cmd + " > /dev/null 2>&1").c_str());
}

// A recorded camera maps from its bag exactly as from the dataset it was made of: the same nodes
// and the same cloud, byte for byte, with the camera's mounting from /tf_static. (The memory
// time threshold is off: with it, a loaded machine moves nodes to long-term memory at other
// updates, as RTAB-Map does, and two runs differ.)
TEST(MapFromBag, ARecordedCameraMapsLikeItsDataset) {
  const DbScan& s = db_scan();
  test::TempDir out;
  BagWriteOptions o;
  o.compression = "lz4";
  write_bag(out.file("camera.bag"), scan_as_bag(s), o);
  const std::string odom = s.gt_tum, cfg = out.file("no_time.yaml");
  test::write_file(cfg, "mapper:\n  memory: {time_threshold_ms: 0}\n");
  ASSERT_EQ(run_cli({"map", s.dir, "--odom", odom, "--config", cfg, "--out", out.file("from_dataset")}), 0);
  ASSERT_EQ(run_cli({"map", out.file("camera.bag"), "--odom", odom, "--config", cfg, "--out", out.file("from_bag")}), 0);
  const std::string a = test::read_file(out.file("from_dataset/cloud.ply")), b = test::read_file(out.file("from_bag/cloud.ply"));
  EXPECT_GT(a.size(), 10000u);
  EXPECT_EQ(a, b) << "the cloud from the bag differs from the dataset's";
  EXPECT_EQ(test::read_file(out.file("from_dataset/optimized.tum")), test::read_file(out.file("from_bag/optimized.tum")));
  const Calibration written = read_calibration(out.file("from_bag/bag_rgbd/calibration.yaml"));
  // As the dataset's calibration.yaml has it (both are written to 6 decimals).
  EXPECT_TRUE(written.T_base_camera.isApprox(read_calibration(s.dir + "/calibration.yaml").T_base_camera, 1e-9));
}

}  // namespace fusionmap::mapping

namespace fusionmap::mapping {
namespace {

// The database is self-contained: it stores its camera and its session's options, so that
// map-export rebuilds the map's products from it alone, the same as the mapper assembled them;
// and a map is not continued with another camera.
TEST(MapDatabase, StoresItsCameraAndOptionsAndExportsAlone) {
  const DbScan& s = db_scan();
  RgbdSequence seq = read_rgbd_sequence(s.dir);
  seq.frames.resize(30);
  const OdometrySource odom(s.sim.dataset.groundtruth, "gt");
  const Calibration& calib = s.sim.dataset.calibration;
  MapperOptions opt = every_frame();
  opt.cloud.voxel_size_m = 0.02;
  test::TempDir out;
  MapDatabase db(out.file("map.db"));
  const MapRun run = run_mapper(seq, calib, odom, opt, {}, &db);
  const std::optional<MapCamera> cam = db.camera();
  ASSERT_TRUE(cam);
  EXPECT_EQ(cam->K.fx, seq.intrinsics.fx);
  EXPECT_EQ(cam->K.cy, seq.intrinsics.cy);
  EXPECT_TRUE(cam->T_base_camera.isApprox(calib.T_base_camera, 1e-12));
  std::string note;
  const MapperOptions stored = stored_options(db, note);
  EXPECT_EQ(mapper_options_yaml(stored), mapper_options_yaml(opt)) << note;

  const MapExport e = export_map(db, stored);
  const std::vector<Eigen::Isometry3d> poses = optimized_poses(run);
  const Cloud cloud = assemble_cloud(run.nodes, poses, opt.cloud, db, seq.intrinsics, calib.T_base_camera);
  std::vector<LocalGrid> locals;
  for (const MapNode& n : run.nodes) locals.push_back(n.grid);
  const GlobalGrid grid = assemble_grid(locals, poses, opt.grid);
  std::printf("exported %d nodes (%d optimised): cloud %zu points (the mapper's %zu), grid %dx%d (%dx%d)\n", e.nodes,
              e.optimized, e.cloud.size(), cloud.size(), e.grid.width, e.grid.height, grid.width, grid.height);
  EXPECT_EQ(e.nodes, static_cast<int>(run.nodes.size()));
  EXPECT_EQ(e.optimized, e.nodes);
  // Against the mapper's own assembly from the database (every node rebuilt from its stored
  // images, as for long-term memory): the same points and colours.
  NodeList from_db = run.nodes;
  for (MapNode& n : from_db) n.in_working_memory = false;
  const Cloud rebuilt = assemble_cloud(from_db, poses, opt.cloud, db, seq.intrinsics, calib.T_base_camera);
  ASSERT_EQ(e.cloud.size(), rebuilt.size());
  for (std::size_t i = 0; i < rebuilt.size(); ++i) {
    ASSERT_TRUE(e.cloud[i].p == rebuilt[i].p && e.cloud[i].r == rebuilt[i].r && e.cloud[i].g == rebuilt[i].g &&
                e.cloud[i].b == rebuilt[i].b)
        << i;
  }
  // Against the clouds the mapper kept in RAM: the same points; the colours are the stored
  // JPEG's (quality 90), a few levels off the original.
  ASSERT_EQ(e.cloud.size(), cloud.size());
  double colour = 0, position = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    position = std::max(position, static_cast<double>((e.cloud[i].p - cloud[i].p).norm()));
    colour += std::abs(e.cloud[i].r - cloud[i].r) + std::abs(e.cloud[i].g - cloud[i].g) + std::abs(e.cloud[i].b - cloud[i].b);
  }
  colour /= 3.0 * cloud.size();
  std::printf("against the clouds in RAM: largest position gap %.2g m, mean colour difference %.2f levels\n", position,
              colour);
  EXPECT_LT(position, 1e-5);
  EXPECT_LT(colour, 4.0);
  EXPECT_EQ(e.grid.log_odds, grid.log_odds);
  ASSERT_EQ(e.trajectory.size(), run.nodes.size());
  EXPECT_LT((e.trajectory.back().p - poses.back().translation()).norm(), 1e-9);
  // The command: from the database alone, into a folder.
  const std::string cmd = fmt::format("{} map-export {} --out {} > {} 2>&1", fusionmap_binary(), db.path(),
                                      out.file("export"), out.file("export.log"));
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  EXPECT_EQ(read_ply(out.file("export") + "/cloud.ply").size(), e.cloud.size());
  EXPECT_TRUE(fs::exists(out.file("export") + "/grid.pgm") && fs::exists(out.file("export") + "/grid.yaml"));
  EXPECT_EQ(read_trajectory(out.file("export") + "/optimized.tum").size(), run.nodes.size());
  // Other filters on export: a coarser voxel gives fewer points.
  MapperOptions coarse = stored;
  coarse.cloud.voxel_size_m = 0.08;
  EXPECT_LT(export_map(db, coarse).cloud.size(), e.cloud.size() / 4);

  // Continued with another camera: refused, naming both.
  RgbdSequence other = read_rgbd_sequence(s.dir);
  other.intrinsics.fx *= 1.01;
  const std::string why = test::error_of<Error>([&] { run_mapper(other, calib, odom, opt, {}, &db); });
  EXPECT_NE(why.find("made with the camera"), std::string::npos) << why;
  EXPECT_NE(why.find("this session's"), std::string::npos) << why;
}

}  // namespace
}  // namespace fusionmap::mapping

namespace fusionmap::mapping {
namespace {

// map-reprocess: a map's stored nodes (images, odometry poses and covariances, camera) mapped
// again into a new database. With the same options it gives the same map back; with coarser
// node thresholds, fewer nodes; the odometry's covariances come back as priors and link weights.
TEST(MapDatabase, AMapIsReprocessedFromItsStoredNodesWithOtherOptions) {
  const DbScan& s = db_scan();
  RgbdSequence seq = read_rgbd_sequence(s.dir);
  OdometrySource odom(s.sim.dataset.groundtruth, "gt");
  // A stand-in filter covariance on every ground-truth row: 1 cm, 1 cm, 0.01 rad; its motion 1 mm.
  std::vector<StampedCovariance> cov;
  for (const StampedPose& p : s.sim.dataset.groundtruth) {
    StampedCovariance c;
    c.t = p.t;
    c.cov = Eigen::Vector3d(1e-4, 1e-4, 1e-4).asDiagonal();
    c.has_relative = true;
    c.rel_cov = Eigen::Vector3d(1e-6, 1e-6, 1e-6).asDiagonal();
    cov.push_back(c);
  }
  odom.set_covariances(cov);
  const Calibration& calib = s.sim.dataset.calibration;
  const MapperOptions opt = every_frame();
  test::TempDir out;
  MapDatabase a(out.file("a.db"));
  const MapRun first = run_mapper(seq, calib, odom, opt, {}, &a);
  ASSERT_EQ(a.odometry_covariances().size(), first.nodes.size());
  EXPECT_TRUE(a.odometry_covariances()[1].relative.has_value());

  MapDatabase b(out.file("b.db"));
  const MapRun same = reprocess_map(a, opt, b);
  std::printf("reprocessed with the same options: %zu nodes (%zu), %d priors (%d), %d relative links (%d), %d proximity "
              "links (%d), largest optimised pose gap %.2g m\n",
              same.nodes.size(), first.nodes.size(), same.priors, first.priors, same.relative_links, first.relative_links,
              same.links_of(LinkType::kProximity), first.links_of(LinkType::kProximity),
              [&] {
                double g = 0;
                for (std::size_t i = 0; i < std::min(same.nodes.size(), first.nodes.size()); ++i) {
                  g = std::max(g, (same.optimized_pose(i).translation() - first.optimized_pose(i).translation()).norm());
                }
                return g;
              }());
  ASSERT_EQ(same.nodes.size(), first.nodes.size());
  EXPECT_EQ(same.priors, first.priors);
  EXPECT_EQ(same.relative_links, first.relative_links);
  for (std::size_t i = 0; i < first.nodes.size(); ++i) {
    ASSERT_EQ(same.nodes[i].t, first.nodes[i].t);
    // The links are verified again on the stored (JPEG) colour: the same map within millimetres.
    ASSERT_LT((same.optimized_pose(i).translation() - first.optimized_pose(i).translation()).norm(), 5e-3) << i;
  }
  EXPECT_TRUE(b.camera().has_value());

  MapperOptions coarse = opt;
  coarse.nodes.linear_update_m = 0.1;
  coarse.nodes.angular_update_rad = 0.2;
  MapDatabase c(out.file("c.db"));
  const MapRun fewer = reprocess_map(a, coarse, c);
  std::printf("reprocessed with 0.1 m / 0.2 rad thresholds: %zu nodes (%d not moved enough)\n", fewer.nodes.size(),
              fewer.not_moved);
  EXPECT_LT(fewer.nodes.size(), first.nodes.size() / 2);
  EXPECT_GT(fewer.nodes.size(), 3u);
  EXPECT_EQ(fewer.priors, static_cast<int>(fewer.nodes.size()));
  // The links between the fewer nodes chain the stored motion covariances (not the stand-in).
  EXPECT_EQ(fewer.relative_links, static_cast<int>(fewer.nodes.size()) - 1);

  // Into itself: refused.
  EXPECT_NE(test::error_of<Error>([&] { reprocess_map(a, opt, a); }).find("another database"), std::string::npos);
}

}  // namespace
}  // namespace fusionmap::mapping
