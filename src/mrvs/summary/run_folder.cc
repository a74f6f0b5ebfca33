#include "mrvs/summary/run_folder.h"

#include <algorithm>
#include <array>
#include <utility>

#include "mrvs/common/error.h"
#include "mrvs/io/json.h"

namespace mrvs::summary {

// The text of scripts/plot/run_folder.json (generated at configure time, run_folder_table.cc.in).
extern const char* const kRunFolderTable;

namespace {

// The table's key of each RunFile.
constexpr std::array<std::pair<RunFile, const char*>, 12> kKeys = {{
    {RunFile::kReport, "report"},
    {RunFile::kScenario, "scenario"},
    {RunFile::kErrors, "errors"},
    {RunFile::kFrames, "frames"},
    {RunFile::kTiming, "timing"},
    {RunFile::kSummary, "summary"},
    {RunFile::kCameraVideo, "camera_video"},
    {RunFile::kWorldVideo, "world_video"},
    {RunFile::kErrorsFigure, "errors_figure"},
    {RunFile::kErrorsSteadyFigure, "errors_steady_figure"},
    {RunFile::kCameraSummary, "camera_summary"},
    {RunFile::kLinear, "linear"},
}};

struct Table {
  std::vector<RunFileSpec> files;
  std::vector<std::string> earlier;
  std::array<std::string, kKeys.size()> names;  // by RunFile
  std::array<size_t, kKeys.size()> index{};     // by RunFile: its place in `files`
};

// The embedded table, parsed once. A table that does not name every RunFile exactly once is a build
// that cannot run: an invariant, checked at the first use.
const Table& TheTable() {
  static const Table table = [] {
    Table t;
    const io::Json j = io::ParseJson(kRunFolderTable);
    std::array<bool, kKeys.size()> seen{};
    for (const io::Json& f : j.at("run")) {
      const std::string key = f.at("key").get<std::string>();
      size_t i = 0;
      while (i < kKeys.size() && key != kKeys[i].second) ++i;
      MRVS_CHECK(i < kKeys.size(), "run_folder.json: unknown key " + key);
      MRVS_CHECK(!seen[i], "run_folder.json: key " + key + " twice");
      seen[i] = true;
      RunFileSpec spec{kKeys[i].first,           key, f.at("name").get<std::string>(), f.at("what").get<std::string>(),
                       f.value("folder", false), {}};
      for (const io::Json& c : f.value("columns", io::Json::array()))
        spec.columns.push_back({c.at(0).get<std::string>(), c.at(1).get<std::string>(), c.at(2).get<std::string>()});
      t.names[static_cast<size_t>(spec.file)] = spec.name;
      t.index[static_cast<size_t>(spec.file)] = t.files.size();
      t.files.push_back(std::move(spec));
    }
    for (size_t i = 0; i < kKeys.size(); ++i)
      MRVS_CHECK(seen[i], std::string("run_folder.json: no entry for ") + kKeys[i].second);
    for (const io::Json& f : j.at("earlier")) t.earlier.push_back(f.at("name").get<std::string>());
    return t;
  }();
  return table;
}

}  // namespace

const std::vector<RunFileSpec>& RunFiles() { return TheTable().files; }

const std::vector<std::string>& EarlierRunFiles() { return TheTable().earlier; }

const std::string& FileName(RunFile f) { return TheTable().names[static_cast<size_t>(f)]; }

std::string InRun(const std::string& dir, RunFile f) { return dir + "/" + FileName(f); }

std::vector<std::string> Columns(RunFile f, int inputs_per_frame) {
  const std::vector<ColumnSpec>& specs = TheTable().files[TheTable().index[static_cast<size_t>(f)]].columns;
  MRVS_CHECK(!specs.empty(), "run_folder.json: " + FileName(f) + " has no columns");
  std::vector<std::string> names;
  for (const ColumnSpec& c : specs) {
    const size_t j = c.name.find("{j}");
    if (j == std::string::npos) {
      names.push_back(c.name);
      continue;
    }
    for (int k = 1; k <= inputs_per_frame; ++k)
      names.push_back(c.name.substr(0, j) + std::to_string(k) + c.name.substr(j + 3));
  }
  return names;
}

std::vector<std::string> LinearErrorColumns() {
  std::vector<std::string> names = Columns(RunFile::kErrors);
  const auto last = std::find(names.begin(), names.end(), column::kErrorY);
  MRVS_CHECK(last != names.end(), "run_folder.json: errors.csv has no column e_y");
  names.erase(last + 1, names.end());
  return names;
}

}  // namespace mrvs::summary
