// Captures of the Marvelmind stream and the dashboard's CSV log: the capture file's round trip and
// its bad-input rules (truncated tail, wrong magic, unknown record, time going backwards), the
// decoding of frames split across records or cut by an unplug, the hedge-address filter, both
// dashboard line layouts with their errors, and the dashboard reader's refusal of binary files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/angles.hpp"
#include "core/error.hpp"
#include "test_util.hpp"
#include "io/ips_capture.hpp"
#include "io/marvelmind_dashboard.hpp"

namespace fusionmap {

namespace fs = std::filesystem;

namespace {

using test::error_of;
using test::TempDir;

CaptureRecord data(double t, const std::vector<uint8_t>& b) { return {CaptureRecordKind::kData, t, b}; }
CaptureRecord event(CaptureRecordKind k, double t, const std::string& text) { return {k, t, std::vector<uint8_t>(text.begin(), text.end())}; }

marvelmind::HedgePosition fix(int i, uint8_t address = 5) {
  marvelmind::HedgePosition h;
  h.device_timestamp = 100u + static_cast<uint32_t>(i);
  h.p_m = Eigen::Vector3d(1.0 + 0.1 * i, 2.0, 0.3);
  h.address = address;
  h.time_since_emission_s = 0.061;
  return h;
}

void write_records(const std::string& path, const std::vector<CaptureRecord>& recs) {
  CaptureWriter w(path);
  for (const auto& r : recs) w.write(r);
}

void write_text(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

}  // namespace

TEST(IpsCapture, RoundTripsAndDropsATruncatedLastRecord) {
  TempDir tmp;
  const std::string path = tmp.file("c.bin");
  const std::vector<uint8_t> f = marvelmind::encode(fix(0));
  write_records(path, {event(CaptureRecordKind::kConnected, 10.0, "/dev/ttyACM0"), data(10.5, f),
                       event(CaptureRecordKind::kDisconnected, 11.0, "read: EIO"), data(12.25, f)});
  ASSERT_TRUE(is_capture_file(path));
  Capture c = read_capture(path);
  ASSERT_EQ(c.records.size(), 4u);
  EXPECT_EQ(c.records[0].kind, CaptureRecordKind::kConnected);
  EXPECT_EQ(std::string(c.records[0].bytes.begin(), c.records[0].bytes.end()), "/dev/ttyACM0");
  EXPECT_EQ(c.records[1].bytes, f);
  EXPECT_EQ(c.records[3].arrival_s, 12.25);
  EXPECT_EQ(c.truncated_tail_bytes, 0);

  // A recorder killed mid-record: the cut record is dropped and counted, the rest kept.
  fs::resize_file(path, fs::file_size(path) - 5);
  c = read_capture(path);
  EXPECT_EQ(c.records.size(), 3u);
  EXPECT_EQ(c.truncated_tail_bytes, static_cast<long>(13 + f.size() - 5));
}

TEST(IpsCapture, BadFilesAreErrorsThatNameTheFileAndPlace) {
  TempDir tmp;
  const std::string not_capture = tmp.file("n.bin");
  write_text(not_capture, "t_s,x_m\n");
  EXPECT_FALSE(is_capture_file(not_capture));
  EXPECT_NE(error_of([&] { read_capture(not_capture); }).find("not a fusionmap IPS capture"), std::string::npos);

  const std::string back = tmp.file("back.bin");
  write_records(back, {data(5.0, {1, 2}), data(4.0, {3})});
  const std::string e = error_of([&] { read_capture(back); });
  EXPECT_NE(e.find("back.bin: byte 27: arrival time 4.000000 s goes backwards"), std::string::npos) << e;

  const std::string kind = tmp.file("kind.bin");
  write_records(kind, {data(1.0, {1})});
  {
    std::fstream io(kind, std::ios::in | std::ios::out | std::ios::binary);
    io.seekp(12);
    io.put('Q');
  }
  EXPECT_NE(error_of([&] { read_capture(kind); }).find("byte 12: unknown capture record kind 0x51"), std::string::npos);
  EXPECT_THROW(CaptureWriter(tmp.file("no/such/dir/c.bin")), Error);
}

TEST(IpsCapture, DecodesSplitFramesAtTheirLastByteAndDropsAFrameCutByAnUnplug) {
  const std::vector<uint8_t> a = marvelmind::encode(fix(0)), b = marvelmind::encode(fix(1)), c = marvelmind::encode(fix(2));
  Capture cap;
  cap.records.push_back(data(1.0, std::vector<uint8_t>(a.begin(), a.begin() + 10)));
  cap.records.push_back(data(1.1, std::vector<uint8_t>(a.begin() + 10, a.end())));   // a completes at 1.1
  cap.records.push_back(data(1.2, std::vector<uint8_t>(b.begin(), b.begin() + 20)));  // b is cut...
  cap.records.push_back(event(CaptureRecordKind::kDisconnected, 1.3, "unplugged"));
  cap.records.push_back(event(CaptureRecordKind::kConnected, 2.0, "/dev/ttyACM0"));
  // ...and its tail after the reconnect must not be glued to its head.
  cap.records.push_back(data(2.1, std::vector<uint8_t>(b.begin() + 20, b.end())));
  cap.records.push_back(data(2.2, c));
  const IpsDecodeResult r = decode_capture(cap);
  ASSERT_EQ(r.fixes.size(), 2u);
  EXPECT_EQ(r.fixes[0].t, 1.1);
  EXPECT_NEAR(r.fixes[0].p_hedge_in_map.x(), 1.0, 1e-12);
  EXPECT_EQ(r.fixes[1].t, 2.2);
  EXPECT_NEAR(r.fixes[1].p_hedge_in_map.x(), 1.2, 1e-12);
  EXPECT_NEAR(r.fixes[1].t_measured(), 2.2 - 0.061, 1e-12);
  EXPECT_EQ(r.stream.frames, 2);
  EXPECT_GE(r.stream.bytes_skipped, static_cast<long>(b.size()));
  EXPECT_EQ(r.disconnects, 1);
  EXPECT_EQ(r.connects, 1);
}

// The angle field of paired beacons: bits 0-11 in 0.1 deg; none when bit 13 says it does not
// apply or the fix is flagged not valid.
TEST(IpsCapture, PairedHeadingComesFromTheAngleField) {
  std::vector<uint8_t> s;
  const uint16_t angles[4] = {1234, 0x2000 | 1234, 3599, 900};
  for (int i = 0; i < 4; ++i) {
    marvelmind::HedgePosition h = fix(i);
    h.angle_raw = angles[i];
    if (i == 3) h.flags = 0x01;  // Not valid.
    const auto f = marvelmind::encode(h);
    s.insert(s.end(), f.begin(), f.end());
  }
  Capture cap;
  cap.records.push_back(data(7.0, s));
  const IpsDecodeResult r = decode_capture(cap);
  ASSERT_EQ(r.headings.size(), 2u);
  EXPECT_NEAR(r.headings[0].yaw_rad, 123.4 * kPi / 180.0, 1e-12);
  EXPECT_NEAR(r.headings[1].yaw_rad, -0.1 * kPi / 180.0, 1e-12);  // 359.9 deg, wrapped.
  EXPECT_EQ(r.headings[0].t, 7.0);
  EXPECT_NEAR(r.headings[0].time_since_emission_s, 0.061, 1e-12);
  EXPECT_EQ(r.headings[0].address, 5);
}

TEST(IpsCapture, KeepsOneHedgehogAndCountsTheOthers) {
  Capture cap;
  std::vector<uint8_t> s;
  for (int i = 0; i < 6; ++i) {
    const auto f = marvelmind::encode(fix(i, i % 3 == 0 ? 9 : 5));
    s.insert(s.end(), f.begin(), f.end());
  }
  cap.records.push_back(data(3.0, s));
  IpsDecodeResult all = decode_capture(cap);
  EXPECT_EQ(all.fixes.size(), 6u);
  EXPECT_EQ(all.fixes_per_address.at(5), 4);
  EXPECT_EQ(all.fixes_per_address.at(9), 2);
  IpsDecodeOptions opt;
  opt.hedge_address = 5;
  const IpsDecodeResult one = decode_capture(cap, opt);
  EXPECT_EQ(one.fixes.size(), 4u);
  EXPECT_EQ(one.other_hedge_rows, 2);
  for (const IpsFix& f : one.fixes) EXPECT_EQ(f.address, 5);
  EXPECT_NE(format_decode_summary(one).find("5: 4, 9: 2"), std::string::npos) << format_decode_summary(one);
}

TEST(IpsCapture, ReadsBothDashboardLayouts) {
  TempDir tmp;
  const std::string path = tmp.file("hedgehog.log");
  write_text(path,
             "1765700000100,0,1500,5,1.250,2.500,0.300,1,3.101,2,4.202,3,2.903,4,3.504\r\n"
             "1765700000162,62,1562,5,1.260,2.510,0.300\n"
             "\n"
             "1765700000224,62,1624,41,17,5,1.270,2.520,0.301,2,4096,57\n"
             "1765700000230,6,1630,6,99\n"
             "1765700000286, 62, 1686, 5, 1.280, 2.530, 0.302, 1, 3.111\n");
  const IpsDecodeResult r = read_dashboard_log(path);
  ASSERT_EQ(r.fixes.size(), 4u);
  EXPECT_DOUBLE_EQ(r.fixes[0].t, 1765700000.100);
  EXPECT_EQ(r.fixes[0].address, 5);
  EXPECT_DOUBLE_EQ(r.fixes[0].p_hedge_in_map.y(), 2.5);
  EXPECT_EQ(r.fixes[0].flags, 0);
  EXPECT_EQ(r.fixes[2].flags, 2);
  EXPECT_NEAR(r.fixes[2].time_since_emission_s, 0.057, 1e-12);
  EXPECT_DOUBLE_EQ(r.fixes[2].p_hedge_in_map.z(), 0.301);
  ASSERT_EQ(r.ranges.size(), 5u);
  EXPECT_EQ(r.ranges[1].beacon_address, 2);
  EXPECT_DOUBLE_EQ(r.ranges[1].distance_m, 4.202);
  EXPECT_DOUBLE_EQ(r.ranges[4].distance_m, 3.111);
  EXPECT_EQ(r.unsupported_lines, 1);
}

TEST(IpsCapture, DashboardErrorsNameTheLineAndField) {
  TempDir tmp;
  const std::string nan = tmp.file("nan.log"), back = tmp.file("back.log");
  write_text(nan, "1765700000100,0,1500,5,1.250,2.500,0.300\n1765700000162,62,1562,5,nan,2.510,0.300\n");
  write_text(back, "1765700000100,0,1500,5,1.250,2.500,0.300\n1765700000000,62,1562,5,1.0,2.510,0.300\n");
  std::string e = error_of([&] { read_dashboard_log(nan); });
  EXPECT_NE(e.find("nan.log:2"), std::string::npos) << e;
  EXPECT_NE(e.find("x_m"), std::string::npos) << e;
  e = error_of([&] { read_dashboard_log(back); });
  EXPECT_NE(e.find("back.log:2"), std::string::npos) << e;
  EXPECT_NE(e.find("goes backwards"), std::string::npos) << e;
  // Found by fuzz_csv: an address far beyond any integer was cast before its range was checked.
  const std::string huge = tmp.file("huge.log");
  write_text(huge, "1765700000100,0,1500,5,1.250,2.500,0.300,1,3.101,6666666666666666666666871,2.5\n");
  e = error_of([&] { read_dashboard_log(huge); });
  EXPECT_NE(e.find("huge.log:1"), std::string::npos) << e;
  EXPECT_NE(e.find("beacon address"), std::string::npos) << e;
}

// A binary file is never read as CSV: a serial dump, control bytes, a NUL further on.
TEST(IpsCapture, DashboardReaderRefusesBinaryFiles) {
  TempDir tmp;
  const std::string dump = tmp.file("dump.bin");
  std::string frames;
  for (int i = 0; i < 3; ++i) {
    const auto f = marvelmind::encode(fix(i));
    frames.append(f.begin(), f.end());
  }
  write_text(dump, frames);  // 0xFF 0x47 0x11 0x00: the code's high byte is the first NUL.
  std::string e = error_of([&] { read_dashboard_log(dump); });
  EXPECT_NE(e.find("dump.bin: not a text file, so not a Marvelmind dashboard CSV log: byte 3 is a NUL byte"), std::string::npos)
      << e;

  // No NUL, but control bytes and bytes that never occur in UTF-8.
  std::string junk = "1765700000100,0,1500,5,1.250,2.500,0.300\n";
  for (int i = 0; i < 20; ++i) junk += "\x01\x02\xFF\xFE\x1B abc\n";
  const std::string ctl = tmp.file("ctl.log");
  write_text(ctl, junk);
  e = error_of([&] { read_dashboard_log(ctl); });
  EXPECT_NE(e.find("ctl.log: not a text file"), std::string::npos) << e;
  EXPECT_NE(e.find("100 of its first " + std::to_string(junk.size()) + " bytes"), std::string::npos) << e;

  // A NUL beyond the probed start is an error naming its line.
  const std::string late = tmp.file("late.log");
  std::string text = "1765700000100,0,1500,5,1.250,2.500,0.300\n1765700000162,62,1562,5,1.260,2.510,0.300\n";
  text += std::string("1765700000224,62,1624,5,1.2") + '\0' + "70,2.520,0.301\n";
  write_text(late, text);
  TextCheckOptions small;
  small.probe_bytes = 16;
  e = error_of([&] { read_dashboard_log(late, {}, small); });
  EXPECT_NE(e.find("late.log:3"), std::string::npos) << e;
  EXPECT_NE(e.find("NUL byte"), std::string::npos) << e;
  // The same log without the NUL is read.
  text.erase(text.find('\0'), 1);
  std::ofstream(late, std::ios::binary | std::ios::trunc) << text;
  EXPECT_EQ(read_dashboard_log(late).fixes.size(), 3u);
}

}  // namespace fusionmap
