#include "io/rosbag_writer.hpp"

#include <bzlib.h>
#include <fmt/format.h>
#include <lz4frame.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>
#include <map>
#include <set>

#include "core/error.hpp"

namespace fusionmap {

namespace {

constexpr uint8_t kOpMessageData = 0x02, kOpBagHeader = 0x03, kOpIndexData = 0x04, kOpChunk = 0x05,
                  kOpChunkInfo = 0x06, kOpConnection = 0x07;
/// rosbag pads the bag header record's fields and data to this many bytes (plus their two lengths).
constexpr std::size_t kBagHeaderLength = 4096;

using Bytes = std::vector<uint8_t>;

template <class T>
void put(Bytes& b, T v) {
  const std::size_t n = b.size();
  b.resize(n + sizeof(T));
  std::memcpy(b.data() + n, &v, sizeof(T));
}

Bytes time_bytes(double t) {
  Bytes b;
  const double sec = std::floor(t);
  put<uint32_t>(b, static_cast<uint32_t>(sec));
  put<uint32_t>(b, static_cast<uint32_t>(std::llround((t - sec) * 1e9) % 1000000000LL));
  return b;
}

/// "len name=value" fields, the layout of a record header and of a connection record's data.
struct Fields {
  Bytes b;
  Fields& add(const std::string& name, const Bytes& value) {
    put<uint32_t>(b, static_cast<uint32_t>(name.size() + 1 + value.size()));
    b.insert(b.end(), name.begin(), name.end());
    b.push_back('=');
    b.insert(b.end(), value.begin(), value.end());
    return *this;
  }
  Fields& add(const std::string& name, const std::string& value) { return add(name, Bytes(value.begin(), value.end())); }
  template <class T>
  Fields& add_num(const std::string& name, T v) {
    Bytes raw;
    put<T>(raw, v);
    return add(name, raw);
  }
};

void record(Bytes& out, const Fields& header, const Bytes& data) {
  put<uint32_t>(out, static_cast<uint32_t>(header.b.size()));
  out.insert(out.end(), header.b.begin(), header.b.end());
  put<uint32_t>(out, static_cast<uint32_t>(data.size()));
  out.insert(out.end(), data.begin(), data.end());
}

void connection_record(Bytes& out, const BagConnection& c) {
  Fields h;
  h.add("op", std::string(1, static_cast<char>(kOpConnection))).add_num<uint32_t>("conn", c.id).add("topic", c.topic);
  Fields d;
  d.add("topic", c.topic).add("type", c.type).add("md5sum", c.md5sum.empty() ? "*" : c.md5sum);
  d.add("message_definition", c.definition);
  record(out, h, d.b);
}

Bytes compress(const Bytes& raw, const std::string& how, const std::string& path) {
  if (how == "none") return raw;
  Bytes out;
  if (how == "bz2") {
    unsigned int n = static_cast<unsigned int>(raw.size() + raw.size() / 100 + 600);
    out.resize(n);
    const int rc = BZ2_bzBuffToBuffCompress(reinterpret_cast<char*>(out.data()), &n,
                                            const_cast<char*>(reinterpret_cast<const char*>(raw.data())),
                                            static_cast<unsigned int>(raw.size()), 9, 0, 30);
    if (rc != BZ_OK) throw Error(fmt::format("{}: bz2 compression failed ({})", path, rc));
    out.resize(n);
    return out;
  }
  if (how == "lz4") {
    // With a content checksum, so that a reader can tell a corrupt chunk from a good one.
    LZ4F_preferences_t prefs{};
    prefs.frameInfo.contentChecksumFlag = LZ4F_contentChecksumEnabled;
    // roslz4 (rosbag's reader) takes independent blocks only: linked ones are "malformed data".
    prefs.frameInfo.blockMode = LZ4F_blockIndependent;
    out.resize(LZ4F_compressFrameBound(raw.size(), &prefs));
    const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), raw.data(), raw.size(), &prefs);
    if (LZ4F_isError(n)) throw Error(fmt::format("{}: lz4 compression failed ({})", path, LZ4F_getErrorName(n)));
    out.resize(n);
    return out;
  }
  throw Error(fmt::format("{}: bag compression '{}' is not one of none, bz2, lz4", path, how));
}

struct ChunkInfo {
  uint64_t pos = 0;
  double start = 0, end = 0;
  std::map<uint32_t, uint32_t> counts;
};

}  // namespace

struct BagWriter::Impl {
  std::string path;
  BagWriteOptions opt;
  std::ofstream out;
  uint64_t size = 0;  ///< Bytes written so far.
  std::map<uint32_t, BagConnection> connections;
  std::set<uint32_t> in_file;  ///< Connections whose record is already in a chunk.
  std::vector<ChunkInfo> chunks;
  Bytes raw;  ///< The open chunk's records.
  ChunkInfo info;
  std::map<uint32_t, std::vector<std::pair<double, uint32_t>>> index;
  bool closed = false;

  void append(const Bytes& b) {
    out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
    if (!out) throw Error(fmt::format("{}: cannot write the bag (disk full?)", path));
    size += b.size();
  }

