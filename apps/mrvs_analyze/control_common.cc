#include "control_common.h"

#include <algorithm>
#include <cmath>

#include "mrvs/common/error.h"
#include "mrvs/control/linalg.h"

namespace mrvs::apps {

control::ControllerDesign DesignFor(const scenario::Scenario& s, const control::ControllerParams& controller) {
  try {
    return control::DesignController(s.plant, s.timing, controller);
  } catch (const UserError& e) {
    throw UserError(s.file + ": " + e.what());
  }
}

control::ControllerParams WithType(const scenario::Scenario& s, control::ControllerType type) {
  control::ControllerParams c = s.controller;
  c.type = type;
  return c;
}

io::Json MatrixJson(const Eigen::MatrixXd& m) {
  io::Json rows = io::Json::Array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    std::vector<double> r(static_cast<size_t>(m.cols()));
    for (Eigen::Index j = 0; j < m.cols(); ++j) r[static_cast<size_t>(j)] = m(i, j);
    rows.Push(io::Json::Numbers(r));
  }
  return rows;
}

io::Json VectorJson(const Eigen::VectorXd& v) {
  return io::Json::Numbers(std::vector<double>(v.data(), v.data() + v.size()));
}

io::Json PolesJson(const std::vector<std::complex<double>>& z, double Ty) {
  io::Json a = io::Json::Array();
  for (const auto& p : z) {
    io::Json j = io::Json::Object();
    j.Set("re", p.real()).Set("im", p.imag()).Set("abs", std::abs(p));
    if (std::abs(p) > 0) {
      const std::complex<double> s = std::log(p) / Ty;
      j.Set("s_re", s.real()).Set("s_im", s.imag());
    } else {
      j.Set("s_re", nullptr).Set("s_im", nullptr);  // a pole at z = 0 (delay state): s = -infinity
    }
    a.Push(j);
  }
  return a;
}

io::Json ObserverJson(const control::GopinathObserver& o, double Ty) {
  io::Json j = io::Json::Object();
  j.Set("order", o.order());
  j.Set("T", MatrixJson(o.T)).Set("W", MatrixJson(o.W)).Set("L", VectorJson(o.L));
  j.Set("A_hat", MatrixJson(o.A_hat)).Set("b_hat", VectorJson(o.b_hat)).Set("J_hat", MatrixJson(o.J_hat));
  j.Set("C_hat", MatrixJson(o.C_hat)).Set("d_hat", VectorJson(o.d_hat));
  j.Set("requested_poles_z", io::Json::Numbers(o.poles_z));
  j.Set("poles", PolesJson(control::SortedEigenvalues(o.A_hat), Ty));
  return j;
}

io::Json DesignJson(const control::ObserverFeedbackDesign& d) {
  const double Ty = d.timing.output_period_sec;
  io::Json j = io::Json::Object();
  j.Set("name", d.name);
  j.Set("N", d.N()).Set("M", d.timing.M());
  j.Set("mu", io::Json::Numbers(d.timing.mu)).Set("nu", io::Json::Numbers(d.timing.nu));
  io::Json pre = io::Json::Array();
  for (bool b : d.pre_slot) pre.Push(b);
  j.Set("pre_slots", pre);
  io::Json dist = io::Json::Object();
  dist.Set("constant", d.disturbance.constant);
  io::Json h = io::Json::Array();
  for (int k : d.disturbance.harmonics) h.Push(k);
  dist.Set("harmonics", h).Set("base_period_sec", d.disturbance.base_period_sec);
  dist.Set("A_cd", MatrixJson(d.disturbance.A())).Set("c_cd", VectorJson(d.disturbance.c().transpose()));
  j.Set("disturbance_model", dist);
  io::Json aug = io::Json::Object();
  aug.Set("A_c", MatrixJson(d.augmented.A))
      .Set("b_c", VectorJson(d.augmented.b))
      .Set("c_c", VectorJson(d.augmented.c.transpose()));
  j.Set("augmented", aug);
  io::Json lifted = io::Json::Object();
  lifted.Set("A", MatrixJson(d.lifted.A)).Set("B", MatrixJson(d.lifted.B)).Set("C", VectorJson(d.lifted.C.transpose()));
  io::Json at = io::Json::Array(), bt = io::Json::Array();
  for (const auto& m : d.lifted.A_tilde) at.Push(MatrixJson(m));
  for (const auto& m : d.lifted.B_tilde) bt.Push(MatrixJson(m));
  lifted.Set("A_tilde", at).Set("B_tilde", bt);
  j.Set("lifted", lifted);
  j.Set("F_p", MatrixJson(d.F_p)).Set("F_d", MatrixJson(d.F_d));
  if (d.single_rate) j.Set("Pi", MatrixJson(d.Pi)).Set("Gamma", VectorJson(d.Gamma.transpose()));
  j.Set("regulator_requested_poles_z", io::Json::Numbers(d.regulator_poles_z));
  const Eigen::MatrixXd Areg = d.lifted.A.topLeftCorner(d.np(), d.np()) + d.lifted.B.topRows(d.np()) * d.F_p;
  j.Set("regulator_poles", PolesJson(control::SortedEigenvalues(Areg), Ty));
  j.Set("observer", ObserverJson(d.observer, Ty));
  const control::LinearController& k = d.controller;
  io::Json c = io::Json::Object();
  c.Set("Ak", MatrixJson(k.Ak)).Set("Bk", VectorJson(k.Bk)).Set("Cu", MatrixJson(k.Cu)).Set("Du", VectorJson(k.Du));
  c.Set("Co", MatrixJson(k.Co)).Set("Do", VectorJson(k.Do));
  j.Set("controller", c);
  return j;
}

std::vector<double> FrequencyGrid(double f_min, double f_max, int points, const std::vector<double>& extra) {
  std::vector<double> f;
  for (int i = 0; i < points; ++i)
    f.push_back(i == points - 1 ? f_max : f_min * std::pow(f_max / f_min, static_cast<double>(i) / (points - 1)));
  for (double x : extra)
    if (x >= f_min && x <= f_max) f.push_back(x);
  std::sort(f.begin(), f.end());
  f.erase(std::unique(f.begin(), f.end(), [](double a, double b) { return std::fabs(a - b) <= 1e-12 * b; }), f.end());
  return f;
}

}  // namespace mrvs::apps
