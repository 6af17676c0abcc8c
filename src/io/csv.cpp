#include "io/csv.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <filesystem>

#include "core/error.hpp"

namespace fusionmap {

void split_fields(std::string_view line, char delim, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t start = 0;
  while (true) {
    const std::size_t end = line.find(delim, start);
    std::string_view f = line.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start);
    while (!f.empty() && (f.front() == ' ' || f.front() == '\t')) f.remove_prefix(1);
    while (!f.empty() && (f.back() == ' ' || f.back() == '\t' || f.back() == '\r')) f.remove_suffix(1);
    out.push_back(f);
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
}

bool parse_double(std::string_view s, double& out) {
  if (s.empty()) return false;
  if (s.front() == '+') s.remove_prefix(1);
  const auto res = std::from_chars(s.data(), s.data() + s.size(), out);
  return res.ec == std::errc() && res.ptr == s.data() + s.size() && std::isfinite(out);
}

std::vector<std::string_view> CsvReader::read_header() {
  if (!std::filesystem::exists(path_)) throw Error(fmt::format("{}: file not found", path_));
  if (!in_) throw Error(fmt::format("{}: cannot open for reading", path_));
  std::vector<std::string_view> header;
  while (std::getline(in_, buf_)) {
    ++line_;
    if (buf_.empty() || buf_[0] == '#' || buf_ == "\r") continue;
    split_fields(buf_, ',', header);
    break;
  }
  if (header.empty()) throw ParseError(path_, line_, "", "empty file: expected a header line");
  return header;
}

CsvReader::CsvReader(const std::string& path, std::vector<std::string> columns)
    : path_(path), columns_(std::move(columns)), in_(path) {
  const std::vector<std::string_view> header = read_header();
  if (header.size() != columns_.size()) {
    throw ParseError(path, line_, "", fmt::format("header has {} columns, expected {}: {}", header.size(),
                                                  columns_.size(), fmt::join(columns_, ",")));
  }
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] != columns_[i]) {
      throw ParseError(path, line_, columns_[i], fmt::format("header column {} is '{}'", i + 1, header[i]));
    }
  }
}

CsvReader::CsvReader(const std::string& path, const CsvLayouts& alternatives)
    : path_(path), in_(path) {
  const auto& layouts = alternatives.layouts;
  const std::vector<std::string_view> header = read_header();
  std::string expected;
  for (std::size_t k = 0; k < layouts.size(); ++k) {
    const auto& cols = layouts[k];
    bool same = cols.size() == header.size();
    for (std::size_t i = 0; same && i < cols.size(); ++i) same = header[i] == cols[i];
    if (same) {
      columns_ = cols;
      layout_ = k;
      return;
    }
    expected += fmt::format("{}{}", k == 0 ? "" : " or ", fmt::join(cols, ","));
  }
  throw ParseError(path, line_, "", fmt::format("the header is none of the layouts this file may have: {}", expected));
}

bool CsvReader::next() {
  while (std::getline(in_, buf_)) {
    ++line_;
    if (buf_.empty() || buf_[0] == '#' || buf_ == "\r") continue;
    split_fields(buf_, ',', fields_);
    if (fields_.size() != columns_.size()) {
      throw ParseError(path_, line_, "",
                       fmt::format("row has {} fields, expected {}", fields_.size(), columns_.size()));
    }
    return true;
  }
  return false;
}

ParseError CsvReader::error(std::size_t col, const std::string& why) const {
  return ParseError(path_, line_, col < columns_.size() ? columns_[col] : "", why);
}

double CsvReader::number(std::size_t col) const {
  double v = 0;
  if (!parse_double(fields_[col], v)) {
    throw error(col, fmt::format("'{}' is not a finite number", fields_[col]));
  }
  return v;
}

int64_t CsvReader::integer(std::size_t col) const {
  const std::string_view s = fields_[col];
  int64_t v = 0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || res.ec != std::errc() || res.ptr != s.data() + s.size()) {
    throw error(col, fmt::format("'{}' is not an integer", s));
  }
  return v;
}

std::string_view CsvReader::text(std::size_t col) const { return fields_[col]; }

void write_text_file(const std::string& path, std::string_view content) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(fmt::format("{}: cannot open for writing", tmp));
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    if (!out) throw Error(fmt::format("{}: write failed", tmp));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw Error(fmt::format("{}: cannot rename into place: {}", path, ec.message()));
}

void check_time_order(double t, double previous, bool strict, const CsvReader& r, std::size_t col) {
  if (t < previous || (strict && t == previous)) {
    throw r.error(col, fmt::format("timestamp {:.9f} is {} the previous one ({:.9f}); files must be sorted by time",
                                   t, t == previous ? "equal to" : "before", previous));
  }
}

}  // namespace fusionmap
