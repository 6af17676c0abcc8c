// The map database: it round-trips nodes and links, a map is continued where it stopped, a
// kill -9 during mapping leaves a database that opens, passes PRAGMA integrity_check and has
// lost at most the node being written, and files that are not our maps are refused with a reason.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "core/error.hpp"
#include "io/trajectory_io.hpp"
#include "mapping/mapper.hpp"
#include "sim/camera_writer.hpp"
#include "sim/simulator.hpp"
#include "test_util.hpp"
#include "vo/vo_runner.hpp"

namespace fusionmap::mapping {
namespace {

namespace fs = std::filesystem;

/// 8 s of the scan scenario at 10 Hz, rendered once per process, with its ground truth as a TUM file.
struct Scan {
  test::TempDir dir;
  SimulationResult sim;
  Scan() {
    Scenario sc = load_scenario(resolve_scenario("scan"));
    sc.duration_s = 8.0;
    sc.camera.rate_hz = 10.0;
    sim = simulate(sc, 4);
    write_simulation(dir.str(), sim, "scan", 4);
    write_camera_stream(sc, 4, dir.str(), 0);
    write_tum(dir.file("gt.tum"), sim.dataset.groundtruth);
  }
};

const Scan& scan() {
  static const Scan s;
  return s;
}

MapperOptions every_frame() {
  MapperOptions opt;
  opt.nodes.detection_rate_hz = 10.0;
  opt.nodes.linear_update_m = opt.nodes.angular_update_rad = 0.0;
  return opt;
}

TEST(MapDatabase, StoresNodesAndLinksAndContinuesAMap) {
  const Scan& s = scan();
  RgbdSequence seq = read_rgbd_sequence(s.dir.str());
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
  const Scan& s = scan();
  test::TempDir out;
  test::write_file(out.file("every.yaml"), "mapper:\n  nodes: {detection_rate_hz: 10, linear_update_m: 0, angular_update_rad: 0}\n");
  const std::string db = out.file("map.db");
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const std::string bin = fusionmap_binary(), cfg = out.file("every.yaml"), odom = s.dir.file("gt.tum");
    execl(bin.c_str(), bin.c_str(), "map", s.dir.str().c_str(), "--odom", odom.c_str(), "--config", cfg.c_str(), "--out",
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
  // And the map continues from there.
  const MapRun more = run_mapper(read_rgbd_sequence(s.dir.str()), s.sim.dataset.calibration,
                                 OdometrySource(s.sim.dataset.groundtruth, "gt"), every_frame(), {}, &reopened);
  EXPECT_EQ(more.resumed_nodes, c.nodes);
  EXPECT_EQ(reopened.counts().nodes, 81);
}

// A map written by the schema-1 build (nodes, images, links only) opens, is upgraded to schema 2
// in place, and continues: its nodes are rebuilt from their images into working memory.
TEST(MapDatabase, ASchemaOneMapIsUpgradedAndContinued) {
  const Scan& s = scan();
  RgbdSequence seq = read_rgbd_sequence(s.dir.str());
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
}  // namespace fusionmap::mapping
