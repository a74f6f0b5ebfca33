#include "mrvs/scenario/loader.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "mrvs/arm/kinematics.h"
#include "mrvs/arm/simulator.h"
#include "mrvs/common/error.h"
#include "mrvs/common/format.h"
#include "mrvs/common/periods.h"
#include "mrvs/common/yaml_reader.h"
#include "mrvs/scenario/target.h"

namespace mrvs::scenario {

namespace {

using control::ControllerType;

// Limits that keep the memory and time of every app bounded whatever the file says (docs/SCENARIO.md,
// "Limits"); each lies far above the scenarios in config/.
constexpr size_t kMaxNameChars = 100;                  // name: the folder out/<name>
constexpr size_t kMaxOutputDirChars = 1024;            // output.dir
constexpr size_t kMaxFolderNameChars = 255;            // one folder name of output.dir (NAME_MAX)
constexpr double kMaxDurationSec = 3600.0;             // duration_sec
constexpr long kMaxArmSteps = 10000000;                // duration_sec / arm_period_sec, far below INT32_MAX
constexpr long kMaxInputsPerFrame = 50;                // N = Ty / Tu: the design's time grows steeply with N
constexpr double kMaxBasePeriodSec = 60.0;             // controller.base_period_sec
constexpr long kMaxNyquistOrder = 1000;                // T0 / (2 Ty): bounds the default Fig. 10 orders
constexpr size_t kMaxHarmonics = 50;                   // controller.harmonics: two model states each
constexpr size_t kMaxPoles = 1000;                     // each *_poles_rad_per_sec list
constexpr size_t kMaxTargetTerms = 100;                // target.terms: evaluated at every arm step
constexpr size_t kMaxDropFrames = 10000;               // faults.drop_frames: looked up at every frame
constexpr size_t kMaxErrorRatioOrders = 1000;          // analysis.error_ratio_orders
constexpr double kMaxSettleTimeSec = 3600.0;           // analysis.settle_time_sec
constexpr long kMaxErrorRatioInputPeriods = 10000000;  // one error-ratio run, (t_s + k T0) / Tu

// A count computed from periods in decimal seconds, e.g. 3600 / 0.0001: the nearest integer, for messages.
std::string CountText(double count) { return count < 1e15 ? std::to_string(std::llround(count)) : FormatDouble(count); }

// Each section is read whole, then validated by its struct (IsValid, in the struct's own words), and the
// first broken rule is reported at its key: "<file>: <section>.<field> = <value as written> <rule>". The
// loader itself adds only its limits and the rules across sections.
void ReadPlant(YamlMap m, control::PlantParams* p) {
  m.Required("kp", &p->kp);
  m.Required("kd", &p->kd);
  m.Optional("model", &p->model);
  m.Finish();
  if (ParamError e; !p->IsValid(&e)) m.Fail(e);
}

void ReadTiming(YamlMap m, control::TimingParams* t, ControllerType type) {
  m.Required("output_period_sec", &t->output_period_sec);
  m.Required("input_period_sec", &t->input_period_sec);
  m.Optional("arm_period_sec", &t->arm_period_sec);
  m.Optional("measurement_delay_sec", &t->measurement_delay_sec);
  m.Optional("mu", &t->mu);
  m.Optional("nu", &t->nu);
  m.Finish();
  auto* src = m.source();
  src->RecordDefault("timing.arm_period_sec", FormatDouble(t->arm_period_sec));
  if (ParamError e; !t->IsValid(&e)) m.Fail(e);
  // The ratios are bounded before they are rounded to integers.
  const double inputs_per_frame = t->output_period_sec / t->input_period_sec;
  if (!(inputs_per_frame < kMaxInputsPerFrame + 0.5))
    src->Fail("timing.input_period_sec",
              "gives N = output_period_sec / input_period_sec = " + CountText(inputs_per_frame) +
                  ", more than the limit of " + std::to_string(kMaxInputsPerFrame));
  const double steps_per_frame = t->output_period_sec / t->arm_period_sec;
  if (!(steps_per_frame < kMaxArmSteps + 0.5))
    src->Fail("timing.arm_period_sec", "gives output_period_sec / arm_period_sec = " + CountText(steps_per_frame) +
                                           " arm steps per frame, more than the limit of " +
                                           std::to_string(kMaxArmSteps));
  if (ParamError e; !t->IsValidFor(type, &e)) m.Fail(e);
}

ControllerType ParseControllerType(YamlMap& m, const std::string& s) {
  if (s == "single_rate") return ControllerType::kSingleRate;
  if (s == "multirate") return ControllerType::kMultirate;
  if (s == "multirate_feedback_repetitive") return ControllerType::kMultirateFeedbackRepetitive;
  if (s == "multirate_feedforward_repetitive") return ControllerType::kMultirateFeedforwardRepetitive;
  m.Fail("type",
         "must be one of: single_rate, multirate, multirate_feedback_repetitive, multirate_feedforward_repetitive");
}

void ReadController(YamlMap m, control::ControllerParams* c) {
  std::string type;
  m.Required("type", &type);
  c->type = ParseControllerType(m, type);
  m.Optional("harmonics", &c->harmonics);
  m.CheckLength("harmonics", c->harmonics.size(), kMaxHarmonics);
  m.Optional("include_constant", &c->include_constant);
  m.Optional("base_period_sec", &c->base_period_sec);
  m.Optional("switch_time_sec", &c->switch_time_sec);
  // Both take part in rules across sections, also when left at their defaults.
  m.source()->RecordDefault(m.PathOf("base_period_sec"), FormatDouble(c->base_period_sec));
  m.source()->RecordDefault(m.PathOf("switch_time_sec"), FormatDouble(c->switch_time_sec));
  for (const auto& [key, poles] : {std::pair{"regulator_poles_rad_per_sec", &c->regulator_poles_rad_per_sec},
                                   std::pair{"observer_poles_rad_per_sec", &c->observer_poles_rad_per_sec},
                                   std::pair{"estimator_poles_rad_per_sec", &c->estimator_poles_rad_per_sec}}) {
    m.Optional(key, poles);
    m.CheckLength(key, poles->size(), kMaxPoles);
  }
  m.Finish();
  if (ParamError e; !c->IsValid(&e)) m.Fail(e);
  m.CheckAtMost("base_period_sec", c->base_period_sec, kMaxBasePeriodSec);
}

void ReadArm(YamlMap m, arm::ArmParams* a) {
  m.Optional("link_lengths_m", &a->link_lengths_m);
  m.Optional("masses_kg", &a->masses_kg);
  m.Optional("com_m", &a->com_m);
  m.Optional("inertias_kgm2", &a->inertias_kgm2);
  m.Optional("rotor_inertias_kgm2", &a->rotor_inertias_kgm2);
  m.Optional("payload_kg", &a->payload_kg);
  m.Optional("viscous_friction_nms", &a->viscous_friction_nms);
  m.Optional("coulomb_friction_nm", &a->coulomb_friction_nm);
  m.Optional("coulomb_smoothing_rad_per_sec", &a->coulomb_smoothing_rad_per_sec);
  m.Optional("initial_joint_rad", &a->initial_joint_rad);
  m.Optional("nominal_inertia_scale", &a->nominal_inertia_scale);
  m.Optional("dob_enabled", &a->dob_enabled);
  m.Optional("dob_cutoff_rad_per_sec", &a->dob_cutoff_rad_per_sec);
  m.Optional("workspace_kp", &a->workspace_kp);
  m.Optional("workspace_kd", &a->workspace_kd);
  m.Optional("torque_limit_nm", &a->torque_limit_nm);
  m.Optional("min_manipulability", &a->min_manipulability);
  m.Optional("integrator_substeps", &a->integrator_substeps);
  m.Finish();
  if (ParamError e; !a->IsValid(&e)) m.Fail(e);
  // A run starts well away from the straight and folded arm, |det J| = l1 l2 |sin q2|: a rule of the
  // scenario, not of the arm, whose simulator takes any pose (damped near the singularity).
  const double manip = std::fabs(std::sin(a->initial_joint_rad[1]));
  if (manip < a->min_manipulability)
    m.Fail("initial_joint_rad",
           "is too close to a singular pose: |det J| / (l1 l2) = |sin q2| = " + FormatDouble(manip) +
               " < arm.min_manipulability = " + FormatDouble(a->min_manipulability));
}

void ReadCamera(YamlMap m, vision::CameraParams* c) {
  m.Optional("width_px", &c->width_px);
  m.Optional("height_px", &c->height_px);
  m.Optional("focal_px", &c->focal_px);
  m.Optional("principal_point_px", &c->principal_point_px);
  m.Optional("depth_m", &c->depth_m);
  m.Optional("noise_stddev", &c->noise_stddev);
  m.Optional("blur_sigma_px", &c->blur_sigma_px);
  m.Optional("light_gain", &c->light_gain);
  m.Optional("supersampling", &c->supersampling);
  m.Finish();
  if (ParamError e; !c->IsValid(&e)) m.Fail(e);
}

void ReadFeature(YamlMap m, vision::FeatureParams* f) {
  std::string backend = "opencv";
  if (m.Optional("backend", &backend)) {
    if (backend == "opencv")
      f->backend = vision::FeatureBackend::kOpenCv;
    else if (backend == "visp_dot2")
      f->backend = vision::FeatureBackend::kVispDot2;
    else
      m.Fail("backend", "must be one of: opencv, visp_dot2");
  }
  m.Optional("threshold", &f->threshold);
  m.Optional("min_area_px", &f->min_area_px);
  m.Optional("border_margin_px", &f->border_margin_px);
  m.Optional("min_contrast", &f->min_contrast);
  m.Finish();
  if (ParamError e; !f->IsValid(&e)) m.Fail(e);
}

void ReadTarget(YamlMap m, TargetParams* t) {
  std::string type;
  m.Required("type", &type);
  if (type == "circle")
    t->type = TargetType::kCircle;
  else if (type == "sine")
    t->type = TargetType::kSine;
  else if (type == "harmonics")
    t->type = TargetType::kHarmonics;
  else
    m.Fail("type", "must be one of: circle, harmonics, sine");
  m.Required("center_m", &t->center_m);
  m.Required("period_sec", &t->period_sec);
  m.CheckPositive("period_sec", t->period_sec);
  m.Optional("disc_radius_m", &t->disc_radius_m);
  m.CheckPositive("disc_radius_m", t->disc_radius_m);
  if (t->type == TargetType::kCircle) {
    m.Required("radius_m", &t->radius_m);
    m.CheckNonNegative("radius_m", t->radius_m);
    m.Optional("phase_rad", &t->phase_rad);
  } else if (t->type == TargetType::kSine) {
    m.Optional("order", &t->order);
    if (t->order < 1) m.Fail("order", "must be a positive integer");
    m.Required("amplitude_m", &t->amplitude_m);
    m.Optional("phase_rad", &t->sine_phase_rad);
  } else {
    const std::vector<YamlMap> terms = m.SectionList("terms", true);
    m.CheckLength("terms", terms.size(), kMaxTargetTerms);
    for (YamlMap h : terms) {
      HarmonicTerm term;
      h.Required("k", &term.k);
      if (term.k < 1) h.Fail("k", "must be a positive integer");
      h.Required("amplitude_m", &term.amplitude_m);
      h.Optional("phase_rad", &term.phase_rad);
      h.Finish();
      t->terms.push_back(term);
    }
    if (t->terms.empty()) m.Fail("terms", "must list at least one term");
  }
  m.Finish();
}

void ReadFaults(YamlMap m, FaultParams* f) {
  m.Optional("drop_frames", &f->drop_frames);
  m.CheckLength("drop_frames", f->drop_frames.size(), kMaxDropFrames);
  for (int i : f->drop_frames)
    if (i < 0) m.Fail("drop_frames", "must hold non-negative frame indices");
  m.Optional("drop_every", &f->drop_every);
  if (f->drop_every < 0 || f->drop_every == 1) m.Fail("drop_every", "must be 0 (none) or at least 2");
  m.Finish();
}

void ReadPipeline(YamlMap m, PipelineParams* p) {
  m.Optional("peer_timeout_sec", &p->peer_timeout_sec);
  m.CheckRange("peer_timeout_sec", p->peer_timeout_sec, 0.1, 600.0);
  m.Optional("retry_interval_sec", &p->retry_interval_sec);
  m.CheckRange("retry_interval_sec", p->retry_interval_sec, 0.001, 60.0);
  if (m.Optional("arm_state_period_sec", &p->arm_state_period_sec))
    m.CheckRange("arm_state_period_sec", p->arm_state_period_sec, 0.0, 3600.0);
  m.Finish();
}

void ReadAnalysis(YamlMap m, AnalysisParams* a) {
  if (m.Optional("error_ratio_orders", &a->error_ratio_orders) && a->error_ratio_orders.empty())
    m.Fail("error_ratio_orders", "must list at least one order");
  m.CheckLength("error_ratio_orders", a->error_ratio_orders.size(), kMaxErrorRatioOrders);
  for (int k : a->error_ratio_orders)
    if (k < 1) m.Fail("error_ratio_orders", "must hold positive integers");
  m.Optional("settle_time_sec", &a->settle_time_sec);
  m.CheckNonNegative("settle_time_sec", a->settle_time_sec);
  m.CheckAtMost("settle_time_sec", a->settle_time_sec, kMaxSettleTimeSec);
  m.Optional("frequency_points", &a->frequency_points);
  if (a->frequency_points < 2 || a->frequency_points > 100000) m.Fail("frequency_points", "must lie in [2, 100000]");
  m.Optional("min_frequency_hz", &a->min_frequency_hz);
  m.CheckPositive("min_frequency_hz", a->min_frequency_hz);
  m.Finish();
}

void ReadOutput(YamlMap m, OutputParams* o) {
  m.Optional("dir", &o->dir);
  const std::string rule = OutputDirRule(o->dir);
  if (!rule.empty()) m.Fail("dir", rule);
  m.Optional("video", &o->video);
  m.Optional("camera_video_width_px", &o->camera_video_width_px);
  if (o->camera_video_width_px != 0 && (o->camera_video_width_px < 16 || o->camera_video_width_px > 4096))
    m.Fail("camera_video_width_px", "must be 0 (the camera's width) or lie in [16, 4096]");
  m.Optional("plots", &o->plots);
  m.Optional("linear", &o->linear);
  m.Optional("report", &o->report);
  m.Finish();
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
      src->FailPlain("target path leaves the arm's well-conditioned reach: |p_WO| = " + FormatDouble(r) +
                     " m at t = " + FormatDouble(t) + " s, reach is [" + FormatDouble(r_min) + ", " +
                     FormatDouble(r_max) + "] m (arm.link_lengths_m, arm.min_manipulability)");
  }
}

}  // namespace

