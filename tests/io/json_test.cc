#include "mrvs/io/json.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io_test_util.h"
#include "mrvs/common/error.h"

namespace mrvs::io {
namespace {

using testing::ErrorOf;

TEST(Json, DumpsAndParsesBack) {
  Json j = Json::Object();
  j.Set("name", "a \"b\"\n").Set("n", 3).Set("x", 0.1).Set("ok", true).Set("none", nullptr);
  j.Set("v", Json::Numbers({1.5, -2, 1e-9}));
  Json rows = Json::Array();
  rows.Push(Json::Numbers({1, 2})).Push(Json::Numbers({3, 4}));
  j.Set("m", rows);
  j.Set("nan", std::nan(""));
  const std::string text = j.Dump();
  const Json k = ParseJson(text);
  EXPECT_EQ(k["name"].AsString(), "a \"b\"\n");
  EXPECT_EQ(k["n"].AsNumber(), 3.0);
  EXPECT_EQ(k["x"].AsNumber(), 0.1);
  EXPECT_TRUE(k["ok"].AsBool());
  EXPECT_TRUE(k["none"].is_null());
  EXPECT_EQ(k["v"][2].AsNumber(), 1e-9);
  EXPECT_EQ(k["m"][1][0].AsNumber(), 3.0);
  EXPECT_TRUE(std::isnan(k["nan"].AsNumber()));   // written as null
  EXPECT_EQ(ParseJson(k.Dump(-1)).Dump(), text);  // one-line and pretty forms agree
  EXPECT_EQ(Json::Numbers({1, 2}).Dump(), "[1, 2]");
}

TEST(Json, ParseErrorsAndFiles) {
  EXPECT_THROW(ParseJson("{\"a\": }"), RunError);
  EXPECT_THROW(ParseJson("[1, 2"), RunError);
  EXPECT_THROW(ParseJson("{} x"), RunError);
  EXPECT_THROW(ParseJson("1")["a"], RunError);
  const std::string path = (std::filesystem::temp_directory_path() / "mrvs_json_test.json").string();
  WriteJson(path, Json::Object().Set("a", 1));
  EXPECT_EQ(ReadJson(path)["a"].AsNumber(), 1.0);
  EXPECT_THROW(WriteJson("/nonexistent/dir/x.json", Json()), RunError);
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
  const std::string dir = testing::FreshDir();
  const std::string path = dir + "/summary.json";
  WriteJson(path, Json::Object().Set("run", 1));
  WriteJson(path, Json::Object().Set("run", 2));
  EXPECT_EQ(testing::Slurp(path), "{\n  \"run\": 2\n}\n");
  EXPECT_EQ(Listing(dir), "summary.json ");
}

TEST(Json, FailedWritesNameTheFileAndLeaveNoTemporaryFile) {
  const std::string dir = testing::FreshDir();
  // Refused to root too: a folder that is a regular file; a target that is not a regular file.
  const std::string file = dir + "/not_a_folder";
  std::ofstream(file) << "x";
  EXPECT_EQ(ErrorOf([&] { WriteJson(file + "/summary.json", Json()); }),
            "cannot create " + file + "/summary.json: Not a directory");
  std::filesystem::create_directories(dir + "/taken/inside");
  EXPECT_EQ(ErrorOf([&] { WriteJson(dir + "/taken", Json::Object().Set("a", 1)); }),
            "cannot write " + dir + "/taken: not a regular file");
  EXPECT_EQ(ErrorOf([] { WriteJson("/dev/full", Json()); }), "cannot write /dev/full: not a regular file");
  EXPECT_TRUE(std::filesystem::is_character_file("/dev/full"));
  EXPECT_EQ(Listing(dir), "not_a_folder taken ");
}

// A write that fails after the temporary file was made (here: files may not grow past 64 bytes, which
// root cannot escape either): the previous file stays as it was and the temporary file is removed.
TEST(Json, FailedWriteKeepsThePreviousFile) {
  const std::string dir = testing::FreshDir();
  const std::string path = dir + "/summary.json";
  WriteJson(path, Json::Object().Set("run", 1));
  const std::string error = testing::WithFileSizeLimit(64, [&] {
    Json big = Json::Object();
    for (int i = 0; i < 100; ++i) big.Set("key_" + std::to_string(i), i);
    return ErrorOf([&] { WriteJson(path, big); });
  });
  EXPECT_EQ(error, "cannot write " + path + ": File too large");
  EXPECT_EQ(testing::Slurp(path), "{\n  \"run\": 1\n}\n");
  EXPECT_EQ(Listing(dir), "summary.json ");
}

// summary.json on a disk that is full: the previous file stays as it was, complete, and the error says why.
TEST(Json, FullDiskKeepsThePreviousFile) {
  const auto result = testing::InOwnMount(testing::Mount::kSmall, 64, [](const std::string& dir) {
    const std::string path = dir + "/summary.json";
    WriteJson(path, Json::Object().Set("run", 1));
    testing::FillUp(dir);
    Json big = Json::Object();
    for (int i = 0; i < 2000; ++i) big.Set("key_" + std::to_string(i), Json::Numbers({1.5, 2.5, 3.5}));
    const std::string error = ErrorOf([&] { WriteJson(path, big); });
    std::filesystem::remove(dir + "/filler");
    return error + "\n" + path + "\n" + Listing(dir) + "\n" + testing::Slurp(path);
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
