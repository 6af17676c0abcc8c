#include "mapping/map_database.hpp"

#include <fmt/format.h>
#include <sqlite3.h>

#include <sstream>

#include <cstring>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "core/error.hpp"

namespace fusionmap::mapping {

namespace {
constexpr int kApplicationId = 0x464D4150;  // 'FMAP'

/// A prepared statement, finalised on scope exit.
class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql, const std::string& path) : path_(path) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st_, nullptr) != SQLITE_OK) {
      throw Error(fmt::format("{}: {} ({})", path, sqlite3_errmsg(db), sql));
    }
  }
  ~Statement() { sqlite3_finalize(st_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  void bind(int i, double v) { sqlite3_bind_double(st_, i, v); }
  void bind(int i, int v) { sqlite3_bind_int(st_, i, v); }
  void bind(int i, const std::string& v) { sqlite3_bind_text(st_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT); }
  void bind_blob(int i, const std::vector<uchar>& b) {
    if (b.empty()) {
      sqlite3_bind_zeroblob(st_, i, 0);  // An empty vector's data() may be null, which binds NULL.
    } else {
      sqlite3_bind_blob(st_, i, b.data(), static_cast<int>(b.size()), SQLITE_TRANSIENT);
    }
  }
  bool step() {
    const int rc = sqlite3_step(st_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw Error(fmt::format("{}: {}", path_, sqlite3_errmsg(sqlite3_db_handle(st_))));
  }
  double real(int c) const { return sqlite3_column_double(st_, c); }
  int integer(int c) const { return sqlite3_column_int(st_, c); }
  std::string text(int c) const {
    const auto* p = sqlite3_column_text(st_, c);
    return p ? reinterpret_cast<const char*>(p) : "";
  }
  std::vector<uchar> blob(int c) const {
    const auto* p = static_cast<const uchar*>(sqlite3_column_blob(st_, c));
    const int n = sqlite3_column_bytes(st_, c);
    return p && n > 0 ? std::vector<uchar>(p, p + n) : std::vector<uchar>{};
  }

 private:
  sqlite3_stmt* st_ = nullptr;
  std::string path_;
};

const char* kSchema = R"(
CREATE TABLE IF NOT EXISTS node (
  id INTEGER PRIMARY KEY, stamp REAL NOT NULL,
  x REAL, y REAL, z REAL, qx REAL, qy REAL, qz REAL, qw REAL,
  opt_x REAL, opt_y REAL, opt_yaw REAL);
CREATE TABLE IF NOT EXISTS image (
  node_id INTEGER PRIMARY KEY REFERENCES node(id), rgb_jpeg BLOB NOT NULL, depth_png BLOB NOT NULL,
  depth_scale REAL NOT NULL);
CREATE TABLE IF NOT EXISTS link (
  from_id INTEGER NOT NULL, to_id INTEGER NOT NULL, type INTEGER NOT NULL,
  x REAL, y REAL, yaw REAL, i00 REAL, i01 REAL, i02 REAL, i11 REAL, i12 REAL, i22 REAL,
  PRIMARY KEY (from_id, to_id, type));
CREATE TABLE IF NOT EXISTS word (id INTEGER PRIMARY KEY, descriptor BLOB NOT NULL);
CREATE TABLE IF NOT EXISTS node_words (node_id INTEGER PRIMARY KEY REFERENCES node(id), words BLOB NOT NULL);
CREATE TABLE IF NOT EXISTS local_grid (
  node_id INTEGER PRIMARY KEY REFERENCES node(id), sensor_x REAL, sensor_y REAL,
  obstacles BLOB NOT NULL, ground BLOB NOT NULL);
CREATE TABLE IF NOT EXISTS node_stats (
  node_id INTEGER PRIMARY KEY REFERENCES node(id), update_ms REAL, working_memory INTEGER, long_term_memory INTEGER);
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS node_odometry (
  node_id INTEGER PRIMARY KEY REFERENCES node(id), cov BLOB NOT NULL, rel_cov BLOB NOT NULL);
)";

template <class T>
std::vector<uchar> to_blob(const std::vector<T>& v) {
  std::vector<uchar> b(v.size() * sizeof(T));
  if (!v.empty()) std::memcpy(b.data(), v.data(), b.size());
  return b;
}
template <class T>
std::vector<T> from_blob(const std::vector<uchar>& b) {
  std::vector<T> v(b.size() / sizeof(T));
  if (!v.empty()) std::memcpy(v.data(), b.data(), v.size() * sizeof(T));
  return v;
}

/// A node's row (id, stamp, pose, and with images the image columns 9-11).
StoredNode read_node_row(const Statement& s, bool images, const std::string& path) {
  StoredNode n;
  n.id = s.integer(0);
  n.t = s.real(1);
  n.T_map_base.translation() = Eigen::Vector3d(s.real(2), s.real(3), s.real(4));
  n.T_map_base.linear() = Eigen::Quaterniond(s.real(8), s.real(5), s.real(6), s.real(7)).normalized().toRotationMatrix();
  if (images) {
    n.frame.t = n.t;
    n.frame.rgb = cv::imdecode(s.blob(9), cv::IMREAD_COLOR);
    const cv::Mat d16 = cv::imdecode(s.blob(10), cv::IMREAD_UNCHANGED);
    if (n.frame.rgb.empty() || d16.empty() || d16.type() != CV_16UC1) {
      throw Error(fmt::format("{}: node {}: its stored images do not decode", path, n.id));
    }
    d16.convertTo(n.frame.depth, CV_32F, 1.0 / s.real(11));
  }
  return n;
}

/// Fills a node's words and grid from their tables, when stored.
void read_extras(sqlite3* db, const std::string& path, StoredNode& n) {
  Statement w(db, "SELECT words FROM node_words WHERE node_id = ?", path);
  w.bind(1, n.id);
  if (w.step()) {
    n.has_words = true;
    n.words = from_blob<int>(w.blob(0));
  }
  Statement g(db, "SELECT sensor_x, sensor_y, obstacles, ground FROM local_grid WHERE node_id = ?", path);
  g.bind(1, n.id);
  if (g.step()) {
    n.has_grid = true;
    n.grid.sensor = Eigen::Vector2f(static_cast<float>(g.real(0)), static_cast<float>(g.real(1)));
    n.grid.obstacles = from_blob<Eigen::Vector2f>(g.blob(2));
    n.grid.ground = from_blob<Eigen::Vector2f>(g.blob(3));
  }
}
}  // namespace

