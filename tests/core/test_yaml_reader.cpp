#include <gtest/gtest.h>

#include "core/yaml_reader.hpp"
#include "test_util.hpp"

namespace fusionmap {

using test::error_of;

TEST(YamlReader, ReadsTypedValuesAndDefaults) {
  YamlReader r = YamlReader::from_string("a: 1.5\nb: 3\nc: true\nd: hello\nv: [1, 2, 3]\n", "t.yaml");
  double a = 0, missing = 7;
  int b = 0;
  bool c = false;
  std::string d;
  Eigen::Vector3d v;
  r.read("a", a);
  r.read("b", b);
  r.read("c", c);
  r.read("d", d);
  r.read("v", v);
  r.read("missing", missing);
  r.finish();
  EXPECT_DOUBLE_EQ(a, 1.5);
  EXPECT_EQ(b, 3);
  EXPECT_TRUE(c);
  EXPECT_EQ(d, "hello");
  EXPECT_EQ(v, Eigen::Vector3d(1, 2, 3));
  EXPECT_DOUBLE_EQ(missing, 7);
}

TEST(YamlReader, UnknownKeyIsNamed) {
  YamlReader r = YamlReader::from_string("good: 1\nsection:\n  typo_key: 2\n", "cfg.yaml");
  int good = 0;
  r.read("good", good);
  YamlReader s = r.child("section");
  const std::string msg = error_of<ConfigError>([&] { s.finish(); });
  EXPECT_NE(msg.find("cfg.yaml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("section.typo_key"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown key"), std::string::npos) << msg;
}

// Found by fuzz_yaml: a complex key ("? " with a list or map) made finish() throw yaml-cpp's own
// conversion exception, which no caller expects.
TEST(YamlReader, AKeyThatIsNotANameIsAConfigError) {
  YamlReader r = YamlReader::from_string("ips:\n  hedge_address: 5\n? [a, b]\n: 3\n", "cfg.yaml");
  YamlReader ips = r.child("ips");
  int a = 0;
  ips.read("hedge_address", a);
  ips.finish();
  const std::string msg = error_of<ConfigError>([&] { r.finish(); });
  EXPECT_NE(msg.find("a key must be a plain name"), std::string::npos) << msg;
  EXPECT_THROW(r.keys(), ConfigError);
}

TEST(YamlReader, MalformedValueIsNamed) {
  YamlReader r = YamlReader::from_string("rate: fast\nvec: [1, 2]\n", "cfg.yaml");
  double rate = 0;
  Eigen::Vector3d vec;
  EXPECT_NE(error_of<ConfigError>([&] { r.read("rate", rate); }).find("'rate': must be a number, got 'fast'"),
            std::string::npos);
  EXPECT_NE(error_of<ConfigError>([&] { r.read("vec", vec); }).find("must have 3 numbers"), std::string::npos);
}

TEST(YamlReader, NonFiniteNumberRejected) {
  YamlReader r = YamlReader::from_string("x: .nan\n", "cfg.yaml");
  double x = 0;
  EXPECT_NE(error_of<ConfigError>([&] { r.read("x", x); }).find("finite"), std::string::npos);
}

TEST(YamlReader, RequiredKeyMissing) {
  YamlReader r = YamlReader::from_string("a: 1\n", "cfg.yaml");
  double b = 0;
  EXPECT_NE(error_of<ConfigError>([&] { r.require("b", b); }).find("'b': is required"), std::string::npos);
}

TEST(YamlReader, SyntaxErrorNamesFileAndLine) {
  const std::string msg = error_of<ParseError>([] { YamlReader::from_string("a: [1, 2\nb: 3\n", "bad.yaml"); });
  EXPECT_NE(msg.find("bad.yaml:"), std::string::npos) << msg;
}

TEST(YamlReader, MissingFileNamed) {
  const std::string msg = error_of<Error>([] { YamlReader::from_file("/nonexistent/x.yaml"); });
  EXPECT_NE(msg.find("/nonexistent/x.yaml: file not found"), std::string::npos) << msg;
}

}  // namespace fusionmap
