#pragma once
// CSV reading and writing for the dataset files: a header line naming the columns (with units),
// then one row per sample. Lines starting with '#' and blank lines are skipped. Every parse
// failure is a ParseError naming the file, the line and the column.
#include <cstdint>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace fusionmap {

/// The layouts (column lists) a file may have.
struct CsvLayouts {
  std::vector<std::vector<std::string>> layouts;
};

class CsvReader {
 public:
  /// Opens `path` and checks that its header is exactly `columns`. A missing file, an empty file
  /// or a different header is an error that names the file.
  CsvReader(const std::string& path, std::vector<std::string> columns);
  /// The same, for a file that may have any of several layouts: the header must be exactly one
  /// of them (layout() tells which), else the error lists them all.
  CsvReader(const std::string& path, const CsvLayouts& layouts);
  std::size_t layout() const { return layout_; }

  /// Moves to the next data row; false at the end of the file. A row with the wrong number of
  /// fields is an error naming its line.
  bool next();

  double number(std::size_t col) const;      ///< A finite floating-point field.
  int64_t integer(std::size_t col) const;    ///< A whole-number field.
  std::string_view text(std::size_t col) const;
  int line() const { return line_; }
  const std::string& path() const { return path_; }
  /// A ParseError at the current line and the given column.
  [[nodiscard]] class ParseError error(std::size_t col, const std::string& why) const;

 private:
  /// Opens the file's first non-comment line as the header (views into buf_); errors name the file.
  std::vector<std::string_view> read_header();
  std::string path_;
  std::vector<std::string> columns_;
  std::size_t layout_ = 0;
  std::ifstream in_;
  std::string buf_;
  std::vector<std::string_view> fields_;
  int line_ = 0;
};

/// Splits a line on a delimiter, without copying.
void split_fields(std::string_view line, char delim, std::vector<std::string_view>& out);

/// Parses a finite double; false when the text is not a complete finite number.
bool parse_double(std::string_view s, double& out);

/// Writes a text file atomically: the content goes to "path.tmp", then is renamed over `path`,
/// so an interrupted run never leaves a half-written file in place of a good one.
void write_text_file(const std::string& path, std::string_view content);

/// Checks that timestamps increase. `strict` also rejects equal stamps. Throws a ParseError
/// naming the file and line when they do not.
void check_time_order(double t, double previous, bool strict, const CsvReader& r, std::size_t col);

}  // namespace fusionmap