const char* synchronous_name(Synchronous s) { return s == Synchronous::kFull ? "full" : "normal"; }

MapDatabase::MapDatabase(const std::string& path, Synchronous node_commits) : path_(path), sync_(node_commits) {
  const bool existed = std::filesystem::exists(path);
  if (existed && std::filesystem::is_directory(path)) throw Error(fmt::format("{}: is a directory, not a map database", path));
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK) {
    const std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw Error(fmt::format("{}: cannot open: {}", path, why));
  }
  // Another process reading the map (map-info, a viewer, a test) holds a lock for a moment: wait
  // for it, up to 5 s, rather than fail the mapping with "database is locked". Found when a
  // reader opened a map the instant the mapper was creating it.
  sqlite3_busy_timeout(db_, 5000);
  try {
    check_or_create();
  } catch (...) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
}

MapDatabase::~MapDatabase() { sqlite3_close(db_); }

void MapDatabase::exec(const std::string& sql) const {
  char* msg = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &msg) != SQLITE_OK) {
    const std::string why = msg ? msg : "unknown error";
    sqlite3_free(msg);
    throw Error(fmt::format("{}: {}", path_, why));
  }
}

void MapDatabase::check_or_create() {
  // Reading the header is the first real access: a file that is not SQLite fails here.
  int app = 0, version = 0, tables = 0;
  {
    Statement a(db_, "PRAGMA application_id", path_);
    if (a.step()) app = a.integer(0);
    Statement v(db_, "PRAGMA user_version", path_);
    if (v.step()) version = v.integer(0);
    Statement t(db_, "SELECT count(*) FROM sqlite_master", path_);
    if (t.step()) tables = t.integer(0);
  }
  if (tables > 0 && app != kApplicationId) {
    throw Error(fmt::format("{}: an SQLite database, but not a fusionmap map (application_id {:#x})", path_, app));
  }
  if (app == kApplicationId && version > kMapSchemaVersion) {
    throw Error(fmt::format("{}: map schema {} is newer than this build's {}; use a newer fusionmap", path_, version,
                            kMapSchemaVersion));
  }
  if (tables > 0) {
    const std::string ok = integrity();
    if (ok != "ok") throw Error(fmt::format("{}: corrupt map database: {}", path_, ok));
  }
  exec("PRAGMA journal_mode=WAL");
  apply_synchronous(sync_);
  exec(kSchema);
  exec(fmt::format("PRAGMA application_id={}", kApplicationId));
  exec(fmt::format("PRAGMA user_version={}", kMapSchemaVersion));
}

std::string MapDatabase::integrity() const {
  Statement s(db_, "PRAGMA integrity_check", path_);
  std::string out;
  while (s.step()) out += (out.empty() ? "" : "; ") + s.text(0);
  return out;
}

