// Raw dumps of the Marvelmind serial stream (bytes only, no arrival times): detection, device-time
// stamps of every clock the packets carry (ms and 1/64 s since wake-up, wrap-around, Unix time),
// and the errors for inputs that are no IPS input or hold no fix, or whose clocks cannot be combined.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "core/error.hpp"
#include "test_util.hpp"
#include "core/rng.hpp"
#include "io/ips_raw.hpp"

namespace fusionmap {

namespace fs = std::filesystem;
using marvelmind::HedgePosition;

namespace {

using test::error_of;
using test::TempDir;

void append(std::vector<uint8_t>& s, const std::vector<uint8_t>& b) { s.insert(s.end(), b.begin(), b.end()); }

void write_bytes(const std::string& path, const std::vector<uint8_t>& b) {
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

HedgePosition raw_fix(int i, uint16_t code = marvelmind::kPositionMm, uint8_t flags = 0x02) {
  HedgePosition h;
  h.code = code;
  if (code == marvelmind::kPositionMmRealTime) {
    h.unix_time_ms = 1765700000000LL + 62 * i;
  } else {
    h.device_timestamp = 5000u + 62u * static_cast<uint32_t>(i);
  }
  h.p_m = Eigen::Vector3d(0.8 + 0.01 * i, 1.2, 0.31);
  h.flags = flags;
  h.address = 7;
  h.time_since_emission_s = 0.050;
  return h;
}

marvelmind::RawDistances raw_distances(int i) {
  marvelmind::RawDistances d;
  d.hedge_address = 7;
  d.entries = {{1, 2.0 + 0.001 * i, true, 0}, {2, 3.0, i % 2 == 0, 0}};
  d.device_timestamp = 5000u + 62u * static_cast<uint32_t>(i);
  d.time_shift_s = 0.040;
  return d;
}

/// 30 fixes with their distances, telemetry and quality every fifth, a beacon list, garbage
/// (with false headers) between frames, and half a frame at the end.
std::vector<uint8_t> raw_dump() {
  std::vector<uint8_t> s = {0x00, 0x13, 0xFF, 0x47, 0x11, 0x00, 0x16, 0x42};  // A serial logger's junk first.
  marvelmind::BeaconPositions b;
  b.beacons = {{1, {0.0, 0.0, 2.5}}, {2, {6.0, 0.0, 2.5}}};
  append(s, marvelmind::encode(b));
  for (int i = 0; i < 30; ++i) {
    append(s, marvelmind::encode(raw_fix(i)));
    append(s, marvelmind::encode(raw_distances(i)));
    if (i % 5 == 0) {
      append(s, marvelmind::encode(marvelmind::Telemetry{3.9 - 0.01 * i, -50 - i}));
      append(s, marvelmind::encode(marvelmind::Quality{7, static_cast<uint8_t>(60 + i), 1}));
    }
    if (i % 7 == 3) append(s, {0xFF, 0x47, 0x06, 0x00, 0x10, 0xAA, 0x55});  // Garbage with a false header.
  }
  const std::vector<uint8_t> last = marvelmind::encode(raw_fix(30));
  s.insert(s.end(), last.begin(), last.begin() + 15);  // The logger stopped mid-frame.
  return s;
}

}  // namespace

TEST(IpsRaw, DumpIsDetectedAndStampedWithTheDeviceClock) {
  TempDir tmp;
  const std::string path = tmp.file("dump.bin");
  const std::vector<uint8_t> dump = raw_dump();
  write_bytes(path, dump);
  EXPECT_FALSE(is_capture_file(path));
  const RawStreamProbe probe = probe_raw_stream(dump.data(), dump.size());
  EXPECT_TRUE(probe.raw);
  EXPECT_GE(probe.good_frames, 3);

  const IpsInput in = read_ips_input(path);
  ASSERT_EQ(in.kind, IpsInputKind::kRawStream);
  const IpsDecodeResult& r = in.result;
  EXPECT_EQ(r.time_source, IpsTimeSource::kDeviceWakeUp);
  ASSERT_EQ(r.fixes.size(), 30u);
  for (int i = 0; i < 30; ++i) {
    const IpsFix& f = r.fixes[static_cast<std::size_t>(i)];
    EXPECT_DOUBLE_EQ(f.t, (5000 + 62 * i) * 1e-3) << i;  // flags bit1: the stamp is in ms.
    EXPECT_NEAR(f.p_hedge_in_map.x(), 0.8 + 0.01 * i, 1e-9) << i;
    EXPECT_DOUBLE_EQ(f.time_since_emission_s, 0.050);
    EXPECT_EQ(f.address, 7);
  }
  ASSERT_EQ(r.ranges.size(), 60u);
  EXPECT_DOUBLE_EQ(r.ranges[2].t, 5.062);
  EXPECT_DOUBLE_EQ(r.ranges[2].time_since_emission_s, 0.040);
  EXPECT_FALSE(r.ranges[3].valid);
  // What carries no stamp is summarised: the beacon list, telemetry and quality.
  EXPECT_EQ(r.beacon_lists, 1);
  ASSERT_EQ(r.beacons.size(), 2u);
  EXPECT_EQ(r.telemetry.packets, 6);
  EXPECT_NEAR(r.telemetry.battery_min_v, 3.65, 1e-12);
  EXPECT_NEAR(r.telemetry.battery_last_v, 3.65, 1e-12);
  EXPECT_EQ(r.telemetry.rssi_min_dbm, -75);
  EXPECT_EQ(r.telemetry.rssi_max_dbm, -50);
  ASSERT_EQ(r.quality_per_address.count(7), 1u);
  const IpsQualitySummary& q = r.quality_per_address.at(7);
  EXPECT_EQ(q.packets, 6);
  EXPECT_EQ(q.min_percent, 60);
  EXPECT_EQ(q.max_percent, 85);
  EXPECT_EQ(q.zones.at(1), 6);
  // Frame counts by code; the garbage and the cut last frame are counted, not decoded.
  EXPECT_EQ(r.stream.frames_per_code.at(marvelmind::kPositionMm), 30);
  EXPECT_EQ(r.stream.frames_per_code.at(marvelmind::kRawDistances), 30);
  EXPECT_EQ(r.stream.frames_per_code.at(marvelmind::kTelemetry), 6);
  EXPECT_EQ(r.stream.frames_per_code.at(marvelmind::kQuality), 6);
  EXPECT_GE(r.stream.bytes_skipped, 8 + 15);
  EXPECT_EQ(r.input_bytes, static_cast<long>(dump.size()));
  const std::string summary = format_decode_summary(r);
  EXPECT_NE(summary.find("arrival times are unknown"), std::string::npos) << summary;
  EXPECT_NE(summary.find("quality of hedgehog 7: 6 packets"), std::string::npos) << summary;
  EXPECT_NE(summary.find("telemetry: 6 packets"), std::string::npos) << summary;
}

// The other clocks: 1/64 s since wake-up (flags bit1 clear), a u32 stamp that wraps around, and
// the real-time codes' Unix time.
TEST(IpsRaw, EveryDeviceClockIsRead) {
  std::vector<uint8_t> s;
  for (int i = 0; i < 4; ++i) append(s, marvelmind::encode(raw_fix(i, marvelmind::kPositionMm, 0x00)));
  IpsDecodeResult r = decode_raw_stream(s.data(), s.size(), "sixty_fourths.bin");
  ASSERT_EQ(r.fixes.size(), 4u);
  EXPECT_DOUBLE_EQ(r.fixes[1].t, 5062 / 64.0);

  s.clear();
  const uint32_t stamps[3] = {0xFFFFFF00u, 0xFFFFFFF0u, 0x00000010u};
  for (uint32_t st : stamps) {
    HedgePosition h = raw_fix(0);
    h.device_timestamp = st;
    append(s, marvelmind::encode(h));
  }
  r = decode_raw_stream(s.data(), s.size(), "wrap.bin");
  ASSERT_EQ(r.fixes.size(), 3u);
  EXPECT_EQ(r.device_clock_wraps, 1);
  EXPECT_DOUBLE_EQ(r.fixes[2].t, (4294967296.0 + 16.0) * 1e-3);
  EXPECT_GT(r.fixes[2].t, r.fixes[1].t);

  s.clear();
  for (int i = 0; i < 3; ++i) append(s, marvelmind::encode(raw_fix(i, marvelmind::kPositionMmRealTime)));
  marvelmind::RawDistances d = raw_distances(0);
  d.code = marvelmind::kRawDistancesRealTime;
  d.unix_time_ms = 1765700000100LL;
  append(s, marvelmind::encode(d));
  r = decode_raw_stream(s.data(), s.size(), "realtime.bin");
  EXPECT_EQ(r.time_source, IpsTimeSource::kDeviceUnixTime);
  ASSERT_EQ(r.fixes.size(), 3u);
  EXPECT_DOUBLE_EQ(r.fixes[2].t, 1765700000.124);
  ASSERT_EQ(r.ranges.size(), 2u);
  EXPECT_DOUBLE_EQ(r.ranges[0].t, 1765700000.1);
}

// Clocks that cannot be combined, or a device time going back, are errors at the frame's offset.
TEST(IpsRaw, ClockConflictsAreErrorsNamingTheByteOffset) {
  std::vector<uint8_t> s = marvelmind::encode(raw_fix(0, marvelmind::kPositionMmRealTime));
  const std::size_t second = s.size();
  append(s, marvelmind::encode(raw_fix(1)));
  std::string e = error_of([&] { decode_raw_stream(s.data(), s.size(), "mixed.bin"); });
  EXPECT_NE(e.find("mixed.bin: byte " + std::to_string(second) + ": a position packet (code 0x0011)"), std::string::npos) << e;
  EXPECT_NE(e.find("no common clock"), std::string::npos) << e;

  s = marvelmind::encode(raw_fix(5));
  append(s, {0x01, 0x02, 0x03});
  const std::size_t back = s.size();
  append(s, marvelmind::encode(raw_fix(2)));
  e = error_of([&] { decode_raw_stream(s.data(), s.size(), "restart.bin"); });
  EXPECT_NE(e.find("restart.bin: byte " + std::to_string(back) + ": the device time of a position packet of hedgehog 7 goes "
                   "backwards (5.124 s after 5.310 s)"),
            std::string::npos)
      << e;
  // Another hedgehog's clock is its own: no error.
  s = marvelmind::encode(raw_fix(5));
  HedgePosition other = raw_fix(2);
  other.address = 9;
  append(s, marvelmind::encode(other));
  EXPECT_EQ(decode_raw_stream(s.data(), s.size(), "two.bin").fixes.size(), 2u);
}

TEST(IpsRaw, InputsWithoutAFixAreNamedErrors) {
  TempDir tmp;
  Rng rng(29, "ips_raw_random");
  std::vector<uint8_t> random(20000);
  for (auto& b : random) b = static_cast<uint8_t>(rng.uniform(0.0, 256.0));
  const std::string noise = tmp.file("noise.bin");
  write_bytes(noise, random);
  std::string e = error_of([&] { read_ips_input(noise); });
  EXPECT_NE(e.find("noise.bin: not an IPS input"), std::string::npos) << e;
  EXPECT_NE(e.find("not a raw Marvelmind stream (0 frames with a good CRC"), std::string::npos) << e;
  EXPECT_NE(e.find("is a NUL byte"), std::string::npos) << e;

  // A raw dump with IMU, telemetry and quality but no position.
  std::vector<uint8_t> s;
  for (int i = 0; i < 8; ++i) {
    marvelmind::RawImu m;
    m.device_timestamp = 100u * static_cast<uint32_t>(i);
    append(s, marvelmind::encode(m));
  }
  append(s, marvelmind::encode(marvelmind::Telemetry{3.7, -61}));
  append(s, marvelmind::encode(marvelmind::Quality{7, 90, std::nullopt}));
  append(s, {0xFF, 0x47, 0x11, 0x00});
  const std::string imu = tmp.file("imu_only.bin");
  write_bytes(imu, s);
  e = error_of([&] { read_ips_input(imu); });
  EXPECT_NE(e.find("imu_only.bin: no position fix in it, read as a raw Marvelmind serial stream"), std::string::npos) << e;
  EXPECT_NE(e.find(std::to_string(s.size()) + " bytes; good frames per code: 0x0003: 8, 0x0006: 1, 0x0007: 1"),
            std::string::npos)
      << e;

  // Fixes, but none of the hedgehog asked for.
  s = marvelmind::encode(raw_fix(0));
  append(s, marvelmind::encode(raw_fix(1)));
  append(s, marvelmind::encode(raw_fix(2)));
  const std::string other = tmp.file("other.bin");
  write_bytes(other, s);
  IpsDecodeOptions opt;
  opt.hedge_address = 3;
  e = error_of([&] { read_ips_input(other, opt); });
  EXPECT_NE(e.find("no position fix of hedgehog 3"), std::string::npos) << e;
  EXPECT_NE(e.find("position packets per hedgehog address: 7: 3"), std::string::npos) << e;

  // A text log with no fix line is an error too.
  const std::string empty_log = tmp.file("empty.log");
  std::ofstream(empty_log) << "# nothing\n1765700000230,6,1630,6,99\n";
  e = error_of([&] { read_ips_input(empty_log); });
  EXPECT_NE(e.find("empty.log: no position fix in it, read as a Marvelmind dashboard CSV log"), std::string::npos) << e;
  EXPECT_NE(e.find("1 of a record type not read"), std::string::npos) << e;
}

}  // namespace fusionmap
