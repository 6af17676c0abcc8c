// The live serial reader against a pseudo-terminal standing in for the hedgehog: frames, then
// garbage, then a frame cut by an unplug (the pty is closed), then a new pty behind the same path
// (as udev's /dev/serial/by-id link does) and more frames. Every intact frame must come through, in
// order, stamped on arrival, and the recorder's capture must decode to the same rows every time.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <spawn.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

extern char** environ;

#include "core/error.hpp"
#include "io/ips_recorder.hpp"

namespace fusionmap {

namespace fs = std::filesystem;
using marvelmind::HedgePosition;

namespace {

/// A pty pair in raw mode; the master plays the device. The slave end is kept open too, so that
/// bytes written before the reader opens it wait in the line discipline.
struct FakeDevice {
  int master = -1, slave = -1;
  std::string slave_path;
  FakeDevice() {
    termios raw{};
    cfmakeraw(&raw);
    char name[256] = {};
    if (openpty(&master, &slave, name, &raw, nullptr) != 0) throw Error("openpty failed");
    slave_path = name;
  }
  void write_all(const std::vector<uint8_t>& b) const {
    std::size_t done = 0;
    while (done < b.size()) {
      const ssize_t n = ::write(master, b.data() + done, b.size() - done);
      if (n < 0) throw Error("write to the pty master failed");
      done += static_cast<std::size_t>(n);
    }
  }
  void unplug() {
    ::close(slave);
    ::close(master);
    master = slave = -1;
  }
  ~FakeDevice() {
    if (master >= 0) unplug();
  }
};

HedgePosition serial_fix(int i) {
  HedgePosition h;
  h.device_timestamp = 5000u + 62u * static_cast<uint32_t>(i);
  h.p_m = Eigen::Vector3d(0.8 + 0.01 * i, 1.2 - 0.005 * i, 0.31);
  h.flags = 0x02;
  h.address = 7;
  h.time_since_emission_s = 0.050 + 0.001 * (i % 20);
  return h;
}

marvelmind::RawDistances serial_distances(int i) {
  marvelmind::RawDistances d;
  d.hedge_address = 7;
  for (int b = 1; b <= 4; ++b) d.entries.push_back({static_cast<uint8_t>(b), 2.0 + 0.1 * b + 0.001 * i, b != 3 || i % 2 == 0, 0});
  d.device_timestamp = 5000u + 62u * static_cast<uint32_t>(i);
  d.time_shift_s = 0.040;
  return d;
}

void append_bytes(std::vector<uint8_t>& s, const std::vector<uint8_t>& b) { s.insert(s.end(), b.begin(), b.end()); }

/// Polls until `want` stream bytes have been recorded in total, or fails after 5 s.
void pump_until(CaptureRecorder& rec, long want, std::vector<SerialPort::Reading>& log) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (rec.counts().bytes < want) {
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "only " << rec.counts().bytes << " of " << want << " bytes came";
    log.push_back(rec.step(0.05));
  }
}

void pump_until_event(CaptureRecorder& rec, SerialPort::Event e, std::vector<SerialPort::Reading>& log) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  for (;;) {
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "the event did not come";
    log.push_back(rec.step(0.05));
    if (log.back().event == e) return;
  }
}

std::string fusionmap_binary() { return (fs::read_symlink("/proc/self/exe").parent_path() / "fusionmap").string(); }

