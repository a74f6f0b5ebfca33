#include "mrvs/control/observer.h"

#include <Eigen/LU>

#include "mrvs/common/error.h"
#include "mrvs/control/linalg.h"

namespace mrvs::control {

bool DesignGopinath(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::RowVectorXd& C,
                    const std::vector<double>& poles_z, GopinathObserver* out) {
  const Eigen::Index n = A.rows(), m = n - 1;
  MRVS_CHECK(n >= 2 && A.cols() == n && B.rows() == n && C.size() == n, "DesignGopinath: shapes");
  MRVS_CHECK(static_cast<Eigen::Index>(poles_z.size()) == m, "DesignGopinath: one pole per observer state");
  GopinathObserver o;
  o.W = ComplementRows(C);
  o.T.resize(n, n);
  o.T.row(0) = C;
  o.T.bottomRows(m) = o.W;
  o.T_inv = o.T.inverse();
  const MatrixXd Abar = o.T * A * o.T_inv;
  const MatrixXd Bbar = o.T * B;
  const double A11 = Abar(0, 0);
  const RowVectorXd A12 = Abar.block(0, 1, 1, m);
  const VectorXd A21 = Abar.block(1, 0, m, 1);
  const MatrixXd A22 = Abar.block(1, 1, m, m);
  // (A22, A12) is observable exactly when (A, C) is; place eig(A22 - L A12) on the dual pair.
  RowVectorXd Lt;
  if (!PlaceSingleInput(A22.transpose(), A12.transpose(), poles_z, &Lt)) return false;
  o.L = Lt.transpose();
  o.A_hat = A22 - o.L * A12;
  o.b_hat = o.A_hat * o.L + A21 - o.L * A11;
  o.J_hat = Bbar.bottomRows(m) - o.L * Bbar.topRows(1);
  MatrixXd zero_identity = MatrixXd::Zero(n, m);
  zero_identity.bottomRows(m).setIdentity();
  o.C_hat = o.T_inv * zero_identity;
  VectorXd one_l(n);
  one_l[0] = 1.0;
  one_l.tail(m) = o.L;
  o.d_hat = o.T_inv * one_l;
  o.poles_z = poles_z;
  *out = std::move(o);
  return true;
}

}  // namespace mrvs::control
