#include "mrvs/scenario/loader.h"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <utility>

#include <fmt/core.h>

#include "mrvs/arm/kinematics.h"
#include "mrvs/arm/simulator.h"
#include "mrvs/common/error.h"
#include "mrvs/common/format.h"
#include "mrvs/common/periods.h"
#include "mrvs/common/yaml_reader.h"
#include "mrvs/scenario/keys.h"
#include "mrvs/scenario/target.h"

namespace mrvs::scenario {

namespace {

using control::ControllerType;
using namespace limits;  // NOLINT(google-build-using-namespace): the limits of keys.h, by their names

// A count computed from periods in decimal seconds, e.g. 3600 / 0.0001: the nearest integer, for messages.
std::string CountText(double count) {
  return count < 1e15 ? fmt::format("{}", std::llround(count)) : FormatDouble(count);
}

struct NoRule {
  template <class T>
  std::string operator()(const T&) const {
    return {};
  }
};

// The rules of a whole section, after its keys are read: the struct's own (IsValid, in the struct's own
// words, reported at the field's key: "<file>: <section>.<field> = <value as written> <rule>") and the
// loader's limits on what they give. `s` is the scenario read so far (the sections before this one).
template <class T>
void Validate(const YamlMap&, const T&, const Scenario&) {}

template <class T>
void ValidateParams(const YamlMap& m, const T& p) {
  if (ParamError e; !p.IsValid(&e)) m.Fail(e);
}
void Validate(const YamlMap& m, const control::PlantParams& p, const Scenario&) { ValidateParams(m, p); }
void Validate(const YamlMap& m, const control::ControllerParams& c, const Scenario&) { ValidateParams(m, c); }
void Validate(const YamlMap& m, const vision::CameraParams& c, const Scenario&) { ValidateParams(m, c); }
void Validate(const YamlMap& m, const vision::FeatureParams& f, const Scenario&) { ValidateParams(m, f); }

void Validate(const YamlMap& m, const control::TimingParams& t, const Scenario& s) {
  ValidateParams(m, t);
  // The ratios are bounded before they are rounded to integers.
  const double inputs_per_frame = t.output_period_sec / t.input_period_sec;
  if (!(inputs_per_frame < kMaxInputsPerFrame + 0.5))
    m.Fail("input_period_sec",
           fmt::format("gives N = output_period_sec / input_period_sec = {}, more than the limit of {}",
                       CountText(inputs_per_frame), kMaxInputsPerFrame));
  const double steps_per_frame = t.output_period_sec / t.arm_period_sec;
  if (!(steps_per_frame < kMaxArmSteps + 0.5))
    m.Fail("arm_period_sec",
           fmt::format("gives output_period_sec / arm_period_sec = {} arm steps per frame, more than the limit of {}",
                       CountText(steps_per_frame), kMaxArmSteps));
  if (ParamError e; !t.IsValidFor(s.controller.type, &e)) m.Fail(e);
}

void Validate(const YamlMap& m, const arm::ArmParams& a, const Scenario&) {
  ValidateParams(m, a);
  // A run starts well away from the straight and folded arm, |det J| = l1 l2 |sin q2|: a rule of the
  // scenario, not of the arm, whose simulator takes any pose (damped near the singularity).
  const double manip = std::fabs(std::sin(a.initial_joint_rad[1]));
  if (manip < a.min_manipulability)
    m.Fail(
        "initial_joint_rad",
        fmt::format("is too close to a singular pose: |det J| / (l1 l2) = |sin q2| = {} < arm.min_manipulability = {}",
                    FormatDouble(manip), FormatDouble(a.min_manipulability)));
}

// Reads the keys of keys.h's Visit from one map, checking each key's rule where it is read; a key left
// out keeps the struct's default (its text is remembered for messages of rules across sections).
class Reader {
 public:
  Reader(YamlMap map, const Scenario* whole) : m_(std::move(map)), whole_(whole) {}
  YamlMap& map() { return m_; }

