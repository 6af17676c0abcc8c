#include "mapping/ply.hpp"

#include <fmt/format.h>

#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"

namespace fusionmap::mapping {

namespace {
constexpr std::size_t kRecord = 3 * sizeof(float) + 3;

std::string header(std::size_t n) {
  return fmt::format(
      "ply\nformat binary_little_endian 1.0\ncomment fusionmap map: base_link poses in map, metres\n"
      "element vertex {}\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n",
      n);
}
}  // namespace

void write_ply(const std::string& path, const Cloud& cloud) {
  static_assert(std::endian::native == std::endian::little, "PLY writer assumes a little-endian host");
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw Error(fmt::format("{}: cannot open for writing", tmp));
    out << header(cloud.size());
    std::vector<char> buf(cloud.size() * kRecord);
    char* w = buf.data();
    for (const ColouredPoint& q : cloud) {
      std::memcpy(w, q.p.data(), 3 * sizeof(float));
      w[12] = static_cast<char>(q.r);
      w[13] = static_cast<char>(q.g);
      w[14] = static_cast<char>(q.b);
      w += kRecord;
    }
    out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
    if (!out) throw Error(fmt::format("{}: write failed (disk full?)", tmp));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw Error(fmt::format("{}: cannot rename {} over it: {}", path, tmp, ec.message()));
}

Cloud read_ply(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(fmt::format("{}: cannot open", path));
  std::string line;
  std::size_t n = 0;
  bool binary = false;
  while (std::getline(in, line) && line != "end_header") {
    std::istringstream s(line);
    std::string word;
    s >> word;
    if (word == "format") binary = line.find("binary_little_endian") != std::string::npos;
    if (word == "element") {
      std::string what;
      s >> what >> n;
    }
  }
  if (line != "end_header" || !binary) throw Error(fmt::format("{}: not a binary little-endian PLY", path));
  std::vector<char> buf(n * kRecord);
  in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
  if (static_cast<std::size_t>(in.gcount()) != buf.size()) {
    throw Error(fmt::format("{}: truncated: {} vertices announced, {} bytes of data", path, n, in.gcount()));
  }
  Cloud out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const char* r = buf.data() + i * kRecord;
    std::memcpy(out[i].p.data(), r, 3 * sizeof(float));
    out[i].r = static_cast<uint8_t>(r[12]);
    out[i].g = static_cast<uint8_t>(r[13]);
    out[i].b = static_cast<uint8_t>(r[14]);
  }
  return out;
}

}  // namespace fusionmap::mapping