void MapDatabase::apply_synchronous(Synchronous s) const {
  exec(fmt::format("PRAGMA synchronous={}", synchronous_name(s)));
}

void MapDatabase::set_synchronous(Synchronous s) {
  if (s == sync_) return;
  sync_ = s;
  sync_recorded_ = false;
  apply_synchronous(s);
}

std::string MapDatabase::connection_synchronous() const {
  Statement s(db_, "PRAGMA synchronous", path_);
  const int v = s.step() ? s.integer(0) : -1;
  switch (v) {
    case 0: return "off";
    case 1: return "normal";
    case 2: return "full";
    case 3: return "extra";
    default: return fmt::format("unknown ({})", v);
  }
}

void MapDatabase::set_meta(const std::string& key, const std::string& value) {
  Statement m(db_, "INSERT OR REPLACE INTO meta VALUES (?, ?)", path_);
  m.bind(1, key);
  m.bind(2, value);
  m.step();
}

std::optional<std::string> MapDatabase::meta(const std::string& key) const {
  Statement m(db_, "SELECT value FROM meta WHERE key = ?", path_);
  m.bind(1, key);
  if (!m.step()) return std::nullopt;
  return m.text(0);
}

void MapDatabase::set_camera(const MapCamera& c) {
  const Eigen::Quaterniond q(c.T_base_camera.linear());
  const Eigen::Vector3d t = c.T_base_camera.translation();
  set_meta("camera", fmt::format("{} {} {} {} {} {} {} {} {} {} {} {} {} {}", c.K.width, c.K.height, c.K.fx, c.K.fy, c.K.cx,
                                 c.K.cy, c.K.depth_scale, t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()));
}

std::optional<MapCamera> MapDatabase::camera() const {
  const std::optional<std::string> text = meta("camera");
  if (!text) return std::nullopt;
  std::istringstream in(*text);
  MapCamera c;
  double tx, ty, tz, qx, qy, qz, qw;
  in >> c.K.width >> c.K.height >> c.K.fx >> c.K.fy >> c.K.cx >> c.K.cy >> c.K.depth_scale >> tx >> ty >> tz >> qx >> qy >>
      qz >> qw;
  if (!in) throw Error(fmt::format("{}: the stored camera ('{}') cannot be read", path_, *text));
  c.T_base_camera = Eigen::Translation3d(tx, ty, tz) * Eigen::Quaterniond(qw, qx, qy, qz).normalized();
  return c;
}

Durability MapDatabase::durability() const {
  Durability d;
  Statement j(db_, "PRAGMA journal_mode", path_);
  if (j.step()) d.journal_mode = j.text(0);
  Statement m(db_, "SELECT value FROM meta WHERE key = 'synchronous'", path_);
  if (m.step()) d.synchronous = m.text(0);
  return d;
}

