#pragma once
// Strict loading and validation of scenario files. Every error is a UserError with one line naming the
// file, the key path, the value and the rule, e.g.
//   config/x.yaml: timing.input_period_sec = 0.015 must divide output_period_sec = 0.04
// Values whose consequence (memory, time, an int count, a file name) grows with them are bounded
// (docs/SCENARIO.md, "Limits").
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "mrvs/scenario/scenario.h"

namespace mrvs::scenario {

/// Loads `file`, applies the `--set key.path=value` overrides in order, then reads and validates.
Scenario LoadScenario(const std::string& file, const std::vector<std::string>& overrides = {});

/// Reads and validates an already parsed tree (`file` names it in messages).
Scenario ReadScenario(const YAML::Node& root, const std::string& file);

/// The rule an output folder path (output.dir, --out) breaks, "" when none: at most 1024 characters,
/// and no folder name longer than 255 (what the system can create).
std::string OutputDirRule(const std::string& dir);

/// The resolved scenario as YAML with output.dir set to `output_dir` (where the run's files really went,
/// e.g. --out): the text of scenario.yaml in a run folder, after `header` (comment lines, each starting
/// with "# "). `--config` on it loads the same values, and so the same run.
std::string ResolvedYaml(const Scenario& s, const std::string& output_dir, const std::string& header = "");

/// Every key of the resolved scenario with its value's text, in keys.h's order: "camera.focal_px" ->
/// "800", "target.terms[0].k" -> "3", lists whole in flow style.
std::vector<std::pair<std::string, std::string>> ResolvedKeys(const Scenario& s);

/// FNV-1a 64-bit hash of a text, as 16 hex digits.
std::string HashText(const std::string& text);

}  // namespace mrvs::scenario
