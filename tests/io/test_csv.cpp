#include <gtest/gtest.h>

#include "core/error.hpp"
#include "io/csv.hpp"
#include "test_util.hpp"

namespace fusionmap {

using test::error_of;
using test::TempDir;
using test::write_file;

TEST(Csv, ReadsRowsSkippingCommentsAndBlanks) {
  TempDir d;
  write_file(d.file("a.csv"), "# comment\nt_s,v\n0.5,1\n\n# mid comment\n1.5,-2\n");
  CsvReader r(d.file("a.csv"), {"t_s", "v"});
  ASSERT_TRUE(r.next());
  EXPECT_DOUBLE_EQ(r.number(0), 0.5);
  EXPECT_EQ(r.integer(1), 1);
  ASSERT_TRUE(r.next());
  EXPECT_EQ(r.line(), 6);
  EXPECT_EQ(r.integer(1), -2);
  EXPECT_FALSE(r.next());
}

TEST(Csv, WrongHeaderNamesColumn) {
  TempDir d;
  write_file(d.file("a.csv"), "t_s,w\n");
  const std::string msg = error_of<ParseError>([&] { CsvReader(d.file("a.csv"), {"t_s", "v"}); });
  EXPECT_NE(msg.find("a.csv:1: field 'v': header column 2 is 'w'"), std::string::npos) << msg;
}

TEST(Csv, WrongFieldCountNamesLine) {
  TempDir d;
  write_file(d.file("a.csv"), "t_s,v\n1,2\n3\n");
  CsvReader r(d.file("a.csv"), {"t_s", "v"});
  ASSERT_TRUE(r.next());
  const std::string msg = error_of<ParseError>([&] { r.next(); });
  EXPECT_NE(msg.find("a.csv:3: row has 1 fields, expected 2"), std::string::npos) << msg;
}

TEST(Csv, NonNumberAndNanNameField) {
  TempDir d;
  write_file(d.file("a.csv"), "t_s,v\n1,abc\nnan,2\n1,inf\n");
  CsvReader r(d.file("a.csv"), {"t_s", "v"});
  ASSERT_TRUE(r.next());
  EXPECT_NE(error_of<ParseError>([&] { r.number(1); }).find("a.csv:2: field 'v': 'abc' is not a finite number"),
            std::string::npos);
  ASSERT_TRUE(r.next());
  EXPECT_NE(error_of<ParseError>([&] { r.number(0); }).find("field 't_s'"), std::string::npos);
  ASSERT_TRUE(r.next());
  EXPECT_NE(error_of<ParseError>([&] { r.number(1); }).find("'inf' is not a finite number"), std::string::npos);
}

TEST(Csv, MissingAndEmptyFiles) {
  TempDir d;
  EXPECT_NE(error_of<Error>([&] { CsvReader(d.file("none.csv"), {"a"}); }).find("none.csv: file not found"),
            std::string::npos);
  write_file(d.file("empty.csv"), "");
  EXPECT_NE(error_of<ParseError>([&] { CsvReader(d.file("empty.csv"), {"a"}); }).find("empty file"),
            std::string::npos);
}

TEST(Csv, AtomicWriteReplacesFile) {
  TempDir d;
  write_text_file(d.file("x.txt"), "one");
  write_text_file(d.file("x.txt"), "two");
  EXPECT_EQ(test::read_file(d.file("x.txt")), "two");
  EXPECT_FALSE(std::filesystem::exists(d.file("x.txt.tmp")));
}

}  // namespace fusionmap
