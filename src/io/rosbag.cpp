#include "io/rosbag.hpp"

#include <bzlib.h>
#include <fmt/format.h>
#include <lz4frame.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"

namespace fusionmap {

namespace {

constexpr uint8_t kOpMessageData = 0x02;
constexpr uint8_t kOpChunk = 0x05;
constexpr uint8_t kOpConnection = 0x07;

/// A bounds-checked little-endian cursor over a byte range.
class Cursor {
 public:
  Cursor(const uint8_t* data, std::size_t size, const std::string& file, std::size_t base)
      : p_(data), size_(size), file_(file), base_(base) {}
  bool done() const { return pos_ >= size_; }
  std::size_t left() const { return size_ - pos_; }
  /// Whether a whole record (header length, header, data length, data) starts here.
  bool whole_record_left() const {
    if (left() < 4) return false;
    uint32_t h;
    std::memcpy(&h, p_ + pos_, 4);
    if (left() - 4 < static_cast<std::size_t>(h) + 4) return false;
    uint32_t d;
    std::memcpy(&d, p_ + pos_ + 4 + h, 4);
    return left() - 8 - h >= d;
  }
  std::size_t offset() const { return base_ + pos_; }
  uint32_t u32() {
    need(4);
    uint32_t v;
    std::memcpy(&v, p_ + pos_, 4);
    pos_ += 4;
    return v;
  }
  const uint8_t* take(std::size_t n) {
    need(n);
    const uint8_t* r = p_ + pos_;
    pos_ += n;
    return r;
  }
  [[noreturn]] void fail(const std::string& why) const {
    throw Error(fmt::format("{}: byte {}: {}", file_, offset(), why));
  }