  template <class T, class Rule = NoRule>
  void Required(const char* key, T& value, Rule rule = {}) {
    m_.Required(key, &value);
    Check(key, value, rule);
  }
  template <class T, class Rule = NoRule>
  void Optional(const char* key, T& value, Rule rule = {}) {
    if (m_.Optional(key, &value))
      Check(key, value, rule);
    else
      m_.source()->RecordDefault(m_.PathOf(key), ToResolved(value).FlowText());
  }
  void Optional(const char* key, uint64_t& value) {  // a count, read as an int
    int n = static_cast<int>(value);
    if (m_.Optional(key, &n) && n < 0) m_.Fail(key, "must be non-negative");
    value = static_cast<uint64_t>(n);
  }
  template <class E>
  void Choice(const char* key, E& value, const Names<E>& names, Need need) {
    std::string text;
    if (need == Need::kRequired)
      m_.Required(key, &text);
    else if (!m_.Optional(key, &text))
      return;
    std::string known;
    for (const auto& [name, v] : names) {
      if (text == name) {
        value = v;
        return;
      }
      known += (known.empty() ? "" : ", ") + std::string(name);
    }
    m_.Fail(key, fmt::format("must be one of: {}", known));
  }
  template <class T>
  void Section(const char* key, Need need, T& value) {
    Reader r(m_.Section(key, need == Need::kRequired), whole_);
    Visit(r, value);
    r.m_.Finish();
    Validate(r.m_, value, *whole_);
  }
  template <class T, class Rule = NoRule>
  void Sections(const char* key, Need need, std::vector<T>& list, Rule rule = {}) {
    const bool given = m_.Has(key);
    std::vector<T> items;
    for (YamlMap element : m_.SectionList(key, need == Need::kRequired)) {
      Reader r(std::move(element), whole_);
      T item;
      Visit(r, item);
      r.m_.Finish();
      items.push_back(std::move(item));
    }
    if (!given) return;
    list = std::move(items);
    Check(key, list, rule);
  }

 private:
  template <class T, class Rule>
  void Check(const char* key, const T& value, const Rule& rule) const {
    const std::string why = rule(value);
    if (!why.empty()) m_.Fail(key, why);
  }

  YamlMap m_;
  const Scenario* whole_;
};

// Writes the keys of keys.h's Visit, with the structs' values, into a tree.
class Writer {
 public:
  explicit Writer(ResolvedNode* node) : n_(node) {}

  template <class T, class Rule = NoRule>
  void Required(const char* key, const T& value, Rule = {}) {
    n_->Child(key) = ToResolved(value);
  }
  template <class T, class Rule = NoRule>
  void Optional(const char* key, const T& value, Rule = {}) {
    n_->Child(key) = ToResolved(value);
  }
  template <class E>
  void Choice(const char* key, const E& value, const Names<E>& names, Need) {
    for (const auto& [name, v] : names)
      if (v == value) n_->Child(key) = ResolvedNode::Text(name);
  }
  template <class T>
  void Section(const char* key, Need, T& value) {
    Writer w(&n_->Child(key));
    Visit(w, value);
  }
  template <class T, class Rule = NoRule>
  void Sections(const char* key, Need, std::vector<T>& list, Rule = {}) {
    ResolvedNode& node = n_->Child(key);
    node = ResolvedNode::List({});
    for (T& item : list) {
      Writer w(&node.Append());
      Visit(w, item);
    }
  }

