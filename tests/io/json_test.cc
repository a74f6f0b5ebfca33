#include "mrvs/io/json.h"

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "mrvs/common/error.h"

namespace mrvs::io {
namespace {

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
  EXPECT_TRUE(std::isnan(k["nan"].AsNumber()));  // written as null
  EXPECT_EQ(ParseJson(k.Dump(-1)).Dump(), text);   // one-line and pretty forms agree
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

}  // namespace
}  // namespace mrvs::io