 private:
  void need(std::size_t n) const {
    if (pos_ + n > size_) fail(fmt::format("truncated record (needs {} more bytes, {} left)", n, size_ - pos_));
  }
  const uint8_t* p_;
  std::size_t size_;
  std::size_t pos_ = 0;
  const std::string& file_;
  std::size_t base_;
};

using Fields = std::map<std::string, std::string>;

/// Parses "len name=value" header fields.
Fields parse_fields(const uint8_t* data, std::size_t size, Cursor& where) {
  Fields f;
  std::size_t pos = 0;
  while (pos < size) {
    if (pos + 4 > size) where.fail("corrupt record header (field length)");
    uint32_t len;
    std::memcpy(&len, data + pos, 4);
    pos += 4;
    if (pos + len > size) where.fail("corrupt record header (field overruns the header)");
    const std::string field(reinterpret_cast<const char*>(data + pos), len);
    pos += len;
    const std::size_t eq = field.find('=');
    if (eq == std::string::npos) where.fail("corrupt record header (field without '=')");
    f[field.substr(0, eq)] = field.substr(eq + 1);
  }
  return f;
}

uint32_t field_u32(const Fields& f, const char* name, Cursor& where) {
  const auto it = f.find(name);
  if (it == f.end() || it->second.size() != 4) where.fail(fmt::format("record lacks a 4-byte '{}' field", name));
  uint32_t v;
  std::memcpy(&v, it->second.data(), 4);
  return v;
}

double field_time(const Fields& f, Cursor& where) {
  const auto it = f.find("time");
  if (it == f.end() || it->second.size() != 8) where.fail("message record lacks an 8-byte 'time' field");
  uint32_t sec, nsec;
  std::memcpy(&sec, it->second.data(), 4);
  std::memcpy(&nsec, it->second.data() + 4, 4);
  return static_cast<double>(sec) + 1e-9 * static_cast<double>(nsec);
}

void read_records(const uint8_t* data, std::size_t size, std::size_t base, const std::string& file, Bag& bag,
                  bool top_level = false);

/// An LZ4 frame (what rosbag's roslz4 writes) of a chunk whose records take raw_size bytes.
std::vector<uint8_t> lz4_decompress(const uint8_t* data, std::size_t size, uint32_t raw_size, Cursor& where) {
  LZ4F_dctx* ctx = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) where.fail("cannot start the lz4 decoder");
  std::vector<uint8_t> out(raw_size);
  std::size_t in_pos = 0, out_pos = 0, hint = 1;
  while (hint != 0 && in_pos < size) {
    std::size_t in_n = size - in_pos, out_n = out.size() - out_pos;
    hint = LZ4F_decompress(ctx, out.data() + out_pos, &out_n, data + in_pos, &in_n, nullptr);
    if (LZ4F_isError(hint)) {
      const std::string why = LZ4F_getErrorName(hint);
      LZ4F_freeDecompressionContext(ctx);
      where.fail("corrupt lz4 chunk (" + why + ")");
    }
    in_pos += in_n;
    out_pos += out_n;
    if (in_n == 0 && out_n == 0) break;
  }
  LZ4F_freeDecompressionContext(ctx);
  if (hint != 0 || out_pos != raw_size) {
    where.fail(fmt::format("corrupt lz4 chunk (gave {} of its {} bytes)", out_pos, raw_size));
  }
  return out;
}

void read_chunk(const Fields& h, const uint8_t* data, std::size_t size, Cursor& where, const std::string& file,
                Bag& bag) {
  const auto comp = h.find("compression");
  if (comp == h.end()) where.fail("chunk record lacks 'compression'");
  const uint32_t raw_size = field_u32(h, "size", where);
  ++bag.chunks;
  if (comp->second == "none") {
    read_records(data, size, where.offset() - size, file, bag);
    return;
  }
  if (comp->second == "lz4") {
    std::vector<uint8_t> out = lz4_decompress(data, size, raw_size, where);
    read_records(out.data(), out.size(), 0, file + " (chunk at byte " + std::to_string(where.offset()) + ")", bag);
    return;
  }
  if (comp->second != "bz2") where.fail(fmt::format("chunk compression '{}' is not supported (none, bz2, lz4)", comp->second));
  std::vector<uint8_t> out(raw_size);
  unsigned int out_len = raw_size;
  const int rc = BZ2_bzBuffToBuffDecompress(reinterpret_cast<char*>(out.data()), &out_len,
                                            const_cast<char*>(reinterpret_cast<const char*>(data)),
                                            static_cast<unsigned int>(size), 0, 0);
  if (rc != BZ_OK || out_len != raw_size) where.fail(fmt::format("corrupt bz2 chunk (bzip2 error {})", rc));
  read_records(out.data(), out.size(), 0, file + " (chunk at byte " + std::to_string(where.offset()) + ")", bag);
}

void read_records(const uint8_t* data, std::size_t size, std::size_t base, const std::string& file, Bag& bag,
                  bool top_level) {
  Cursor c(data, size, file, base);
  while (!c.done()) {
    // A file cut short ends inside its last record: keep everything before it, count the rest.
    if (top_level && !c.whole_record_left()) {
      bag.truncated_bytes = static_cast<long>(c.left());
      return;
    }
    const uint32_t header_len = c.u32();
    const uint8_t* header = c.take(header_len);
    const Fields h = parse_fields(header, header_len, c);
    const uint32_t data_len = c.u32();
    const uint8_t* body = c.take(data_len);
    const auto op = h.find("op");
    if (op == h.end() || op->second.size() != 1) c.fail("record without a one-byte 'op' field");
    switch (static_cast<uint8_t>(op->second[0])) {
      case kOpChunk: read_chunk(h, body, data_len, c, file, bag); break;
      case kOpConnection: {
        BagConnection conn;
        conn.id = field_u32(h, "conn", c);
        const auto topic = h.find("topic");
        conn.topic = topic != h.end() ? topic->second : "";
        const Fields d = parse_fields(body, data_len, c);
        if (auto t = d.find("type"); t != d.end()) conn.type = t->second;
        if (auto m = d.find("md5sum"); m != d.end()) conn.md5sum = m->second;
        if (auto m = d.find("message_definition"); m != d.end()) conn.definition = m->second;
        bag.connections[conn.id] = conn;
        break;
      }
      case kOpMessageData: {
        BagMessage m;
        m.connection = field_u32(h, "conn", c);
        m.t_record = field_time(h, c);
        m.data.assign(body, body + data_len);
        bag.messages.push_back(std::move(m));
        break;
      }
      default: break;  // Bag header, index data, chunk info: not needed to read messages.
    }
  }
}

}  // namespace

std::vector<const BagMessage*> Bag::on_topic(const std::string& topic) const {
  std::vector<const BagMessage*> out;
  for (const BagMessage& m : messages) {
    const auto it = connections.find(m.connection);
    if (it != connections.end() && it->second.topic == topic) out.push_back(&m);
  }
  return out;
}

Bag read_bag(const std::string& path) {
  if (!std::filesystem::exists(path)) throw Error(fmt::format("{}: file not found", path));
  std::ifstream in(path, std::ios::binary);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
  return parse_bag(bytes, path);
}

Bag parse_bag(const std::vector<uint8_t>& bytes, const std::string& path) {
  static const std::string kMagic = "#ROSBAG V2.0\n";
  if (bytes.size() < kMagic.size() || std::memcmp(bytes.data(), kMagic.data(), kMagic.size()) != 0) {
    throw Error(fmt::format("{}: not a ROS bag 2.0 file (missing '#ROSBAG V2.0' line)", path));
  }
  Bag bag;
  read_records(bytes.data() + kMagic.size(), bytes.size() - kMagic.size(), kMagic.size(), path, bag, true);
  for (const BagMessage& m : bag.messages) {
    if (!bag.connections.count(m.connection)) {
      throw Error(fmt::format("{}: a message refers to connection {}, which the bag never defines", path, m.connection));
    }
  }
  return bag;
}

}  // namespace fusionmap