  void flush_chunk() {
    if (raw.empty()) return;
    info.pos = size;
    Fields h;
    h.add("op", std::string(1, static_cast<char>(kOpChunk))).add("compression", opt.compression).add_num<uint32_t>("size", static_cast<uint32_t>(raw.size()));
    Bytes rec;
    record(rec, h, compress(raw, opt.compression, path));
    if (opt.index) {
      for (const auto& [conn, entries] : index) {
        Fields ih;
        ih.add("op", std::string(1, static_cast<char>(kOpIndexData))).add_num<uint32_t>("ver", 1).add_num<uint32_t>("conn", conn);
        ih.add_num<uint32_t>("count", static_cast<uint32_t>(entries.size()));
        Bytes d;
        for (const auto& [t, offset] : entries) {
          const Bytes tb = time_bytes(t);
          d.insert(d.end(), tb.begin(), tb.end());
          put<uint32_t>(d, offset);
        }
        record(rec, ih, d);
      }
    }
    append(rec);
    chunks.push_back(std::move(info));
    info = ChunkInfo{};
    index.clear();
    raw.clear();
  }

  void write(uint32_t connection, double t, const uint8_t* data, std::size_t n) {
    const auto c = connections.find(connection);
    if (c == connections.end()) {
      throw Error(fmt::format("{}: a message names connection {}, which the bag does not have", path, connection));
    }
    if (raw.empty()) info.start = info.end = t;
    if (in_file.insert(connection).second) connection_record(raw, c->second);
    index[connection].emplace_back(t, static_cast<uint32_t>(raw.size()));
    Fields h;
    h.add("op", std::string(1, static_cast<char>(kOpMessageData))).add_num<uint32_t>("conn", connection).add("time", time_bytes(t));
    put<uint32_t>(raw, static_cast<uint32_t>(h.b.size()));
    raw.insert(raw.end(), h.b.begin(), h.b.end());
    put<uint32_t>(raw, static_cast<uint32_t>(n));
    raw.insert(raw.end(), data, data + n);
    info.start = std::min(info.start, t);
    info.end = std::max(info.end, t);
    ++info.counts[connection];
    if (raw.size() >= opt.chunk_size) flush_chunk();
  }

  Bytes bag_header(uint64_t index_pos) const {
    // Padded with spaces to its fixed length, as rosbag writes it.
    Fields h;
    h.add("op", std::string(1, static_cast<char>(kOpBagHeader))).add_num<uint64_t>("index_pos", index_pos);
    h.add_num<uint32_t>("conn_count", opt.index ? static_cast<uint32_t>(connections.size()) : 0);
    h.add_num<uint32_t>("chunk_count", opt.index ? static_cast<uint32_t>(chunks.size()) : 0);
    Bytes head;
    record(head, h, Bytes(kBagHeaderLength - h.b.size(), ' '));
    return head;
  }

  void close() {
    flush_chunk();
    uint64_t index_pos = 0;
    if (opt.index) {
      index_pos = size;
      Bytes rec;
      for (const auto& [id, c] : connections) connection_record(rec, c);
      for (const ChunkInfo& ci : chunks) {
        Fields h;
        h.add("op", std::string(1, static_cast<char>(kOpChunkInfo))).add_num<uint32_t>("ver", 1).add_num<uint64_t>("chunk_pos", ci.pos);
        h.add("start_time", time_bytes(ci.start)).add("end_time", time_bytes(ci.end));
        h.add_num<uint32_t>("count", static_cast<uint32_t>(ci.counts.size()));
        Bytes d;
        for (const auto& [conn, n] : ci.counts) {
          put<uint32_t>(d, conn);
          put<uint32_t>(d, n);
        }
        record(rec, h, d);
      }
      append(rec);
    }
    out.seekp(13);
    const Bytes head = bag_header(index_pos);
    out.write(reinterpret_cast<const char*>(head.data()), static_cast<std::streamsize>(head.size()));
    out.close();
    if (!out) throw Error(fmt::format("{}: cannot write the bag", path));
    closed = true;
  }
};

BagWriter::BagWriter(const std::string& path, const BagWriteOptions& opt) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->opt = opt;
  if (opt.compression != "none" && opt.compression != "bz2" && opt.compression != "lz4") {
    throw Error(fmt::format("{}: bag compression '{}' is not one of none, bz2, lz4", path, opt.compression));
  }
  impl_->out.open(path, std::ios::binary | std::ios::trunc);
  if (!impl_->out) throw Error(fmt::format("{}: cannot create the bag", path));
  const std::string magic = "#ROSBAG V2.0\n";
  impl_->append(Bytes(magic.begin(), magic.end()));
  impl_->append(impl_->bag_header(0));  // Rewritten by close() with the index's place.
}

BagWriter::~BagWriter() {
  if (impl_ && !impl_->closed) {
    try {
      impl_->close();
    } catch (const Error&) {  // Not closed explicitly: what could be written has been.
    }
  }
}

void BagWriter::add_connection(const BagConnection& c) { impl_->connections[c.id] = c; }

void BagWriter::write(uint32_t connection, double t_record, const std::vector<uint8_t>& data) {
  impl_->write(connection, t_record, data.data(), data.size());
}

void BagWriter::close() {
  if (!impl_->closed) impl_->close();
}

void write_bag(const std::string& path, const Bag& bag, const BagWriteOptions& opt) {
  for (const BagMessage& m : bag.messages) {
    if (!bag.connections.count(m.connection)) {
      throw Error(fmt::format("{}: a message names connection {}, which the bag does not have", path, m.connection));
    }
  }
  BagWriter w(path, opt);
  for (const auto& [id, c] : bag.connections) w.add_connection(c);
  for (const BagMessage& m : bag.messages) w.write(m.connection, m.t_record, m.data);
  w.close();
}

}  // namespace fusionmap
