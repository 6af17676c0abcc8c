#include "io/ips_capture.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <type_traits>

#include "core/angles.hpp"
#include "core/error.hpp"

namespace fusionmap {

namespace {

constexpr char kMagic[8] = {'F', 'M', 'I', 'P', 'S', 'C', 'A', 'P'};
constexpr uint32_t kVersion = 1;
constexpr std::size_t kRecordHeader = 1 + 8 + 4;
/// A serial read returns at most a few kB; a longer record means the file is not what it claims.
constexpr uint32_t kMaxRecordBytes = 1u << 20;

template <class U>
void put_le(std::vector<uint8_t>& out, U v) {
  static_assert(std::is_unsigned_v<U>);
  for (std::size_t i = 0; i < sizeof(U); ++i) out.push_back(static_cast<uint8_t>(v >> (8 * i)));
}

template <class U>
U get_le(const uint8_t* p) {
  U v = 0;
  for (std::size_t i = 0; i < sizeof(U); ++i) v = static_cast<U>(v | (static_cast<U>(p[i]) << (8 * i)));
  return v;
}

uint64_t double_bits(double d) {
  uint64_t u = 0;
  std::memcpy(&u, &d, sizeof u);
  return u;
}

double bits_double(uint64_t u) {
  double d = 0;
  std::memcpy(&d, &u, sizeof d);
  return d;
}

bool known_kind(uint8_t k) {
  return k == static_cast<uint8_t>(CaptureRecordKind::kData) || k == static_cast<uint8_t>(CaptureRecordKind::kConnected) ||
         k == static_cast<uint8_t>(CaptureRecordKind::kDisconnected);
}

std::vector<uint8_t> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open the capture");
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace

CaptureWriter::CaptureWriter(const std::string& path) : path_(path) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) throw Error(path + ": cannot create the capture: " + std::strerror(errno));
  std::vector<uint8_t> head(kMagic, kMagic + sizeof kMagic);
  put_le<uint32_t>(head, kVersion);
  if (std::fwrite(head.data(), 1, head.size(), file_) != head.size() || std::fflush(file_) != 0) {
    throw Error(path_ + ": cannot write the capture: " + std::strerror(errno));
  }
  bytes_written_ = static_cast<long>(head.size());
}

CaptureWriter::~CaptureWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

void CaptureWriter::write(const CaptureRecord& r) {
  if (!std::isfinite(r.arrival_s)) throw Error(path_ + ": a capture record's arrival time must be finite");
  if (r.bytes.size() > kMaxRecordBytes) throw Error(path_ + ": a capture record holds at most 1 MiB");
  std::vector<uint8_t> rec;
  rec.reserve(kRecordHeader + r.bytes.size());
  rec.push_back(static_cast<uint8_t>(r.kind));
  put_le<uint64_t>(rec, double_bits(r.arrival_s));
  put_le<uint32_t>(rec, static_cast<uint32_t>(r.bytes.size()));
  rec.insert(rec.end(), r.bytes.begin(), r.bytes.end());
  if (std::fwrite(rec.data(), 1, rec.size(), file_) != rec.size() || std::fflush(file_) != 0) {
    throw Error(path_ + ": cannot write the capture: " + std::strerror(errno));
  }
  bytes_written_ += static_cast<long>(rec.size());
}

bool is_capture_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[sizeof kMagic] = {};
  return in.read(head, sizeof head) && std::memcmp(head, kMagic, sizeof kMagic) == 0;
}

Capture read_capture(const std::string& path) { return parse_capture(read_all(path), path); }

Capture parse_capture(const std::vector<uint8_t>& b, const std::string& path) {
  if (b.size() < sizeof kMagic + 4 || std::memcmp(b.data(), kMagic, sizeof kMagic) != 0) {
    throw Error(path + ": not a fusionmap IPS capture (no FMIPSCAP header)");
  }
  const uint32_t version = get_le<uint32_t>(b.data() + sizeof kMagic);
  if (version != kVersion) throw Error(fmt::format("{}: capture version {} (this build reads {})", path, version, kVersion));
  Capture c;
  std::size_t at = sizeof kMagic + 4;
  double prev = -INFINITY;
  while (at < b.size()) {
    if (b.size() - at < kRecordHeader) {
      c.truncated_tail_bytes = static_cast<long>(b.size() - at);
      break;
    }
    const uint8_t kind = b[at];
    if (!known_kind(kind)) throw Error(fmt::format("{}: byte {}: unknown capture record kind 0x{:02x}", path, at, kind));
    const double t = bits_double(get_le<uint64_t>(b.data() + at + 1));
    const uint32_t n = get_le<uint32_t>(b.data() + at + 9);
    if (!std::isfinite(t)) throw Error(fmt::format("{}: byte {}: arrival time is not finite", path, at));
    if (t < prev) throw Error(fmt::format("{}: byte {}: arrival time {:.6f} s goes backwards (previous {:.6f} s)", path, at, t, prev));
    if (n > kMaxRecordBytes) throw Error(fmt::format("{}: byte {}: a record of {} bytes (at most 1 MiB)", path, at, n));
    if (b.size() - at - kRecordHeader < n) {
      c.truncated_tail_bytes = static_cast<long>(b.size() - at);
      break;
    }
    CaptureRecord r;
    r.kind = static_cast<CaptureRecordKind>(kind);
    r.arrival_s = t;
    r.bytes.assign(b.begin() + static_cast<std::ptrdiff_t>(at + kRecordHeader),
                   b.begin() + static_cast<std::ptrdiff_t>(at + kRecordHeader + n));
    c.records.push_back(std::move(r));
    prev = t;
    at += kRecordHeader + n;
  }
  return c;
}