/// Starts the fusionmap CLI with its output into `log`; returns the child's pid.
pid_t spawn_cli(const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> all = {fusionmap_binary()};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw Error("cannot start " + all[0]);
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST(SerialPort, EveryIntactFrameSurvivesGarbageAndAnUnplug) {
  const fs::path dir = fs::temp_directory_path() / ("fusionmap_serial_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path link = dir / "ttyIPS";
  const std::string capture = (dir / "capture.bin").string();

  auto dev = std::make_unique<FakeDevice>();
  fs::create_symlink(dev->slave_path, link);
  SerialPort port(link.string(), SerialOptions{115200, 0.02});
  CaptureWriter writer(capture);
  CaptureRecorder rec(port, writer);
  std::vector<SerialPort::Reading> log;
  pump_until_event(rec, SerialPort::Event::kConnected, log);

  // Before the unplug: 40 fixes with distances, garbage after every 10th, then half a frame.
  std::vector<uint8_t> first;
  for (int i = 0; i < 40; ++i) {
    append_bytes(first, marvelmind::encode(serial_fix(i)));
    append_bytes(first, marvelmind::encode(serial_distances(i)));
    if (i % 10 == 9) append_bytes(first, {0x00, 0xFF, 0x47, 0x11, 0x00, 0x16, 0xAA, 0x55, 0xFF});
  }
  const std::vector<uint8_t> cut = marvelmind::encode(serial_fix(999));
  first.insert(first.end(), cut.begin(), cut.begin() + 11);
  dev->write_all(first);
  pump_until(rec, static_cast<long>(first.size()), log);

  // The unplug, then the device comes back as a new pty behind the same link.
  dev->unplug();
  pump_until_event(rec, SerialPort::Event::kDisconnected, log);
  dev = std::make_unique<FakeDevice>();
  fs::remove(link);
  fs::create_symlink(dev->slave_path, link);
  pump_until_event(rec, SerialPort::Event::kConnected, log);
  std::vector<uint8_t> second;
  for (int i = 40; i < 60; ++i) append_bytes(second, marvelmind::encode(serial_fix(i)));
  dev->write_all(second);
  pump_until(rec, static_cast<long>(first.size() + second.size()), log);
  EXPECT_EQ(rec.counts().connects, 2);
  EXPECT_EQ(rec.counts().disconnects, 1);
  EXPECT_EQ(rec.counts().positions, 60);

  // Arrival stamps never go backwards, and the capture holds every event.
  for (std::size_t i = 1; i < log.size(); ++i) EXPECT_GE(log[i].arrival_s, log[i - 1].arrival_s);
  const Capture c = read_capture(capture);
  EXPECT_EQ(c.truncated_tail_bytes, 0);
  long data_records = 0;
  for (const auto& r : log) data_records += r.event == SerialPort::Event::kData ? 1 : 0;
  long captured_data = 0;
  for (const auto& r : c.records) captured_data += r.kind == CaptureRecordKind::kData ? 1 : 0;
  EXPECT_EQ(captured_data, data_records);

  const IpsDecodeResult d = decode_capture(c);
  ASSERT_EQ(d.fixes.size(), 60u);
  for (int i = 0; i < 60; ++i) {
    const IpsFix& f = d.fixes[static_cast<std::size_t>(i)];
    EXPECT_NEAR(f.p_hedge_in_map.x(), serial_fix(i).p_m.x(), 1e-9) << i;
    EXPECT_NEAR(f.p_hedge_in_map.y(), serial_fix(i).p_m.y(), 1e-9) << i;
    EXPECT_NEAR(f.time_since_emission_s, serial_fix(i).time_since_emission_s, 1e-9) << i;
    // The fix is for its arrival minus the device's latency field.
    EXPECT_DOUBLE_EQ(f.t_measured(), f.t - serial_fix(i).time_since_emission_s);
    if (i > 0) {
      EXPECT_GE(f.t, d.fixes[static_cast<std::size_t>(i - 1)].t);
    }
  }
  ASSERT_EQ(d.ranges.size(), 160u);
  EXPECT_EQ(d.ranges[2].valid, true);   // Beacon 3 of emission 0 (even): heard.
  EXPECT_EQ(d.ranges[6].valid, false);  // Beacon 3 of emission 1 (odd): not heard.
  EXPECT_EQ(d.connects, 2);
  EXPECT_EQ(d.disconnects, 1);
  EXPECT_EQ(d.stream.frames, 100);
  EXPECT_GE(d.stream.resyncs, 4);        // The garbage after fixes 9, 19, 29, 39 (and the cut frame).
  EXPECT_GT(d.stream.bytes_skipped, 0);

  // A replay is byte-identical, every time.
  const IpsDecodeResult again = decode_capture(read_capture(capture));
  EXPECT_EQ(format_ips(again.fixes), format_ips(d.fixes));
  EXPECT_EQ(format_ips_ranges(again.ranges), format_ips_ranges(d.ranges));
  fs::remove_all(dir);
}

TEST(SerialPort, AbsentDeviceIsRetriedAndANonTerminalIsRefused) {
  const fs::path dir = fs::temp_directory_path() / ("fusionmap_serial_absent_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  SerialPort absent((dir / "ttyNONE").string(), SerialOptions{115200, 0.01});
  const SerialPort::Reading r = absent.poll(0.02);
  EXPECT_EQ(r.event, SerialPort::Event::kNone);
  EXPECT_NE(r.detail.find("ttyNONE"), std::string::npos) << r.detail;
  EXPECT_FALSE(absent.connected());

  const std::string plain = (dir / "plain.txt").string();
  { std::FILE* f = std::fopen(plain.c_str(), "w"); std::fclose(f); }
  SerialPort not_tty(plain);
  EXPECT_THROW(not_tty.poll(0.01), Error);
  EXPECT_THROW(SerialPort(plain, SerialOptions{12345, 0.5}), Error);
  EXPECT_THROW(SerialPort(plain, SerialOptions{115200, 0.0}), Error);
  fs::remove_all(dir);
}

// The commands end to end: `ips record` on the pty while frames arrive in bursts, then `ips
// decode` of the capture twice, into byte-identical files with every frame in them.
TEST(SerialPort, RecordAndDecodeCommandsReplayByteIdentically) {
  const fs::path dir = fs::temp_directory_path() / ("fusionmap_ips_cli_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string link = (dir / "ttyIPS").string(), cap = (dir / "cap.bin").string(), log = (dir / "log.txt").string();
  FakeDevice dev;
  fs::create_symlink(dev.slave_path, link);
  const pid_t rec = spawn_cli({"ips", "record", link, "--out", cap, "--duration", "2.5", "--reconnect-interval", "0.05"}, log);
  for (int burst = 0; burst < 10; ++burst) {
    std::vector<uint8_t> b;
    for (int i = burst * 5; i < burst * 5 + 5; ++i) {
      append_bytes(b, marvelmind::encode(serial_fix(i)));
      append_bytes(b, marvelmind::encode(serial_distances(i)));
    }
    dev.write_all(b);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_EQ(wait_exit(rec), 0) << slurp(log);
  const std::string a = (dir / "a.csv").string(), b = (dir / "b.csv").string(), ra = (dir / "ra.csv").string(),
                    rb = (dir / "rb.csv").string();
  ASSERT_EQ(wait_exit(spawn_cli({"ips", "decode", cap, "--out", a, "--ranges", ra}, log)), 0) << slurp(log);
  ASSERT_EQ(wait_exit(spawn_cli({"ips", "decode", cap, "--out", b, "--ranges", rb}, log)), 0) << slurp(log);
  EXPECT_EQ(slurp(a), slurp(b));
  EXPECT_EQ(slurp(ra), slurp(rb));
  const std::vector<IpsFix> fixes = read_ips(a);
  ASSERT_EQ(fixes.size(), 50u) << slurp(log);
  for (int i = 0; i < 50; ++i) EXPECT_NEAR(fixes[static_cast<std::size_t>(i)].p_hedge_in_map.x(), serial_fix(i).p_m.x(), 1e-9);
  EXPECT_EQ(read_ips_ranges(ra).size(), 200u);
  EXPECT_NE(slurp(log).find("frames: 100 good, 0 bad CRC"), std::string::npos) << slurp(log);
  // A second recording into the same file is refused: a capture is never overwritten by accident.
  EXPECT_NE(wait_exit(spawn_cli({"ips", "record", link, "--out", cap, "--duration", "0.1"}, log)), 0);
  EXPECT_EQ(read_capture(cap).records.empty(), false);
  fs::remove_all(dir);
}

// `ips decode` on a raw dump of the stream (what `cat /dev/ttyACM0 > dump.bin` writes): fixes with
// the device's stamps and a warning that arrival times are unknown; on a random binary file and
// on a dump without a position: a non-zero exit, an error naming the file, and no ips.csv.
TEST(SerialPort, DecodeCommandReadsARawDumpAndFailsOnInputsWithoutFixes) {
  const fs::path dir = fs::temp_directory_path() / ("fusionmap_ips_raw_cli_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string dump = (dir / "dump.bin").string(), log = (dir / "log.txt").string(), out = (dir / "ips.csv").string();
  std::vector<uint8_t> b = {0x13, 0x37};
  for (int i = 0; i < 20; ++i) {
    append_bytes(b, marvelmind::encode(serial_fix(i)));
    append_bytes(b, marvelmind::encode(serial_distances(i)));
  }
  std::ofstream(dump, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  ASSERT_EQ(wait_exit(spawn_cli({"ips", "decode", dump, "--out", out}, log)), 0) << slurp(log);
  const std::vector<IpsFix> fixes = read_ips(out);
  ASSERT_EQ(fixes.size(), 20u);
  EXPECT_DOUBLE_EQ(fixes[3].t, serial_fix(3).device_time_s());
  EXPECT_NE(slurp(log).find("read as a raw Marvelmind serial stream"), std::string::npos) << slurp(log);
  EXPECT_NE(slurp(log).find("has no arrival times"), std::string::npos) << slurp(log);

  const std::string noise = (dir / "noise.bin").string(), none = (dir / "none.csv").string();
  std::vector<uint8_t> n(4096);
  for (std::size_t i = 0; i < n.size(); ++i) n[i] = static_cast<uint8_t>((i * 2654435761u) >> 13);
  std::ofstream(noise, std::ios::binary).write(reinterpret_cast<const char*>(n.data()), static_cast<std::streamsize>(n.size()));
  EXPECT_NE(wait_exit(spawn_cli({"ips", "decode", noise, "--out", none}, log)), 0);
  EXPECT_NE(slurp(log).find("noise.bin: not an IPS input"), std::string::npos) << slurp(log);
  EXPECT_FALSE(fs::exists(none));

  std::vector<uint8_t> imu;
  for (int i = 0; i < 5; ++i) append_bytes(imu, marvelmind::encode(marvelmind::RawImu{}));
  const std::string imu_dump = (dir / "imu.bin").string();
  std::ofstream(imu_dump, std::ios::binary).write(reinterpret_cast<const char*>(imu.data()), static_cast<std::streamsize>(imu.size()));
  EXPECT_NE(wait_exit(spawn_cli({"ips", "decode", imu_dump, "--out", none}, log)), 0);
  EXPECT_NE(slurp(log).find("imu.bin: no position fix in it"), std::string::npos) << slurp(log);
  EXPECT_NE(slurp(log).find("0x0003: 5"), std::string::npos) << slurp(log);
  EXPECT_FALSE(fs::exists(none));
  fs::remove_all(dir);
}

}  // namespace fusionmap
