#include "mrvs/common/yaml_reader.h"

#include <gtest/gtest.h>

#include "mrvs/common/error.h"

namespace mrvs {
namespace {

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const UserError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(YamlReader, ReadsTypedValuesAndRejectsUnknownKeys) {
  YamlSource src("f.yaml");
  const YAML::Node root = LoadYamlString("a: 1.5\nb: 3\nc: true\nd: [1, 2]\ne: hello\n", "f.yaml");
  YamlMap m(root, &src, "");
  double a = 0;
  int b = 0;
  bool c = false;
  std::array<double, 2> d{};
  std::string e;
  m.Required("a", &a);
  m.Required("b", &b);
  m.Required("c", &c);
  m.Required("d", &d);
  EXPECT_EQ(a, 1.5);
  EXPECT_EQ(b, 3);
  EXPECT_TRUE(c);
  EXPECT_EQ(d[1], 2.0);
  EXPECT_EQ(ErrorOf([&] { m.Finish(); }), "f.yaml: e is not a known key (known: a, b, c, d)");
  m.Required("e", &e);
  EXPECT_EQ(e, "hello");
  m.Finish();
}

TEST(YamlReader, WrongTypesMissingKeysAndRules) {
  YamlSource src("f.yaml");
  const YAML::Node root = LoadYamlString("s: {x: abc, y: [1, 2, 3], z: 2.5, w: -1}\n", "f.yaml");
  YamlMap m(root, &src, "");
  YamlMap s = m.Section("s", true);
  double x = 0;
  std::array<double, 2> y{};
  int z = 0;
  double w = 0;
  EXPECT_EQ(ErrorOf([&] { s.Required("x", &x); }), "f.yaml: s.x = abc must be a number");
  EXPECT_EQ(ErrorOf([&] { s.Required("y", &y); }), "f.yaml: s.y = [1, 2, 3] must be a list of 2 numbers");
  EXPECT_EQ(ErrorOf([&] { s.Required("z", &z); }), "f.yaml: s.z = 2.5 must be an integer");
  EXPECT_EQ(ErrorOf([&] { s.Required("missing", &x); }), "f.yaml: s.missing is required (missing)");
  s.Required("w", &w);
  EXPECT_EQ(ErrorOf([&] { s.CheckPositive("w", w); }), "f.yaml: s.w = -1 must be positive");
  EXPECT_EQ(ErrorOf([&] { m.Section("t", true); }), "f.yaml: t is required (missing section)");
}

TEST(YamlReader, SyntaxErrorNamesLineAndColumn) {
  EXPECT_EQ(ErrorOf([] { LoadYamlString("a: 1\nb: [1, 2\n", "f.yaml"); }).substr(0, 35),
            "f.yaml:3:1: YAML syntax error: end ");
}

TEST(YamlReader, OverridesCreateAndReplaceValues) {
  YAML::Node root = LoadYamlString("a: {b: 1}\n", "f.yaml");
  ApplyOverride(root, "a.b=2.5");
  ApplyOverride(root, "a.c=[1, 3]");
  ApplyOverride(root, "d.e=opencv");
  EXPECT_EQ(root["a"]["b"].as<double>(), 2.5);
  EXPECT_EQ(root["a"]["c"][1].as<int>(), 3);
  EXPECT_EQ(root["d"]["e"].as<std::string>(), "opencv");
  EXPECT_EQ(ErrorOf([&] { ApplyOverride(root, "a.b"); }), "--set a.b: expected key.path=value");
  EXPECT_EQ(ErrorOf([&] { ApplyOverride(root, "a..b=1"); }), "--set a..b=1: empty key in 'a..b'");
  EXPECT_EQ(ErrorOf([&] { ApplyOverride(root, "a.b.c=1"); }), "--set a.b.c=1: 'b' is not a section");
}

}  // namespace
}  // namespace mrvs