namespace {

/// Turns decoded packets into dataset rows stamped with their arrival time.
struct PacketSink {
  const IpsDecodeOptions& opt;
  IpsDecodeResult& r;
  double arrival_s = 0.0;

  bool wanted(int address) {
    if (opt.hedge_address < 0 || address == opt.hedge_address) return true;
    ++r.other_hedge_rows;
    return false;
  }
  void operator()(const marvelmind::HedgePosition& h) {
    ++r.fixes_per_address[h.address];
    if (!wanted(h.address)) return;
    IpsFix f;
    f.t = arrival_s;
    f.p_hedge_in_map = h.p_m;
    f.flags = h.flags;
    f.address = h.address;
    f.time_since_emission_s = h.time_since_emission_s;
    r.fixes.push_back(f);
    constexpr uint16_t kAngleNotApplicable = 0x2000, kAngleBits = 0x0FFF;
    if (h.valid() && (h.angle_raw & kAngleNotApplicable) == 0) {
      const double deg = 0.1 * (h.angle_raw & kAngleBits);
      r.headings.push_back({arrival_s, wrap_angle(deg * kPi / 180.0), h.time_since_emission_s, h.address});
    }
  }
  void operator()(const marvelmind::RawDistances& d) {
    if (!wanted(d.hedge_address)) return;
    for (const auto& e : d.entries) {
      IpsRange x;
      x.t = arrival_s;
      x.time_since_emission_s = d.time_shift_s;
      x.beacon_address = e.beacon_address;
      x.distance_m = e.distance_m;
      x.valid = e.available;
      r.ranges.push_back(x);
    }
  }
  void operator()(const marvelmind::BeaconPositions& b) {
    ++r.beacon_lists;
    r.beacons = b.beacons;
  }
  void operator()(const marvelmind::RawImu&) { ++r.imu_packets; }
  void operator()(const marvelmind::FusedImu&) { ++r.imu_packets; }
};

}  // namespace

IpsDecodeResult decode_capture(const Capture& c, const IpsDecodeOptions& opt) {
  IpsDecodeResult r;
  r.truncated_tail_bytes = c.truncated_tail_bytes;
  marvelmind::StreamDecoder decoder;
  PacketSink sink{opt, r};
  std::vector<marvelmind::Packet> packets;
  auto drain = [&] {
    for (const auto& p : packets) std::visit(sink, p);
    packets.clear();
  };
  for (const CaptureRecord& rec : c.records) {
    sink.arrival_s = rec.arrival_s;
    switch (rec.kind) {
      case CaptureRecordKind::kData: decoder.feed(rec.bytes.data(), rec.bytes.size(), packets); break;
      case CaptureRecordKind::kConnected: ++r.connects; break;
      case CaptureRecordKind::kDisconnected:
        ++r.disconnects;
        decoder.finish(packets);
        break;
    }
    drain();
  }
  decoder.finish(packets);
  drain();
  r.stream = decoder.stats();
  return r;
}

std::string format_decode_summary(const IpsDecodeResult& r) {
  std::string s;
  auto line = [&s](const std::string& l) { s += l + "\n"; };
  const auto& st = r.stream;
  line(fmt::format("frames: {} good, {} bad CRC, {} bad length, {} unsupported code, {} resynchronisations ({} bytes skipped)",
                   st.frames, st.crc_errors, st.bad_length, st.unsupported, st.resyncs, st.bytes_skipped));
  std::string per;
  for (const auto& [a, n] : r.fixes_per_address) per += fmt::format("{}{}: {}", per.empty() ? "" : ", ", a, n);
  line(fmt::format("position fixes: {} written (per hedgehog address: {})", r.fixes.size(), per.empty() ? "none" : per));
  line(fmt::format("raw distances: {} rows", r.ranges.size()));
  line(fmt::format("paired-beacon headings: {} rows", r.headings.size()));
  if (r.other_hedge_rows > 0) line(fmt::format("other hedgehogs: {} fixes and distance packets dropped", r.other_hedge_rows));
  line(fmt::format("IMU packets: {} (not part of the dataset); beacon lists: {}", r.imu_packets, r.beacon_lists));
  for (const Beacon& b : r.beacons) {
    line(fmt::format("  beacon {}: [{:.3f}, {:.3f}, {:.3f}] m", b.address, b.p_in_map.x(), b.p_in_map.y(), b.p_in_map.z()));
  }
  if (r.connects + r.disconnects > 0) line(fmt::format("device: {} connects, {} disconnects", r.connects, r.disconnects));
  if (r.truncated_tail_bytes > 0) {
    line(fmt::format("truncated last record: {} bytes dropped (the recorder stopped mid-write)", r.truncated_tail_bytes));
  }
  if (r.unsupported_lines > 0) line(fmt::format("dashboard lines of other record types: {} skipped", r.unsupported_lines));
  return s;
}

}  // namespace fusionmap
