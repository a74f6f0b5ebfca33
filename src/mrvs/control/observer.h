#pragma once
// Gopinath's reduced-order observer on the sampling points (paper eqs (15)-(16)).
//
// Plant: x[i+1] = A x[i] + B u[i], y[i] = C x[i] (n states, one output, N inputs).
// With T = [C; W] invertible (W: orthonormal complement of C), z = T x = [y; w] splits into the
// measured y and the unmeasured w = W x (n-1). Partition T A T^{-1} = [[A11, A12], [A21, A22]] and
// T B = [B1; B2]. The observer state v = w - L y is estimated by
//   v^[i+1] = A^ v^[i] + b^ y[i] + J^ u[i]                                                (15)
//   x^[i]   = C^ v^[i] + d^ y[i]                                                          (16)
//   A^ = A22 - L A12,  b^ = A^ L + A21 - L A11,  J^ = B2 - L B1,
//   C^ = T^{-1} [0; I],  d^ = T^{-1} [1; L],
// and the estimation error e_v = v^ - v obeys e_v[i+1] = A^ e_v[i], so x^ = x + C^ e_v       (18).
// L places the n-1 eigenvalues of A^ (single "output" A12: Ackermann's formula on the dual pair).
#include <vector>

#include <Eigen/Core>

namespace mrvs::control {

struct GopinathObserver {
  Eigen::MatrixXd T;  // [C; W], n x n
  Eigen::MatrixXd T_inv;
  Eigen::MatrixXd W;            // (n-1) x n
  Eigen::VectorXd L;            // n-1
  Eigen::MatrixXd A_hat;        // (n-1) x (n-1)
  Eigen::VectorXd b_hat;        // n-1
  Eigen::MatrixXd J_hat;        // (n-1) x N
  Eigen::MatrixXd C_hat;        // n x (n-1)
  Eigen::VectorXd d_hat;        // n
  std::vector<double> poles_z;  // the requested eigenvalues of A^

  int order() const { return static_cast<int>(A_hat.rows()); }
  /// x^ = C^ v^ + d^ y (16).
  Eigen::VectorXd Estimate(const Eigen::VectorXd& v_hat, double y) const { return C_hat * v_hat + d_hat * y; }
  /// The observer state whose estimate (16) is x_star in the unmeasured directions, with output y:
  /// v^ = W x_star - L y, so that x^ = T^{-1} [y; W x_star].
  Eigen::VectorXd StateFor(const Eigen::VectorXd& x_star, double y) const { return W * x_star - L * y; }
};

/// Designs (15)-(16) with eig(A^) = poles_z (n-1 real values inside the unit circle, repetition allowed).
/// Returns false when (A, C) is not observable to working precision.
bool DesignGopinath(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::RowVectorXd& C,
                    const std::vector<double>& poles_z, GopinathObserver* out);

}  // namespace mrvs::control