void MapDatabase::add_node(int id, double t, const Eigen::Isometry3d& T, const RgbdFrame& frame, double depth_scale,
                           const std::vector<Link>& links_to_it, const NodeExtras& extras) {
  std::vector<uchar> rgb, depth;
  cv::Mat depth16;
  frame.depth.convertTo(depth16, CV_16U, depth_scale);
  if (!cv::imencode(".jpg", frame.rgb, rgb, {cv::IMWRITE_JPEG_QUALITY, 90}) || !cv::imencode(".png", depth16, depth)) {
    throw Error(fmt::format("{}: could not encode the images of node {}", path_, id));
  }
  exec("BEGIN IMMEDIATE");
  try {
    const Eigen::Quaterniond q(T.linear());
    Statement n(db_, "INSERT INTO node (id, stamp, x, y, z, qx, qy, qz, qw) VALUES (?,?,?,?,?,?,?,?,?)", path_);
    n.bind(1, id);
    n.bind(2, t);
    for (int k = 0; k < 3; ++k) n.bind(3 + k, T.translation()[k]);
    n.bind(6, q.x());
    n.bind(7, q.y());
    n.bind(8, q.z());
    n.bind(9, q.w());
    n.step();
    Statement im(db_, "INSERT INTO image (node_id, rgb_jpeg, depth_png, depth_scale) VALUES (?,?,?,?)", path_);
    im.bind(1, id);
    im.bind_blob(2, rgb);
    im.bind_blob(3, depth);
    im.bind(4, depth_scale);
    im.step();
    for (const Link& l : links_to_it) {
      Statement s(db_, "INSERT OR REPLACE INTO link VALUES (?,?,?,?,?,?,?,?,?,?,?,?)", path_);
      s.bind(1, l.from + 1);
      s.bind(2, l.to + 1);
      s.bind(3, static_cast<int>(l.type));
      s.bind(4, l.measured.x);
      s.bind(5, l.measured.y);
      s.bind(6, l.measured.yaw);
      const Eigen::Matrix3d& I = l.information;
      const double v[6] = {I(0, 0), I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2)};
      for (int k = 0; k < 6; ++k) s.bind(7 + k, v[k]);
      s.step();
    }
    if (extras.words) {
      Statement w(db_, "INSERT INTO node_words (node_id, words) VALUES (?,?)", path_);
      w.bind(1, id);
      w.bind_blob(2, to_blob(*extras.words));
      w.step();
    }
    for (int r = 0; r < extras.new_word_descriptors.rows; ++r) {
      Statement w(db_, "INSERT INTO word (id, descriptor) VALUES (?,?)", path_);
      w.bind(1, extras.first_new_word + r);
      const uchar* d = extras.new_word_descriptors.ptr<uchar>(r);
      w.bind_blob(2, std::vector<uchar>(d, d + extras.new_word_descriptors.cols));
      w.step();
    }
    if (extras.covariance) {
      // The odometry's covariance (x, y, yaw), and that of its motion since the previous node (empty: none).
      auto blob = [](const Eigen::Matrix3d& m) {
        return to_blob(std::vector<double>(m.data(), m.data() + 9));
      };
      Statement c(db_, "INSERT INTO node_odometry (node_id, cov, rel_cov) VALUES (?,?,?)", path_);
      c.bind(1, id);
      c.bind_blob(2, blob(*extras.covariance));
      c.bind_blob(3, extras.relative_covariance ? blob(*extras.relative_covariance) : std::vector<uchar>{});
      c.step();
    }
    if (extras.grid) {
      Statement g(db_, "INSERT INTO local_grid (node_id, sensor_x, sensor_y, obstacles, ground) VALUES (?,?,?,?,?)", path_);
      g.bind(1, id);
      g.bind(2, static_cast<double>(extras.grid->sensor.x()));
      g.bind(3, static_cast<double>(extras.grid->sensor.y()));
      g.bind_blob(4, to_blob(extras.grid->obstacles));
      g.bind_blob(5, to_blob(extras.grid->ground));
      g.step();
    }
    if (!sync_recorded_) {
      exec(fmt::format("INSERT OR REPLACE INTO meta VALUES ('synchronous', '{}')", synchronous_name(sync_)));
    }
    exec("COMMIT");
    sync_recorded_ = true;
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

std::vector<std::optional<Pose2>> MapDatabase::optimized() const {
  std::vector<std::optional<Pose2>> out;
  Statement s(db_, "SELECT opt_x, opt_y, opt_yaw, opt_x IS NULL FROM node ORDER BY id", path_);
  while (s.step()) {
    if (s.integer(3)) out.push_back(std::nullopt);
    else out.push_back(Pose2{s.real(0), s.real(1), s.real(2)});
  }
  return out;
}

void MapDatabase::set_optimized(const std::vector<Pose2>& poses) {
  exec("BEGIN IMMEDIATE");
  try {
    for (std::size_t i = 0; i < poses.size(); ++i) {
      Statement s(db_, "UPDATE node SET opt_x = ?, opt_y = ?, opt_yaw = ? WHERE id = ?", path_);
      s.bind(1, poses[i].x);
      s.bind(2, poses[i].y);
      s.bind(3, poses[i].yaw);
      s.bind(4, static_cast<int>(i) + 1);
      s.step();
    }
    exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

std::vector<StoredNode> MapDatabase::nodes(bool images) const {
  std::vector<StoredNode> out;
  Statement s(db_,
              images ? "SELECT n.id, n.stamp, n.x, n.y, n.z, n.qx, n.qy, n.qz, n.qw, i.rgb_jpeg, i.depth_png, i.depth_scale "
                       "FROM node n JOIN image i ON i.node_id = n.id ORDER BY n.id"
                     : "SELECT id, stamp, x, y, z, qx, qy, qz, qw FROM node ORDER BY id",
              path_);
  while (s.step()) {
    StoredNode n = read_node_row(s, images, path_);
    read_extras(db_, path_, n);
    out.push_back(std::move(n));
  }
  return out;
}

StoredNode MapDatabase::load_node(int id) const {
  Statement s(db_,
              "SELECT n.id, n.stamp, n.x, n.y, n.z, n.qx, n.qy, n.qz, n.qw, i.rgb_jpeg, i.depth_png, i.depth_scale "
              "FROM node n JOIN image i ON i.node_id = n.id WHERE n.id = ?",
              path_);
  s.bind(1, id);
  if (!s.step()) throw Error(fmt::format("{}: no node {} (with images) in the map", path_, id));
  StoredNode n = read_node_row(s, true, path_);
  read_extras(db_, path_, n);
  return n;
}

std::vector<NodeCovariance> MapDatabase::odometry_covariances() const {
  std::vector<NodeCovariance> out;
  Statement s(db_, "SELECT node_id, cov, rel_cov FROM node_odometry ORDER BY node_id", path_);
  while (s.step()) {
    NodeCovariance c;
    c.node_id = s.integer(0);
    const std::vector<double> cov = from_blob<double>(s.blob(1)), rel = from_blob<double>(s.blob(2));
    if (cov.size() != 9 || (!rel.empty() && rel.size() != 9)) {
      throw Error(fmt::format("{}: node {}: its stored odometry covariance is not 3 x 3", path_, c.node_id));
    }
    c.cov = Eigen::Map<const Eigen::Matrix3d>(cov.data());
    if (!rel.empty()) c.relative = Eigen::Matrix3d(Eigen::Map<const Eigen::Matrix3d>(rel.data()));
    out.push_back(c);
  }
  return out;
}

cv::Mat MapDatabase::word_descriptors() const {
  cv::Mat out(0, 32, CV_8U);
  Statement s(db_, "SELECT id, descriptor FROM word ORDER BY id", path_);
  while (s.step()) {
    const std::vector<uchar> d = s.blob(1);
    if (s.integer(0) != out.rows || d.size() != 32) {
      throw Error(fmt::format("{}: word {} is out of order or not a 32-byte descriptor", path_, s.integer(0)));
    }
    out.push_back(cv::Mat(1, 32, CV_8U, const_cast<uchar*>(d.data())).clone());
  }
  return out;
}

void MapDatabase::add_statistics(int id, const NodeStatistics& st) {
  // Not flushed on its own even with kFull: the next node's commit flushes the WAL, this row
  // with it, so a power loss loses at most the last node's statistics for one fsync per node.
  const bool full = sync_ == Synchronous::kFull;
  if (full) apply_synchronous(Synchronous::kNormal);
  try {
    Statement s(db_, "INSERT OR REPLACE INTO node_stats VALUES (?,?,?,?)", path_);
    s.bind(1, id);
    s.bind(2, st.update_ms);
    s.bind(3, st.working_memory);
    s.bind(4, st.long_term_memory);
    s.step();
  } catch (...) {
    if (full) apply_synchronous(sync_);
    throw;
  }
  if (full) apply_synchronous(sync_);
}

std::vector<NodeStatistics> MapDatabase::statistics() const {
  std::vector<NodeStatistics> out;
  Statement s(db_, "SELECT update_ms, working_memory, long_term_memory FROM node_stats ORDER BY node_id", path_);
  while (s.step()) out.push_back({s.real(0), s.integer(1), s.integer(2)});
  return out;
}

std::vector<Link> MapDatabase::links() const {
  std::vector<Link> out;
  Statement s(db_, "SELECT * FROM link ORDER BY to_id, from_id, type", path_);
  while (s.step()) {
    Link l;
    l.from = s.integer(0) - 1;
    l.to = s.integer(1) - 1;
    const int type = s.integer(2);
    if (type < 0 || type > 2) throw Error(fmt::format("{}: link {}-{} has unknown type {}", path_, l.from + 1, l.to + 1, type));
    l.type = static_cast<LinkType>(type);
    l.measured = {s.real(3), s.real(4), s.real(5)};
    l.information << s.real(6), s.real(7), s.real(8), s.real(7), s.real(9), s.real(10), s.real(8), s.real(10), s.real(11);
    out.push_back(l);
  }
  return out;
}

MapCounts MapDatabase::counts() const {
  MapCounts c;
  {
    Statement s(db_, "SELECT count(*), min(x), min(y), max(x), max(y), min(stamp), max(stamp) FROM node", path_);
    if (s.step()) {
      c.nodes = s.integer(0);
      c.min_xy = {s.real(1), s.real(2)};
      c.max_xy = {s.real(3), s.real(4)};
      c.t_first = s.real(5);
      c.t_last = s.real(6);
    }
  }
  Statement s(db_, "SELECT type, count(*) FROM link GROUP BY type", path_);
  while (s.step()) {
    const int n = s.integer(1);
    switch (s.integer(0)) {
      case 0: c.links_odometry = n; break;
      case 1: c.links_loop = n; break;
      case 2: c.links_proximity = n; break;
      default: break;
    }
  }
  return c;
}

}  // namespace fusionmap::mapping
