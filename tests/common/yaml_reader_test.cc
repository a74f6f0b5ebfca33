#include "mrvs/common/yaml_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "mrvs/common/error.h"
#include "mrvs/test/test_util.h"

namespace mrvs {
namespace {

std::string ErrorOf(const std::function<void()>& f) { return test::ErrorOf(f, "(no error)"); }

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
  EXPECT_EQ(ErrorOf([&] { s.Fail("w", "must be positive"); }), "f.yaml: s.w = -1 must be positive");
  EXPECT_EQ(ErrorOf([&] { m.Section("t", true); }), "f.yaml: t is required (missing section)");
}

TEST(YamlReader, AStructsBrokenRuleIsReportedAtItsKey) {
  // The value as written when the key was read, the struct's text of it when it was left out.
  YamlSource src("f.yaml");
  const YAML::Node root = LoadYamlString("s: {x: 1e-3, z: ~}\n", "f.yaml");
  YamlMap m(root, &src, "");
  YamlMap s = m.Section("s", true);
  double x = 0, y = 2, z = 3;
  s.Required("x", &x);
  s.Optional("y", &y);
  s.Optional("z", &z);
  EXPECT_EQ(ErrorOf([&] {
              s.Fail(ParamError{"x", "0.001", "must be at least 1"});
            }),
            "f.yaml: s.x = 1e-3 must be at least 1");
  EXPECT_EQ(ErrorOf([&] {
              s.Fail(ParamError{"y", "2", "must be below x = 0.001"});
            }),
            "f.yaml: s.y = 2 must be below x = 0.001");
  EXPECT_EQ(ErrorOf([&] { s.Fail(ParamError{"z", "3", "must be 0"}); }), "f.yaml: s.z = 3 must be 0");
}

TEST(YamlReader, SyntaxErrorNamesLineAndColumn) {
  EXPECT_EQ(ErrorOf([] { LoadYamlString("a: 1\nb: [1, 2\n", "f.yaml"); }).substr(0, 35),
            "f.yaml:3:1: YAML syntax error: end ");
}

TEST(YamlReader, OverridesCreateAndReplaceValues) {
  YAML::Node root = LoadYamlString("a: {b: 1}\n", "f.yaml");
  ApplyOverride(root, "a.b=2.5", "f.yaml");
  ApplyOverride(root, "a.c=[1, 3]", "f.yaml");
  ApplyOverride(root, "d.e=opencv", "f.yaml");
  EXPECT_EQ(root["a"]["b"].as<double>(), 2.5);
  EXPECT_EQ(root["a"]["c"][1].as<int>(), 3);
  EXPECT_EQ(root["d"]["e"].as<std::string>(), "opencv");
  EXPECT_EQ(ErrorOf([&] { ApplyOverride(root, "a.b", "f.yaml"); }), "--set a.b: expected key.path=value");
  EXPECT_EQ(ErrorOf([&] { ApplyOverride(root, "=1", "f.yaml"); }), "--set =1: expected key.path=value");
  // An empty value (an unset shell variable) is refused; removing a key is written "~".
  EXPECT_EQ(ErrorOf([&] { ApplyOverride(root, "a.b=", "f.yaml"); }),
            "--set a.b=: no value after '=' (to remove the key, write a.b=~)");
  EXPECT_EQ(ErrorOf([&] { ApplyOverride(root, "a.b=  ", "f.yaml"); }),
            "--set a.b=  : no value after '=' (to remove the key, write a.b=~)");
}

TEST(YamlReader, MalformedOverridePathsAreRefused) {
  YAML::Node root = LoadYamlString("a: {b: 1, l: [1, 2]}\n", "f.yaml");
  auto error = [&](const std::string& assignment) {
    return ErrorOf([&] { ApplyOverride(root, assignment, "f.yaml"); });
  };
  // Every segment of the path is a key: no empty one, so no leading, trailing or doubled dot.
  EXPECT_EQ(error("a..b=1"), "--set a..b=1: empty key in 'a..b'");
  EXPECT_EQ(error("plant.kp.=900"), "--set plant.kp.=900: the key path 'plant.kp.' ends with a dot");
  EXPECT_EQ(error(".plant.kp=900"), "--set .plant.kp=900: the key path '.plant.kp' starts with a dot");
  EXPECT_EQ(error(".=1"), "--set .=1: the key path '.' starts with a dot");
  // The path runs through maps only; the message names the file, the key, its value and the rule.
  EXPECT_EQ(error("a.b.c=1"), "f.yaml: --set a.b.c=1: a.b = 1 must be a map of keys to set a.b.c");
  EXPECT_EQ(error("a.l.x.y=1"), "f.yaml: --set a.l.x.y=1: a.l = [1, 2] must be a map of keys to set a.l.x.y");
  YAML::Node list = LoadYamlString("- 1\n- 2\n", "f.yaml");
  EXPECT_EQ(ErrorOf([&] { ApplyOverride(list, "a.b=1", "f.yaml"); }),
            "f.yaml: --set a.b=1: the scenario must be a map of keys, not [1, 2]");
  EXPECT_EQ(ErrorOf([&] { ApplyOverride(list, "a=1", "f.yaml"); }),
            "f.yaml: --set a=1: the scenario must be a map of keys, not [1, 2]");
  YAML::Node scalar = LoadYamlString("hello\n", "f.yaml");
  EXPECT_EQ(ErrorOf([&] { ApplyOverride(scalar, "a.b=1", "f.yaml"); }),
            "f.yaml: --set a.b=1: the scenario must be a map of keys, not hello");
  // The value's keys follow the file's rules.
  EXPECT_EQ(error("a={k: 1, k: 2}"), "--set a={k: 1, k: 2}: duplicate key a.k in the value");
  EXPECT_EQ(error("a={[x]: 1}"), "--set a={[x]: 1}: key [x] in a must be a scalar in the value");
  // None of the refused overrides changed the tree.
  EXPECT_EQ(NodeText(root), "{a: {b: 1, l: [1, 2]}}");
}

TEST(YamlReader, DuplicateKeysNameBothPlaces) {
  EXPECT_EQ(ErrorOf([] { LoadYamlString("plant:\n  kp: 900\n  kp: -5\n", "f.yaml"); }),
            "f.yaml:3:3: duplicate key plant.kp (first given at line 2, column 3)");
  EXPECT_EQ(ErrorOf([] { LoadYamlString("plant: {kp: 1}\ntiming: {}\nplant: {kd: 2}\n", "f.yaml"); }),
            "f.yaml:3:1: duplicate key plant (first given at line 1, column 1)");
  EXPECT_EQ(ErrorOf([] { LoadYamlString("t:\n  terms:\n    - {k: 1}\n    - {k: 1, k: 2}\n", "f.yaml"); }),
            "f.yaml:4:14: duplicate key t.terms[1].k (first given at line 4, column 8)");
  // Equal values are still two entries: refused as well.
  EXPECT_EQ(ErrorOf([] { LoadYamlString("a: 1\na: 1\n", "f.yaml"); }),
            "f.yaml:2:1: duplicate key a (first given at line 1, column 1)");
}

TEST(YamlReader, KeysMustBeScalars) {
  EXPECT_EQ(ErrorOf([] { LoadYamlString("? [a, b]\n: 1\n", "f.yaml"); }),
            "f.yaml:1:3: key [a, b] at the top level must be a scalar");
  EXPECT_EQ(ErrorOf([] { LoadYamlString("plant:\n  ? {x: 1}\n  : 2\n", "f.yaml"); }),
            "f.yaml:2:5: key {x: 1} in plant must be a scalar");
  EXPECT_EQ(ErrorOf([] { LoadYamlString("~: 1\n", "f.yaml"); }),
            "f.yaml:1:1: key null at the top level must be a scalar");
  // A tree built in code gets the same rule from YamlMap, without a position.
  YAML::Node root(YAML::NodeType::Map);
  YAML::Node key;
  key.push_back("a");
  root[key] = 1;
  YamlSource src("f.yaml");
  EXPECT_EQ(ErrorOf([&] { YamlMap m(root, &src, ""); }), "f.yaml: key [a] at the top level must be a scalar");
}

TEST(YamlReader, NestedAliasesAreWalkedOnce) {
  // a40 expands to 2^40 leaves; the key check visits each node once, so this returns at once.
  std::string text = "a0: &a0 {x: 1}\n";
  for (int i = 1; i <= 40; ++i)
    text += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [*a" + std::to_string(i - 1) + ", *a" +
            std::to_string(i - 1) + "]\n";
  EXPECT_EQ(ErrorOf([&] { LoadYamlString(text, "f.yaml"); }), "(no error)");
  EXPECT_EQ(ErrorOf([&] { LoadYamlString("a: &m {k: 1, k: 2}\nb: *m\n", "f.yaml"); }),
            "f.yaml:1:14: duplicate key a.k (first given at line 1, column 8)");
}

TEST(YamlReader, DeepNestingIsASyntaxError) {
  const std::string e = ErrorOf([] { LoadYamlString(std::string(100000, '['), "f.yaml"); });
  EXPECT_EQ(e.rfind("f.yaml:1:", 0), 0u) << e;
  EXPECT_THAT(e, ::testing::HasSubstr(": YAML syntax error: nested too deeply"));
}

TEST(YamlReader, ValuesInMessagesAreOneShortLine) {
  // Block lists and maps are written in flow style; long ones are cut.
  const YAML::Node root = LoadYamlString("h:\n  - 1\n  - 2\nm:\n  a: x\n  b: ''\n  c: ~\n", "f.yaml");
  EXPECT_EQ(NodeText(root["h"]), "[1, 2]");
  EXPECT_EQ(NodeText(root["m"]), "{a: x, b: '', c: null}");
  std::string list = "[";
  for (int i = 0; i < 100000; ++i) list += std::to_string(i) + ", ";
  list += "0]";
  EXPECT_EQ(NodeText(LoadYamlString(list, "f.yaml")), "[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, ...");
}

TEST(YamlReader, LongValuesAreShortenedInMessages) {
  EXPECT_EQ(ShortText(std::string(80, 'a')), std::string(80, 'a'));
  EXPECT_EQ(ShortText(std::string(81, 'a')), std::string(60, 'a') + "... (81 characters)");
  YamlSource src("f.yaml");
  const YAML::Node root = LoadYamlString("name: " + std::string(100000, 'x') + "\nl: [1, 2]\n", "f.yaml");
  YamlMap m(root, &src, "");
  std::string name;
  std::vector<int> l;
  m.Required("name", &name);
  m.Required("l", &l);
  EXPECT_EQ(ErrorOf([&] { m.Fail("name", "is too long"); }),
            "f.yaml: name = " + std::string(60, 'x') + "... (100000 characters) is too long");
  EXPECT_EQ(ErrorOf([&] { m.Fail("l", "must list at most 1 entries"); }),
            "f.yaml: l = [1, 2] must list at most 1 entries");
  // A default used by a rule across sections is recorded; a value read from the file is kept.
  src.RecordDefault("name", "other");
  src.RecordDefault("t.x", "0.5");
  EXPECT_EQ(src.Text("name").substr(0, 3), "xxx");
  EXPECT_EQ(src.Text("t.x"), "0.5");
}

// A scratch folder of the test, removed at its end.
class YamlFile : public test::ScratchDirTest {
 protected:
  YamlFile() : ScratchDirTest("yaml_file_test") {}
};

TEST_F(YamlFile, MissingDirectoryFifoAndDeviceAreRefusedWithTheReason) {
  EXPECT_EQ(ErrorOf([&] { LoadYamlFile((dir_ / "none.yaml").string()); }),
            (dir_ / "none.yaml").string() + ": cannot open the scenario file: No such file or directory");
  EXPECT_EQ(ErrorOf([&] { LoadYamlFile(dir_.string()); }),
            dir_.string() + ": the scenario file must be a regular file, not a directory");
  // A FIFO without a writer would block an open for reading: refused after stat, without opening it.
  const std::string fifo = (dir_ / "fifo.yaml").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(ErrorOf([&] { LoadYamlFile(fifo); }), fifo + ": the scenario file must be a regular file, not a FIFO");
  EXPECT_EQ(ErrorOf([] { LoadYamlFile("/dev/null"); }),
            "/dev/null: the scenario file must be a regular file, not a character device");
}

TEST_F(YamlFile, ReadErrorIsRefusedWithTheReason) {
  // A regular file whose read fails: the process's memory at address 0.
  EXPECT_EQ(ErrorOf([] { LoadYamlFile("/proc/self/mem"); }),
            "/proc/self/mem: cannot read the scenario file: Input/output error");
}

TEST_F(YamlFile, UnreadableFileIsRefusedWithTheReason) {
  const std::string path = Write("locked.yaml", "a: 1\n");
  std::filesystem::permissions(path, std::filesystem::perms::none);
  if (std::ifstream(path).good()) GTEST_SKIP() << "running with permission to read any file";
  EXPECT_EQ(ErrorOf([&] { LoadYamlFile(path); }), path + ": cannot open the scenario file: Permission denied");
}

TEST_F(YamlFile, SizeLimitIsOneMebibyte) {
  // Exactly at the limit: a comment filling the file up to its last key.
  std::string text = "a: 1\n#";
  text += std::string(static_cast<size_t>(kMaxYamlFileBytes) - text.size() - 1, 'x') + "\n";
  ASSERT_EQ(static_cast<long long>(text.size()), kMaxYamlFileBytes);
  EXPECT_EQ(LoadYamlFile(Write("limit.yaml", text))["a"].as<int>(), 1);
  const std::string big = Write("big.yaml", text + "b: 2\n");
  EXPECT_EQ(ErrorOf([&] { LoadYamlFile(big); }),
            big + ": the scenario file has 1048581 bytes, more than the limit of 1048576 bytes (1 MiB)");
}

TEST_F(YamlFile, KeyProblemsNameTheFileLineAndColumn) {
  const std::string path = Write("dup.yaml", "name: x\nplant:\n  kp: 900\n  kp: -5\n");
  EXPECT_EQ(ErrorOf([&] { LoadYamlFile(path); }),
            path + ":4:3: duplicate key plant.kp (first given at line 3, column 3)");
  const std::string key = Write("key.yaml", "? [a, b]\n: 1\n");
  EXPECT_EQ(ErrorOf([&] { LoadYamlFile(key); }), key + ":1:3: key [a, b] at the top level must be a scalar");
}

}  // namespace
}  // namespace mrvs
