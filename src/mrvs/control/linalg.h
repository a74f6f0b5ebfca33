#pragma once
// Small dense linear-algebra helpers of the control design: the exact input integral of a held input
// (block matrix exponential), single-input pole placement, polynomials of a matrix.
#include <complex>
#include <vector>

#include <Eigen/Core>

namespace mrvs::control {

using Eigen::MatrixXd;
using Eigen::RowVectorXd;
using Eigen::VectorXd;

/// Phi = e^{A t} and Gamma = int_0^t e^{A tau} dtau B, both from one matrix exponential:
///   exp([[A, B], [0, 0]] t) = [[Phi, Gamma], [0, I]]                       (Van Loan)
/// so Gamma is exact (no quadrature). t >= 0.
struct HeldInputResponse {
  MatrixXd Phi;
  MatrixXd Gamma;
};
HeldInputResponse ExpWithInputIntegral(const MatrixXd& A, const MatrixXd& B, double t);

/// Monic polynomial prod_i (x - r_i), coefficients highest power first (c[0] = 1).
VectorXd PolynomialFromRoots(const std::vector<double>& roots);
/// p(A) for coefficients highest power first (Horner).
MatrixXd PolynomialOfMatrix(const VectorXd& coeffs, const MatrixXd& A);

/// Ackermann's formula: the gain K (1 x n) with eig(A - b K) = roots (real, repetition allowed).
/// Returns false when (A, b) is not controllable to working precision (then K is left unchanged).
bool PlaceSingleInput(const MatrixXd& A, const VectorXd& b, const std::vector<double>& roots, RowVectorXd* K);

/// Eigenvalues of a real square matrix, sorted by (real, imaginary) part.
std::vector<std::complex<double>> SortedEigenvalues(const MatrixXd& A);

/// Orthonormal rows W ((n-1) x n) spanning the complement of the row vector c, so that [c; W] is
/// invertible. When c is a multiple of e_1^T, W is exactly [0 I].
MatrixXd ComplementRows(const RowVectorXd& c);

/// Spectral norm (largest singular value).
double SpectralNorm(const MatrixXd& A);

}  // namespace mrvs::control
