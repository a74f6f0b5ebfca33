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
  io::Json rows = io::Json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    std::vector<double> r(static_cast<size_t>(m.cols()));
    for (Eigen::Index j = 0; j < m.cols(); ++j) r[static_cast<size_t>(j)] = m(i, j);
    rows.push_back(io::Json(r));
  }
  return rows;
}

io::Json VectorJson(const Eigen::VectorXd& v) { return io::Json(std::vector<double>(v.data(), v.data() + v.size())); }

io::Json PolesJson(const std::vector<std::complex<double>>& z, double Ty) {
  io::Json a = io::Json::array();
  for (const auto& p : z) {
    io::Json j = io::Json::object();
    j["re"] = p.real();
    j["im"] = p.imag();
    j["abs"] = std::abs(p);
    if (std::abs(p) > 0) {
      const std::complex<double> s = std::log(p) / Ty;
      j["s_re"] = s.real();
      j["s_im"] = s.imag();
    } else {  // a pole at z = 0 (delay state): s = -infinity
      j["s_re"] = nullptr;
      j["s_im"] = nullptr;
    }
    a.push_back(j);
  }
  return a;
}

io::Json ObserverJson(const control::GopinathObserver& o, double Ty) {
  io::Json j = io::Json::object();
  j["order"] = o.order();
  j["T"] = MatrixJson(o.T);
  j["W"] = MatrixJson(o.W);
  j["L"] = VectorJson(o.L);
  j["A_hat"] = MatrixJson(o.A_hat);
  j["b_hat"] = VectorJson(o.b_hat);
  j["J_hat"] = MatrixJson(o.J_hat);
  j["C_hat"] = MatrixJson(o.C_hat);
  j["d_hat"] = VectorJson(o.d_hat);
  j["requested_poles_z"] = io::Json(o.poles_z);
  j["poles"] = PolesJson(control::SortedEigenvalues(o.A_hat), Ty);
  return j;
}

io::Json DesignJson(const control::ObserverFeedbackDesign& d) {
  const double Ty = d.timing.output_period_sec;
  io::Json j = io::Json::object();
  j["name"] = d.name;
  j["N"] = d.N();
  j["M"] = d.timing.M();
  j["mu"] = io::Json(d.timing.mu);
  j["nu"] = io::Json(d.timing.nu);
  io::Json pre = io::Json::array();
  for (bool b : d.pre_slot) pre.push_back(b);
  j["pre_slots"] = pre;
  io::Json dist = io::Json::object();
  dist["constant"] = d.disturbance.constant;
  io::Json h = io::Json::array();
  for (int k : d.disturbance.harmonics) h.push_back(k);
  dist["harmonics"] = h;
  dist["base_period_sec"] = d.disturbance.base_period_sec;
  dist["A_cd"] = MatrixJson(d.disturbance.A());
  dist["c_cd"] = VectorJson(d.disturbance.c().transpose());
  j["disturbance_model"] = dist;
  io::Json aug = io::Json::object();
  aug["A_c"] = MatrixJson(d.augmented.A);
  aug["b_c"] = VectorJson(d.augmented.b);
  aug["c_c"] = VectorJson(d.augmented.c.transpose());
  j["augmented"] = aug;
  io::Json lifted = io::Json::object();
  lifted["A"] = MatrixJson(d.lifted.A);
  lifted["B"] = MatrixJson(d.lifted.B);
  lifted["C"] = VectorJson(d.lifted.C.transpose());
  io::Json at = io::Json::array(), bt = io::Json::array();
  for (const auto& m : d.lifted.A_tilde) at.push_back(MatrixJson(m));
  for (const auto& m : d.lifted.B_tilde) bt.push_back(MatrixJson(m));
  lifted["A_tilde"] = at;
  lifted["B_tilde"] = bt;
  j["lifted"] = lifted;
  j["F_p"] = MatrixJson(d.F_p);
  j["F_d"] = MatrixJson(d.F_d);
  if (d.single_rate) {
    j["Pi"] = MatrixJson(d.Pi);
    j["Gamma"] = VectorJson(d.Gamma.transpose());
  }
  j["regulator_requested_poles_z"] = io::Json(d.regulator_poles_z);
  const Eigen::MatrixXd Areg = d.lifted.A.topLeftCorner(d.np(), d.np()) + d.lifted.B.topRows(d.np()) * d.F_p;
  j["regulator_poles"] = PolesJson(control::SortedEigenvalues(Areg), Ty);
  j["observer"] = ObserverJson(d.observer, Ty);
  const control::LinearController& k = d.controller;
  io::Json c = io::Json::object();
  c["Ak"] = MatrixJson(k.Ak);
  c["Bk"] = VectorJson(k.Bk);
  c["Cu"] = MatrixJson(k.Cu);
  c["Du"] = VectorJson(k.Du);
  c["Co"] = MatrixJson(k.Co);
  c["Do"] = VectorJson(k.Do);
  j["controller"] = c;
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
