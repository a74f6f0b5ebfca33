#include "mrvs/io/json.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "mrvs/common/error.h"
#include "mrvs/test/failure_util.h"
#include "mrvs/test/test_util.h"

namespace mrvs::io {
namespace {

using test::FreshDir;
using test::ReadFile;
using test::RunErrorOf;

// What the files rely on: doubles read back to the same bits (17 significant digits where needed), counts
// stay integers, and a non-finite number is written as null (JSON has no NaN), which reads back as null.
TEST(Json, NumbersReadBackExactly) {
  const std::vector<double> doubles = {0.1 + 0.2, 1.0 / 3.0, -2.0 / 7.0, 5e-324, 1.7976931348623157e308, 0.04, 1e-9};
  Json j = Json::object();
  j["doubles"] = doubles;
  j["frames"] = 250;
  j["steps"] = static_cast<int64_t>(1) << 40;
  j["whole"] = 2.0;
  j["nan"] = std::nan("");
  j["inf"] = -HUGE_VAL;
  const std::string dir = FreshDir();
  WriteJson(dir + "/numbers.json", j);
  const std::string text = ReadFile(dir + "/numbers.json");
  EXPECT_THAT(text, ::testing::HasSubstr("0.30000000000000004"));
  EXPECT_THAT(text, ::testing::HasSubstr("\"frames\": 250,"));
  EXPECT_THAT(text, ::testing::HasSubstr("\"whole\": 2.0,"));
  EXPECT_THAT(text, ::testing::HasSubstr("\"nan\": null,"));
  EXPECT_THAT(text, ::testing::HasSubstr("\"inf\": null\n"));
  const Json k = ReadJson(dir + "/numbers.json");
  const auto back = k.at("doubles").get<std::vector<double>>();
  ASSERT_EQ(back.size(), doubles.size());
  for (size_t i = 0; i < doubles.size(); ++i) EXPECT_EQ(back[i], doubles[i]) << i;  // bit for bit, not near
  EXPECT_TRUE(k.at("frames").is_number_integer());
  EXPECT_EQ(k.at("steps").get<int64_t>(), static_cast<int64_t>(1) << 40);
  EXPECT_TRUE(k.at("whole").is_number_float());
  EXPECT_TRUE(k.at("nan").is_null());
  EXPECT_TRUE(k.at("inf").is_null());
  // Keys in the order they were set, not sorted; the one-line form.
  EXPECT_EQ(DumpJson(Json{{"b", 1}, {"a", 2}}), "{\"b\":1,\"a\":2}");
}

// A string that is not UTF-8 (a path, a message of the system) is written with U+FFFD, not refused.
TEST(Json, InvalidUtf8IsReplacedNotRefused) {
  EXPECT_EQ(DumpJson(Json("a\xff!")), "\"a\xef\xbf\xbd!\"");
  EXPECT_EQ(DumpJson(Json("tab\t\"q\"")), "\"tab\\t\\\"q\\\"\"");
}

// One line naming the byte offset (from 0), the line and the column where the parser found the problem;
// ReadJson adds the file.
TEST(Json, ParseErrorsNameTheOffset) {
  EXPECT_EQ(RunErrorOf([] { ParseJson("{\"a\": }"); }),
            "JSON parse error at offset 6 (line 1, column 7): syntax error while parsing value - unexpected '}'; "
            "expected '[', '{', or a literal");
  EXPECT_EQ(RunErrorOf([] { ParseJson("[1, 2"); }),
            "JSON parse error at offset 5 (line 1, column 6): syntax error while parsing array - unexpected end of "
            "input; expected ']'");
  EXPECT_EQ(RunErrorOf([] { ParseJson(""); }),
            "JSON parse error at offset 0 (line 1, column 1): syntax error while parsing value - unexpected end of "
            "input; expected '[', '{', or a literal");
  const std::string second_line = RunErrorOf([] { ParseJson("{\n  \"a\": 1,\n  x\n}"); });
  EXPECT_EQ(second_line.rfind("JSON parse error at offset 14 (line 3, column 3): ", 0), 0u) << second_line;
  EXPECT_EQ(RunErrorOf([] { ParseJson("{} x"); }).rfind("JSON parse error at offset 3 (line 1, column 4): ", 0), 0u);
  EXPECT_EQ(RunErrorOf([] { ParseJson("[1e999]"); }), "JSON parse error: number overflow parsing '1e999'");
  const std::string dir = FreshDir();
  const std::string path = dir + "/summary.json";
  std::ofstream(path) << "{\"complete\": tru}";
  EXPECT_EQ(
      RunErrorOf([&] { ReadJson(path); }).rfind(path + ": JSON parse error at offset 16 (line 1, column 17): ", 0), 0u);
  EXPECT_EQ(RunErrorOf([&] { ReadJson(dir + "/none.json"); }),
            "cannot read " + dir + "/none.json: No such file or directory");
}

// Reading a user's file: a missing key or a value of another type is one line naming the file and the key.
// A document nested deeper than any of the project's is refused before it is parsed (its copies and its
// destruction would recurse once per level); brackets inside strings do not count.
TEST(Json, DepthIsBounded) {
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  EXPECT_EQ(RunErrorOf([&] { ParseJson(deep); }), "JSON nested deeper than " + std::to_string(kMaxJsonDepth) +
                                                      " levels at offset " + std::to_string(kMaxJsonDepth));
  const std::string ok = std::string(kMaxJsonDepth, '[') + std::string(kMaxJsonDepth, ']');
  EXPECT_NO_THROW(ParseJson(ok));
  EXPECT_EQ(ParseJson(R"({"a": "[[[[{{\"[[", "b": [1]})").at("b").at(0), 1) << "brackets in strings";
}

TEST(Json, ReadJsonBoundsTheFileSize) {
  const std::string dir = FreshDir();
  const std::string path = dir + "/summary.json";
  std::ofstream(path) << "{\"pad\": \"" << std::string(2000, 'x') << "\"}";
  EXPECT_EQ(ReadJson(path, 4096).at("pad").get<std::string>().size(), 2000u);
  EXPECT_EQ(RunErrorOf([&] { ReadJson(path, 1000); }), path + ": more than 1000 bytes, the limit of this document");
  std::ofstream(path) << std::string(300, '[') << std::string(300, ']');
  EXPECT_EQ(RunErrorOf([&] { ReadJson(path); }).rfind(path + ": JSON nested deeper than ", 0), 0u);
}

TEST(Json, GetNamesTheFileAndTheKey) {
  const Json j = ParseJson("{\"name\": \"p0\", \"index\": 3, \"values\": {\"a\": \"1\"}, \"keys\": [\"a\", 2]}");
  EXPECT_EQ(Get<std::string>(j, "name", "sweep.json"), "p0");
  EXPECT_EQ(Get<int>(j, "index", "sweep.json"), 3);
  EXPECT_EQ((Get<std::map<std::string, std::string>>(j, "values", "sweep.json").at("a")), "1");
  EXPECT_EQ(RunErrorOf([&] { Get<std::string>(j, "scenario_hash", "sweep.json"); }),
            "sweep.json: no key 'scenario_hash'");
  EXPECT_EQ(RunErrorOf([&] { Get<std::string>(j, "index", "sweep.json"); }),
            "sweep.json: 'index': type must be string, but is number");
  EXPECT_EQ(RunErrorOf([&] { Get<std::vector<std::string>>(j, "keys", "sweep.json"); }),
            "sweep.json: 'keys': type must be string, but is number");
  EXPECT_EQ(RunErrorOf([&] { Get<bool>(Json::array(), "complete", "summary.json"); }),
            "summary.json: no key 'complete'");
}

// The files of a folder, by name, so that a temporary file left behind shows.
std::string Listing(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  std::string out;
  for (const auto& n : names) out += n + " ";
  return out;
}

TEST(Json, WriteReplacesTheFileWhole) {
  const std::string dir = FreshDir();
  const std::string path = dir + "/summary.json";
  WriteJson(path, Json{{"run", 1}});
  WriteJson(path, Json{{"run", 2}});
  EXPECT_EQ(ReadFile(path), "{\n  \"run\": 2\n}\n");
  EXPECT_EQ(Listing(dir), "summary.json ");
}

TEST(Json, FailedWritesNameTheFileAndLeaveNoTemporaryFile) {
  const std::string dir = FreshDir();
  // Refused to root too: a folder that is a regular file; a target that is not a regular file.
  const std::string file = dir + "/not_a_folder";
  std::ofstream(file) << "x";
  EXPECT_EQ(RunErrorOf([&] { WriteJson(file + "/summary.json", Json()); }),
            "cannot create " + file + "/summary.json: Not a directory");
  std::filesystem::create_directories(dir + "/taken/inside");
  EXPECT_EQ(RunErrorOf([&] {
              WriteJson(dir + "/taken", Json{{"a", 1}});
            }),
            "cannot write " + dir + "/taken: not a regular file");
  EXPECT_EQ(RunErrorOf([] { WriteJson("/dev/full", Json()); }), "cannot write /dev/full: not a regular file");
  EXPECT_TRUE(std::filesystem::is_character_file("/dev/full"));
  EXPECT_EQ(Listing(dir), "not_a_folder taken ");
}

// A write that fails after the temporary file was made (here: files may not grow past 64 bytes, which
// root cannot escape either): the previous file stays as it was and the temporary file is removed.
TEST(Json, FailedWriteKeepsThePreviousFile) {
  const std::string dir = FreshDir();
  const std::string path = dir + "/summary.json";
  WriteJson(path, Json{{"run", 1}});
  const std::string error = test::WithFileSizeLimit(64, [&] {
    Json big = Json::object();
    for (int i = 0; i < 100; ++i) big["key_" + std::to_string(i)] = i;
    return RunErrorOf([&] { WriteJson(path, big); });
  });
  EXPECT_EQ(error, "cannot write " + path + ": File too large");
  EXPECT_EQ(ReadFile(path), "{\n  \"run\": 1\n}\n");
  EXPECT_EQ(Listing(dir), "summary.json ");
}

// summary.json on a disk that is full: the previous file stays as it was, complete, and the error says why.
TEST(Json, FullDiskKeepsThePreviousFile) {
  const auto result = test::InOwnMount(test::Mount::kSmall, 64, [](const std::string& dir) {
    const std::string path = dir + "/summary.json";
    WriteJson(path, Json{{"run", 1}});
    test::FillUp(dir);
    Json big = Json::object();
    for (int i = 0; i < 2000; ++i) big["key_" + std::to_string(i)] = {1.5, 2.5, 3.5};
    const std::string error = RunErrorOf([&] { WriteJson(path, big); });
    std::filesystem::remove(dir + "/filler");
    return error + "\n" + path + "\n" + Listing(dir) + "\n" + ReadFile(path);
  });
  if (!result) GTEST_SKIP() << "needs a mount namespace (root)";
  std::istringstream in(*result);
  std::string error, path, listing;
  std::getline(in, error);
  std::getline(in, path);
  std::getline(in, listing);
  EXPECT_EQ(error, "cannot write " + path + ": No space left on device");
  EXPECT_EQ(listing, "summary.json ");
  EXPECT_EQ(result->substr(result->size() - 15), "{\n  \"run\": 1\n}\n");
}

}  // namespace
}  // namespace mrvs::io