std::string OutputDirRule(const std::string& dir) {
  if (dir.size() > kMaxOutputDirChars)
    return "must be at most " + std::to_string(kMaxOutputDirChars) + " characters long";
  for (size_t begin = 0; begin < dir.size();) {
    const size_t slash = std::min(dir.find('/', begin), dir.size());
    if (slash - begin > kMaxFolderNameChars)
      return "must not hold a folder name longer than " + std::to_string(kMaxFolderNameChars) + " characters";
    begin = slash + 1;
  }
  return "";
}

std::string HashText(const std::string& text) {
  uint64_t h = 14695981039346656037ULL;  // FNV-1a 64 offset basis
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

Scenario ReadScenario(const YAML::Node& root, const std::string& file) {
  YamlSource source(file);
  YamlMap m(root, &source, "");
  Scenario s;
  s.file = file;
  m.Required("name", &s.name);
  if (s.name.size() > kMaxNameChars)
    m.Fail("name",
           "must be at most " + std::to_string(kMaxNameChars) + " characters long (it names the output folder)");
  const bool name_ok = !s.name.empty() && std::all_of(s.name.begin(), s.name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-';
  });
  if (!name_ok) m.Fail("name", "must use only letters, digits, '_', '-' and '.' (it names the output folder)");
  int seed = 1;
  m.Optional("seed", &seed);
  if (seed < 0) m.Fail("seed", "must be non-negative");
  s.seed = static_cast<uint64_t>(seed);
  m.Required("duration_sec", &s.duration_sec);
  m.CheckPositive("duration_sec", s.duration_sec);
  m.CheckAtMost("duration_sec", s.duration_sec, kMaxDurationSec);
  ReadPlant(m.Section("plant", true), &s.plant);
  const YamlMap controller = m.Section("controller", true);  // kept for its rule across sections
  ReadController(controller, &s.controller);
  ReadTiming(m.Section("timing", true), &s.timing, s.controller.type);
  s.plant.inner_loop_period_sec = s.timing.arm_period_sec;
  ReadArm(m.Section("arm", false), &s.arm);
  ReadCamera(m.Section("camera", false), &s.camera);
  ReadFeature(m.Section("feature", false), &s.feature);
  ReadTarget(m.Section("target", true), &s.target);
  ReadFaults(m.Section("faults", false), &s.faults);
  ReadPipeline(m.Section("pipeline", false), &s.pipeline);
  ReadAnalysis(m.Section("analysis", false), &s.analysis);
  ReadOutput(m.Section("output", false), &s.output);
  m.Finish();

  // Rules across sections. plant.kp/kd are eq. (26)'s gains, the gains of the arm's workspace loop
  // (arm.workspace_kp/kd, per axis) that the visual controller is designed on: one fact, given twice.
  for (const auto& [plant_key, plant_gain, arm_key, arm_gain] :
       {std::tuple{"plant.kp", s.plant.kp, "arm.workspace_kp", s.arm.workspace_kp},
        std::tuple{"plant.kd", s.plant.kd, "arm.workspace_kd", s.arm.workspace_kd}})
    if (arm_gain[0] != plant_gain || arm_gain[1] != plant_gain)
      source.Fail(plant_key, std::string("must equal both values of ") + arm_key + " = " +
                                 FormatList({arm_gain[0], arm_gain[1]}) +
                                 ": the visual controller is designed on the arm's workspace loop (eq. (26))");
  // The run's frame and arm-step counts are ints (frames <= arm steps).
  const double Ty = s.timing.output_period_sec;
  const double arm_steps = s.duration_sec / s.timing.arm_period_sec;
  if (!(arm_steps < kMaxArmSteps + 0.5))
    source.Fail("duration_sec", "gives duration_sec / timing.arm_period_sec = " + CountText(arm_steps) +
                                    " arm steps, more than the limit of " + std::to_string(kMaxArmSteps));
  if (!Divides(Ty, s.duration_sec))
    source.Fail("duration_sec", "must be a whole number of frames of timing.output_period_sec = " +
                                    source.Text("timing.output_period_sec"));
  const long frames = WholePeriods(s.duration_sec, Ty);
  for (int i : s.faults.drop_frames)
    if (i >= frames)
      source.Fail("faults.drop_frames",
                  "must hold frame indices below the number of frames duration_sec / "
                  "timing.output_period_sec = " +
                      std::to_string(frames));
  const double nyquist_order = s.controller.base_period_sec / (2.0 * Ty);  // k w0 < pi / Ty
  if (nyquist_order > kMaxNyquistOrder)
    source.Fail("controller.base_period_sec",
                "gives the Nyquist order base_period_sec / (2 timing.output_period_sec) = " +
                    FormatDouble(nyquist_order) + ", more than the limit of " + std::to_string(kMaxNyquistOrder));
  if (ParamError e; !s.controller.IsValidFor(s.timing, &e)) controller.Fail(e);
  // Only the feedforward controller switches: another one leaves switch_time_sec unused.
  if (s.controller.type == control::ControllerType::kMultirateFeedforwardRepetitive &&
      !(s.controller.switch_time_sec < s.duration_sec))  // >= 0: ControllerParams::IsValid
    source.Fail("controller.switch_time_sec",
                "must lie inside the run [0, duration_sec = " + source.Text("duration_sec") + ")");
  if (s.analysis.error_ratio_orders.empty()) {
    YAML::Node orders(YAML::NodeType::Sequence);  // for messages
    for (int k = 1; k < nyquist_order; ++k) {
      s.analysis.error_ratio_orders.push_back(k);
      orders.push_back(k);
    }
    source.RecordDefault("analysis.error_ratio_orders", NodeText(orders));
    source.Resolve("analysis.error_ratio_orders", ResolvedNode::List([&] {
                     std::vector<ResolvedNode> items;
                     for (int k : s.analysis.error_ratio_orders)
                       items.push_back(ResolvedNode::Scalar(std::to_string(k)));
                     return items;
                   }()));
  }
  for (int k : s.analysis.error_ratio_orders)
    if (k >= nyquist_order)
      source.Fail("analysis.error_ratio_orders",
                  "must lie below the Nyquist order of timing.output_period_sec: k < base_period_sec / (2 Ty) = " +
                      FormatDouble(nyquist_order) + " (k = " + std::to_string(k) + ")");
  // mrvs_analyze error-ratio simulates t_s + k T0 for each order, input period by input period.
  if (!s.analysis.error_ratio_orders.empty()) {
    const int k = *std::max_element(s.analysis.error_ratio_orders.begin(), s.analysis.error_ratio_orders.end());
    const double periods = (s.analysis.settle_time_sec + k * s.controller.base_period_sec) / s.timing.input_period_sec;
    if (periods > kMaxErrorRatioInputPeriods)
      source.Fail("analysis.error_ratio_orders",
                  "needs (analysis.settle_time_sec + k controller.base_period_sec) / timing.input_period_sec = " +
                      CountText(periods) + " input periods of simulation for k = " + std::to_string(k) +
                      ", more than the limit of " + std::to_string(kMaxErrorRatioInputPeriods));
  }
  if (s.pipeline.arm_state_period_sec < 0) {
    s.pipeline.arm_state_period_sec = s.timing.input_period_sec;  // the default: every input period
    source.Resolve("pipeline.arm_state_period_sec",
                   ResolvedNode::Scalar(FormatDouble(s.pipeline.arm_state_period_sec)));
  } else if (s.pipeline.arm_state_period_sec > 0 &&
             !Divides(s.timing.arm_period_sec, s.pipeline.arm_state_period_sec)) {
    source.Fail("pipeline.arm_state_period_sec", "must be 0 (none) or a whole multiple of timing.arm_period_sec = " +
                                                     FormatDouble(s.timing.arm_period_sec));
  }
  CheckReach(s, &source);
  try {  // the arm's 1 ms loop must be sound with these parameters (arm/simulator.h)
    arm::CheckArmDesign(s.arm, s.timing.arm_period_sec);
  } catch (const UserError& e) {
    source.FailPlain(std::string("arm: ") + e.what());
  }
  if (s.output.dir.empty()) {
    s.output.dir = "out/" + s.name;
    source.Resolve("output.dir", ResolvedNode::Text(s.output.dir));
  }

  const auto& tree = source.resolved();
  s.resolved_yaml = tree->Yaml();
  ResolvedNode what = tree->Clone();  // the hash: what the run computes, not where its files go
  what.Erase("output.dir");
  s.resolved_hash = HashText(what.Yaml());
  s.resolved_tree = tree;
  return s;
}

std::string ResolvedYaml(const Scenario& s, const std::string& output_dir, const std::string& header) {
  if (!s.resolved_tree) throw std::logic_error("ResolvedYaml: the scenario was not loaded");
  ResolvedNode tree = s.resolved_tree->Clone();
  tree.Child("output").Child("dir") = ResolvedNode::Text(output_dir);
  return header + tree.Yaml();
}

Scenario LoadScenario(const std::string& file, const std::vector<std::string>& overrides) {
  YAML::Node root = LoadYamlFile(file);
  for (const auto& o : overrides) ApplyOverride(root, o, file);
  return ReadScenario(root, file);
}

}  // namespace mrvs::scenario
