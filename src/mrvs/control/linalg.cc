#include "mrvs/control/linalg.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <unsupported/Eigen/MatrixFunctions>

#include "mrvs/common/error.h"

namespace mrvs::control {

HeldInputResponse ExpWithInputIntegral(const MatrixXd& A, const MatrixXd& B, double t) {
  MRVS_CHECK(A.rows() == A.cols() && B.rows() == A.rows(), "ExpWithInputIntegral: shapes");
  MRVS_CHECK(t >= 0.0, "ExpWithInputIntegral: t must be non-negative");
  const Eigen::Index n = A.rows(), m = B.cols();
  MatrixXd big = MatrixXd::Zero(n + m, n + m);
  big.topLeftCorner(n, n) = A * t;
  big.topRightCorner(n, m) = B * t;
  const MatrixXd e = big.exp();
  return {e.topLeftCorner(n, n), e.topRightCorner(n, m)};
}

VectorXd PolynomialFromRoots(const std::vector<double>& roots) {
  VectorXd c = VectorXd::Zero(static_cast<Eigen::Index>(roots.size()) + 1);
  c[0] = 1.0;
  for (size_t i = 0; i < roots.size(); ++i) {
    // multiply by (x - r): c_new[k] = c[k] - r c[k-1]
    for (Eigen::Index k = static_cast<Eigen::Index>(i) + 1; k >= 1; --k) c[k] -= roots[i] * c[k - 1];
  }
  return c;
}

MatrixXd PolynomialOfMatrix(const VectorXd& coeffs, const MatrixXd& A) {
  MatrixXd p = MatrixXd::Zero(A.rows(), A.cols());
  for (Eigen::Index k = 0; k < coeffs.size(); ++k) {
    p = p * A;
    p.diagonal().array() += coeffs[k];
  }
  return p;
}

bool PlaceSingleInput(const MatrixXd& A, const VectorXd& b, const std::vector<double>& roots, RowVectorXd* K) {
  const Eigen::Index n = A.rows();
  MRVS_CHECK(static_cast<Eigen::Index>(roots.size()) == n, "PlaceSingleInput: one root per state");
  // Controllability matrix [b, A b, ..., A^{n-1} b], columns scaled to unit norm: Ackermann's formula
  // K = e_n^T Ctrb^{-1} p(A) only needs the last row of Ctrb^{-1}, which column scaling rescales.
  MatrixXd ctrb(n, n);
  VectorXd scale(n);
  VectorXd col = b;
  for (Eigen::Index k = 0; k < n; ++k) {
    scale[k] = col.norm();
    if (!(scale[k] > 0.0)) return false;
    ctrb.col(k) = col / scale[k];
    col = A * col;
  }
  Eigen::JacobiSVD<MatrixXd> svd(ctrb);
  const auto& sv = svd.singularValues();
  // Below 1e-13 relative, the pair is uncontrollable to working precision (double has 1e-16 and the
  // powers of A lose a few digits).
  if (!(sv[n - 1] > 1e-13 * sv[0])) return false;
  // q^T = e_n^T Ctrb_scaled^{-1}; the unscaled last row is q^T / scale[n-1].
  VectorXd en = VectorXd::Zero(n);
  en[n - 1] = 1.0;
  const VectorXd q = ctrb.transpose().colPivHouseholderQr().solve(en) / scale[n - 1];
  *K = q.transpose() * PolynomialOfMatrix(PolynomialFromRoots(roots), A);
  return true;
}

std::vector<std::complex<double>> SortedEigenvalues(const MatrixXd& A) {
  std::vector<std::complex<double>> ev;
  if (A.rows() == 0) return ev;
  Eigen::EigenSolver<MatrixXd> es(A, false);
  for (Eigen::Index i = 0; i < A.rows(); ++i) ev.push_back(es.eigenvalues()[i]);
  std::sort(ev.begin(), ev.end(),
            [](auto a, auto b) { return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag(); });
  return ev;
}

MatrixXd ComplementRows(const RowVectorXd& c) {
  const Eigen::Index n = c.size();
  MRVS_CHECK(n >= 1 && c.norm() > 0.0, "ComplementRows: c must be non-zero");
  if (c.tail(n - 1).isZero(0.0)) {
    MatrixXd W = MatrixXd::Zero(n - 1, n);
    W.rightCols(n - 1).setIdentity();
    return W;
  }
  Eigen::HouseholderQR<MatrixXd> qr(c.transpose());
  const MatrixXd Q = qr.householderQ() * MatrixXd::Identity(n, n);
  return Q.rightCols(n - 1).transpose();
}

double SpectralNorm(const MatrixXd& A) {
  if (A.size() == 0) return 0.0;
  Eigen::JacobiSVD<MatrixXd> svd(A);
  return svd.singularValues()[0];
}

}  // namespace mrvs::control
