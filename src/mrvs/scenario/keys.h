#pragma once
// The keys of a scenario file, each named once, beside the field it fills and the rule its value keeps:
// one Visit per section. The loader walks them twice (loader.cc): with a reader (YAML -> the structs,
// each key's rule checked where it is read) and with a writer (the structs -> the resolved scenario, the
// text of scenario.yaml). A key is read and written by the same line, so the resolved scenario holds every
// key the loader knows, with the value the run used.
//
// An archive `a` offers
//   a.Required(key, field[, rule])        a.Optional(key, field[, rule])
//   a.Choice(key, field, names, need)     an enum field, written as its name (one of `names`)
//   a.Section(key, need, field)           a nested map: the field's own Visit
//   a.Sections(key, need, list[, rule])   a list of maps, each an element's Visit
// A rule is a callable taking the value and returning "" when the value keeps it, else the rule's words
// ("must be positive"); the reader checks it when the key is given (every default keeps its rules).
// Rules that tie fields together are the structs' own (IsValid) and the loader's rules across sections.
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "mrvs/scenario/loader.h"
#include "mrvs/scenario/scenario.h"

namespace mrvs::scenario {

enum class Need { kRequired, kOptional };

/// An enum value and its name in a scenario file.
template <class E>
using Names = std::vector<std::pair<const char*, E>>;

// Limits that keep the memory and time of every app bounded whatever the file says (docs/SCENARIO.md,
// "Limits"); each lies far above the scenarios in config/.
namespace limits {
inline constexpr size_t kMaxNameChars = 100;                  // name: the folder out/<name>
inline constexpr size_t kMaxOutputDirChars = 1024;            // output.dir
inline constexpr size_t kMaxFolderNameChars = 255;            // one folder name of output.dir (NAME_MAX)
inline constexpr double kMaxDurationSec = 3600.0;             // duration_sec
inline constexpr long kMaxArmSteps = 10000000;                // duration_sec / arm_period_sec, far below INT32_MAX
inline constexpr long kMaxInputsPerFrame = 50;                // N = Ty / Tu: the design's time grows steeply with N
inline constexpr double kMaxBasePeriodSec = 60.0;             // controller.base_period_sec
inline constexpr long kMaxNyquistOrder = 1000;                // T0 / (2 Ty): bounds the default Fig. 10 orders
inline constexpr size_t kMaxHarmonics = 50;                   // controller.harmonics: two model states each
inline constexpr size_t kMaxPoles = 1000;                     // each *_poles_rad_per_sec list
inline constexpr size_t kMaxTargetTerms = 100;                // target.terms: evaluated at every arm step
inline constexpr size_t kMaxDropFrames = 10000;               // faults.drop_frames: looked up at every frame
inline constexpr size_t kMaxErrorRatioOrders = 1000;          // analysis.error_ratio_orders
inline constexpr double kMaxSettleTimeSec = 3600.0;           // analysis.settle_time_sec
inline constexpr long kMaxErrorRatioInputPeriods = 10000000;  // one error-ratio run, (t_s + k T0) / Tu
}  // namespace limits

// The rules a single value keeps: each call gives "" when the value keeps the rule, else its words.
namespace rules {

struct Positive {
  std::string operator()(double v) const;  // "must be positive"
};
struct PositiveInteger {
  std::string operator()(int v) const;  // "must be a positive integer"
};
struct NonNegative {
  std::string operator()(double v) const;  // "must be non-negative"
};
struct InRange {
  double lo, hi;
  std::string operator()(double v) const;  // lo <= v <= hi: "must lie in [lo, hi]"
};
struct AtMost {
  double hi;
  std::string operator()(double v) const;  // "must be at most hi"
};
/// "must list at most n entries (it lists m)".
std::string TooManyEntries(size_t entries, size_t n);
struct AtMostEntries {
  size_t n;
  template <class List>
  std::string operator()(const List& list) const {
    return list.size() > n ? TooManyEntries(list.size(), n) : std::string();
  }
};
/// At most `n` entries, each keeping `each` (a predicate); `words` name the rule of the entries ("must hold
/// positive integers").
template <class Each>
auto ListOf(size_t n, Each each, const char* words) {
  return [n, each, words](const auto& list) {
    if (list.size() > n) return TooManyEntries(list.size(), n);
    for (const auto& x : list)
      if (!each(x)) return std::string(words);
    return std::string();
  };
}
/// Not empty: `words` say so ("must list at least one term").
inline auto NotEmpty(const char* words) {
  return [words](const auto& list) { return list.empty() ? std::string(words) : std::string(); };
}
/// The first of several rules that the value breaks.
template <class First, class... Rest>
auto All(First first, Rest... rest) {
  return [first, rest...](const auto& v) {
    std::string why = first(v);
    ((why = why.empty() ? rest(v) : why), ...);
    return why;
  };
}
/// A scenario's name names its output folder out/<name>: at most limits::kMaxNameChars characters,
/// letters, digits, '_', '-' and '.' only.
std::string Name(const std::string& name);

}  // namespace rules

/// The name of `value` in `names` ("?" if it has none).
template <class E>
const char* NameOf(const Names<E>& names, E value) {
  for (const auto& [name, v] : names)
    if (v == value) return name;
  return "?";
}

inline const Names<control::ControllerType>& ControllerTypeNames() {
  using control::ControllerType;
  static const Names<ControllerType> names = [] {
    Names<ControllerType> n;
    for (const ControllerType t :
         {ControllerType::kSingleRate, ControllerType::kMultirate, ControllerType::kMultirateFeedbackRepetitive,
          ControllerType::kMultirateFeedforwardRepetitive})
      n.emplace_back(control::ControllerTypeName(t), t);  // the spelling is control's
    return n;
  }();
  return names;
}

inline const Names<TargetType>& TargetTypeNames() {
  static const Names<TargetType> names = {
      {"circle", TargetType::kCircle}, {"harmonics", TargetType::kHarmonics}, {"sine", TargetType::kSine}};
  return names;
}

inline const Names<vision::FeatureBackend>& FeatureBackendNames() {
  static const Names<vision::FeatureBackend> names = {{"opencv", vision::FeatureBackend::kOpenCv},
                                                      {"visp_dot2", vision::FeatureBackend::kVispDot2}};
  return names;
}

template <class A>
void Visit(A& a, control::PlantParams& p) {
  a.Required("kp", p.kp);
  a.Required("kd", p.kd);
  a.Optional("model", p.model);
}

template <class A>
void Visit(A& a, control::ControllerParams& c) {
  using rules::AtMostEntries;
  a.Choice("type", c.type, ControllerTypeNames(), Need::kRequired);
  a.Optional("harmonics", c.harmonics, AtMostEntries{limits::kMaxHarmonics});
  a.Optional("include_constant", c.include_constant);
  a.Optional("base_period_sec", c.base_period_sec, rules::AtMost{limits::kMaxBasePeriodSec});
  a.Optional("switch_time_sec", c.switch_time_sec);
  a.Optional("regulator_poles_rad_per_sec", c.regulator_poles_rad_per_sec, AtMostEntries{limits::kMaxPoles});
  a.Optional("observer_poles_rad_per_sec", c.observer_poles_rad_per_sec, AtMostEntries{limits::kMaxPoles});
  a.Optional("estimator_poles_rad_per_sec", c.estimator_poles_rad_per_sec, AtMostEntries{limits::kMaxPoles});
}

template <class A>
void Visit(A& a, control::TimingParams& t) {
  a.Required("output_period_sec", t.output_period_sec);
  a.Required("input_period_sec", t.input_period_sec);
  a.Optional("arm_period_sec", t.arm_period_sec);
  a.Optional("measurement_delay_sec", t.measurement_delay_sec);
  a.Optional("mu", t.mu);
  a.Optional("nu", t.nu);
}

template <class A>
void Visit(A& a, arm::ArmParams& p) {
  a.Optional("link_lengths_m", p.link_lengths_m);
  a.Optional("masses_kg", p.masses_kg);
  a.Optional("com_m", p.com_m);
  a.Optional("inertias_kgm2", p.inertias_kgm2);
  a.Optional("rotor_inertias_kgm2", p.rotor_inertias_kgm2);
  a.Optional("payload_kg", p.payload_kg);
  a.Optional("viscous_friction_nms", p.viscous_friction_nms);
  a.Optional("coulomb_friction_nm", p.coulomb_friction_nm);
  a.Optional("coulomb_smoothing_rad_per_sec", p.coulomb_smoothing_rad_per_sec);
  a.Optional("initial_joint_rad", p.initial_joint_rad);
  a.Optional("nominal_inertia_scale", p.nominal_inertia_scale);
  a.Optional("dob_enabled", p.dob_enabled);
  a.Optional("dob_cutoff_rad_per_sec", p.dob_cutoff_rad_per_sec);
  a.Optional("workspace_kp", p.workspace_kp);
  a.Optional("workspace_kd", p.workspace_kd);
  a.Optional("torque_limit_nm", p.torque_limit_nm);
  a.Optional("min_manipulability", p.min_manipulability);
  a.Optional("integrator_substeps", p.integrator_substeps);
}

template <class A>
void Visit(A& a, vision::CameraParams& c) {
  a.Optional("width_px", c.width_px);
  a.Optional("height_px", c.height_px);
  a.Optional("focal_px", c.focal_px);
  a.Optional("principal_point_px", c.principal_point_px);
  a.Optional("depth_m", c.depth_m);
  a.Optional("noise_stddev", c.noise_stddev);
  a.Optional("blur_sigma_px", c.blur_sigma_px);
  a.Optional("light_gain", c.light_gain);
  a.Optional("supersampling", c.supersampling);
}

template <class A>
void Visit(A& a, vision::FeatureParams& f) {
  a.Choice("backend", f.backend, FeatureBackendNames(), Need::kOptional);
  a.Optional("threshold", f.threshold);
  a.Optional("min_area_px", f.min_area_px);
  a.Optional("border_margin_px", f.border_margin_px);
  a.Optional("min_contrast", f.min_contrast);
}

template <class A>
void Visit(A& a, HarmonicTerm& h) {
  a.Required("k", h.k, rules::PositiveInteger{});
  a.Required("amplitude_m", h.amplitude_m);
  a.Optional("phase_rad", h.phase_rad);
}

template <class A>
void Visit(A& a, TargetParams& t) {
  a.Choice("type", t.type, TargetTypeNames(), Need::kRequired);
  a.Required("center_m", t.center_m);
  a.Required("period_sec", t.period_sec, rules::Positive{});
  a.Optional("disc_radius_m", t.disc_radius_m, rules::Positive{});
  switch (t.type) {  // the keys of the chosen motion only
    case TargetType::kCircle:
      a.Required("radius_m", t.radius_m, rules::NonNegative{});
      a.Optional("phase_rad", t.phase_rad);
      break;
    case TargetType::kSine:
      a.Optional("order", t.order, rules::PositiveInteger{});
      a.Required("amplitude_m", t.amplitude_m);
      a.Optional("phase_rad", t.sine_phase_rad);
      break;
    case TargetType::kHarmonics:
      a.Sections(
          "terms", Need::kRequired, t.terms,
          rules::All(rules::AtMostEntries{limits::kMaxTargetTerms}, rules::NotEmpty("must list at least one term")));
      break;
  }
}

template <class A>
void Visit(A& a, FaultParams& f) {
  a.Optional("drop_frames", f.drop_frames,
             rules::ListOf(
                 limits::kMaxDropFrames, [](int i) { return i >= 0; }, "must hold non-negative frame indices"));
  a.Optional("drop_every", f.drop_every,
             [](int n) { return n == 0 || n >= 2 ? std::string() : std::string("must be 0 (none) or at least 2"); });
}

template <class A>
void Visit(A& a, PipelineParams& p) {
  a.Optional("peer_timeout_sec", p.peer_timeout_sec, rules::InRange{0.1, 600.0});
  a.Optional("retry_interval_sec", p.retry_interval_sec, rules::InRange{0.001, 60.0});
  a.Optional("arm_state_period_sec", p.arm_state_period_sec, rules::InRange{0.0, 3600.0});
}

template <class A>
void Visit(A& a, AnalysisParams& p) {
  a.Optional(
      "error_ratio_orders", p.error_ratio_orders,
      rules::All(rules::NotEmpty("must list at least one order"),
                 rules::ListOf(
                     limits::kMaxErrorRatioOrders, [](int k) { return k >= 1; }, "must hold positive integers")));
  a.Optional("settle_time_sec", p.settle_time_sec,
             rules::All(rules::NonNegative{}, rules::AtMost{limits::kMaxSettleTimeSec}));
  a.Optional("frequency_points", p.frequency_points,
             [](int n) { return n >= 2 && n <= 100000 ? std::string() : std::string("must lie in [2, 100000]"); });
  a.Optional("min_frequency_hz", p.min_frequency_hz, rules::Positive{});
}

template <class A>
void Visit(A& a, OutputParams& o) {
  a.Optional("dir", o.dir, [](const std::string& dir) { return OutputDirRule(dir); });
  a.Optional("video", o.video);
  a.Optional("camera_video_width_px", o.camera_video_width_px, [](int w) {
    return w == 0 || (w >= 16 && w <= 4096) ? std::string()
                                            : std::string("must be 0 (the camera's width) or lie in [16, 4096]");
  });
  a.Optional("plots", o.plots);
  a.Optional("linear", o.linear);
  a.Optional("report", o.report);
}

/// The whole file, in the order of scenario.yaml.
template <class A>
void Visit(A& a, Scenario& s) {
  a.Required("name", s.name, rules::Name);
  a.Optional("seed", s.seed);  // a count: "must be non-negative"
  a.Required("duration_sec", s.duration_sec, rules::All(rules::Positive{}, rules::AtMost{limits::kMaxDurationSec}));
  a.Section("plant", Need::kRequired, s.plant);
  a.Section("controller", Need::kRequired, s.controller);
  a.Section("timing", Need::kRequired, s.timing);
  a.Section("arm", Need::kOptional, s.arm);
  a.Section("camera", Need::kOptional, s.camera);
  a.Section("feature", Need::kOptional, s.feature);
  a.Section("target", Need::kRequired, s.target);
  a.Section("faults", Need::kOptional, s.faults);
  a.Section("pipeline", Need::kOptional, s.pipeline);
  a.Section("analysis", Need::kOptional, s.analysis);
  a.Section("output", Need::kOptional, s.output);
}

}  // namespace mrvs::scenario