 private:
  ResolvedNode* n_;
};

// The resolved tree of a scenario: every key of keys.h with its value.
ResolvedNode Resolved(Scenario s) {
  ResolvedNode root;
  Writer w(&root);
  Visit(w, s);
  return root;
}

// Extreme distances of the target path from the arm's base (sampled finely over one period).
void CheckReach(const Scenario& s, YamlSource* src) {
  const arm::Reach reach = arm::WellConditionedReach(s.arm);  // the arm clamps its commands to the same
  const double r_min = reach.r_min_m, r_max = reach.r_max_m;
  TargetTrajectory traj(s.target);
  for (int i = 0; i < 1000; ++i) {
    const double t = s.target.period_sec * i / 1000.0;
    const double r = traj.Position(t).norm();
    if (r > r_max || r < r_min)
      src->FailPlain(
          fmt::format("target path leaves the arm's well-conditioned reach: |p_WO| = {} m at t = {} s, "
                      "reach is [{}, {}] m (arm.link_lengths_m, arm.min_manipulability)",
                      FormatDouble(r), FormatDouble(t), FormatDouble(r_min), FormatDouble(r_max)));
  }
}

}  // namespace

std::string OutputDirRule(const std::string& dir) {
  if (dir.size() > kMaxOutputDirChars) return fmt::format("must be at most {} characters long", kMaxOutputDirChars);
  for (size_t begin = 0; begin < dir.size();) {
    const size_t slash = std::min(dir.find('/', begin), dir.size());
    if (slash - begin > kMaxFolderNameChars)
      return fmt::format("must not hold a folder name longer than {} characters", kMaxFolderNameChars);
    begin = slash + 1;
  }
  return "";
}

std::vector<std::pair<std::string, std::string>> ResolvedKeys(const Scenario& s) { return Resolved(s).Leaves(); }

std::string HashText(const std::string& text) {
  uint64_t h = 14695981039346656037ULL;  // FNV-1a 64 offset basis
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return fmt::format("{:016x}", h);
}

Scenario ReadScenario(const YAML::Node& root, const std::string& file) {
  YamlSource source(file);
  Scenario s;
  s.file = file;
  Reader reader(YamlMap(root, &source, ""), &s);
  Visit(reader, s);
  reader.map().Finish();
  s.plant.inner_loop_period_sec = s.timing.arm_period_sec;

  // Rules across sections. plant.kp/kd are eq. (26)'s gains, the gains of the arm's workspace loop
  // (arm.workspace_kp/kd, per axis) that the visual controller is designed on: one fact, given twice.
  for (const auto& [plant_key, plant_gain, arm_key, arm_gain] :
       {std::tuple{"plant.kp", s.plant.kp, "arm.workspace_kp", s.arm.workspace_kp},
        std::tuple{"plant.kd", s.plant.kd, "arm.workspace_kd", s.arm.workspace_kd}})
    if (arm_gain[0] != plant_gain || arm_gain[1] != plant_gain)
      source.Fail(plant_key, fmt::format("must equal both values of {} = {}: the visual controller is designed on "
                                         "the arm's workspace loop (eq. (26))",
                                         arm_key, FormatList({arm_gain[0], arm_gain[1]})));
  // The run's frame and arm-step counts are ints (frames <= arm steps).
  const double Ty = s.timing.output_period_sec;
  const double arm_steps = s.duration_sec / s.timing.arm_period_sec;
  if (!(arm_steps < kMaxArmSteps + 0.5))
    source.Fail("duration_sec",
                fmt::format("gives duration_sec / timing.arm_period_sec = {} arm steps, more than the limit of {}",
                            CountText(arm_steps), kMaxArmSteps));
  if (!Divides(Ty, s.duration_sec))
    source.Fail("duration_sec", fmt::format("must be a whole number of frames of timing.output_period_sec = {}",
                                            source.Text("timing.output_period_sec")));
  const long frames = WholePeriods(s.duration_sec, Ty);
  for (int i : s.faults.drop_frames)
    if (i >= frames)
      source.Fail("faults.drop_frames", fmt::format("must hold frame indices below the number of frames duration_sec / "
                                                    "timing.output_period_sec = {}",
                                                    frames));
  const double nyquist_order = s.controller.base_period_sec / (2.0 * Ty);  // k w0 < pi / Ty
  if (nyquist_order > kMaxNyquistOrder)
    source.Fail("controller.base_period_sec",
                fmt::format("gives the Nyquist order base_period_sec / (2 timing.output_period_sec) = {}, more than "
                            "the limit of {}",
                            FormatDouble(nyquist_order), kMaxNyquistOrder));
  if (ParamError e; !s.controller.IsValidFor(s.timing, &e)) {
    const std::string path = fmt::format("controller.{}", e.field);
    source.RecordDefault(path, e.value);
    source.Fail(path, e.rule);
  }
  // Only the feedforward controller switches: another one leaves switch_time_sec unused.
  if (s.controller.type == control::ControllerType::kMultirateFeedforwardRepetitive &&
      !(s.controller.switch_time_sec < s.duration_sec))  // >= 0: ControllerParams::IsValid
    source.Fail("controller.switch_time_sec",
                fmt::format("must lie inside the run [0, duration_sec = {})", source.Text("duration_sec")));
  if (s.analysis.error_ratio_orders.empty()) {  // the default: every order below the Nyquist order
    for (int k = 1; k < nyquist_order; ++k) s.analysis.error_ratio_orders.push_back(k);
    source.Record("analysis.error_ratio_orders", ToResolved(s.analysis.error_ratio_orders).FlowText());
  }
  for (int k : s.analysis.error_ratio_orders)
    if (k >= nyquist_order)
      source.Fail("analysis.error_ratio_orders",
                  fmt::format("must lie below the Nyquist order of timing.output_period_sec: k < base_period_sec / "
                              "(2 Ty) = {} (k = {})",
                              FormatDouble(nyquist_order), k));
  // mrvs_analyze error-ratio simulates t_s + k T0 for each order, input period by input period.
  if (!s.analysis.error_ratio_orders.empty()) {
    const int k = *std::max_element(s.analysis.error_ratio_orders.begin(), s.analysis.error_ratio_orders.end());
    const double periods = (s.analysis.settle_time_sec + k * s.controller.base_period_sec) / s.timing.input_period_sec;
    if (periods > kMaxErrorRatioInputPeriods)
      source.Fail("analysis.error_ratio_orders",
                  fmt::format("needs (analysis.settle_time_sec + k controller.base_period_sec) / "
                              "timing.input_period_sec = {} input periods of simulation for k = {}, more than the "
                              "limit of {}",
                              CountText(periods), k, kMaxErrorRatioInputPeriods));
  }
  if (s.pipeline.arm_state_period_sec < 0) {
    s.pipeline.arm_state_period_sec = s.timing.input_period_sec;  // the default: every input period
  } else if (s.pipeline.arm_state_period_sec > 0 &&
             !Divides(s.timing.arm_period_sec, s.pipeline.arm_state_period_sec)) {
    source.Fail("pipeline.arm_state_period_sec",
                fmt::format("must be 0 (none) or a whole multiple of timing.arm_period_sec = {}",
                            FormatDouble(s.timing.arm_period_sec)));
  }
  CheckReach(s, &source);
  try {  // the arm's 1 ms loop must be sound with these parameters (arm/simulator.h)
    arm::CheckArmDesign(s.arm, s.timing.arm_period_sec);
  } catch (const UserError& e) {
    source.FailPlain(fmt::format("arm: {}", e.what()));
  }
  if (s.output.dir.empty()) s.output.dir = fmt::format("out/{}", s.name);

  ResolvedNode tree = Resolved(s);
  s.resolved_yaml = tree.Yaml();
  tree.Erase("output.dir");  // the hash: what the run computes, not where its files go
  s.resolved_hash = HashText(tree.Yaml());
  return s;
}

std::string ResolvedYaml(const Scenario& s, const std::string& output_dir, const std::string& header) {
  Scenario to = s;
  to.output.dir = output_dir;
  return header + Resolved(std::move(to)).Yaml();
}

Scenario LoadScenario(const std::string& file, const std::vector<std::string>& overrides) {
  YAML::Node root = LoadYamlFile(file);
  for (const auto& o : overrides) ApplyOverride(root, o, file);
  return ReadScenario(root, file);
}

}  // namespace mrvs::scenario
