#include "tests/testing/jacobian_check.h"

#include <cmath>
#include <sstream>

namespace longmap::testing {

Eigen::MatrixXd NumericJacobian(const VectorFunction& f, const Eigen::VectorXd& x, double h) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd J(f0.size(), x.size());
  for (int i = 0; i < x.size(); ++i) {
    Eigen::VectorXd xp = x;
    Eigen::VectorXd xm = x;
    xp[i] += h;
    xm[i] -= h;
    J.col(i) = (f(xp) - f(xm)) / (2.0 * h);
  }
  return J;
}

::testing::AssertionResult JacobianMatches(const Eigen::MatrixXd& analytic,
                                           const VectorFunction& f, const Eigen::VectorXd& x,
                                           double abs_tol, double rel_tol, double h) {
  const Eigen::MatrixXd numeric = NumericJacobian(f, x, h);
  if (numeric.rows() != analytic.rows() || numeric.cols() != analytic.cols()) {
    return ::testing::AssertionFailure()
           << "Jacobian size " << analytic.rows() << "x" << analytic.cols() << ", numeric "
           << numeric.rows() << "x" << numeric.cols();
  }
  for (int r = 0; r < numeric.rows(); ++r) {
    for (int c = 0; c < numeric.cols(); ++c) {
      const double err = std::abs(analytic(r, c) - numeric(r, c));
      if (!(err <= abs_tol + rel_tol * std::abs(numeric(r, c)))) {
        std::ostringstream os;
        os << "Jacobian entry (" << r << ", " << c << "): analytic " << analytic(r, c)
           << ", numeric " << numeric(r, c) << "\nanalytic:\n"
           << analytic << "\nnumeric:\n"
           << numeric;
        return ::testing::AssertionFailure() << os.str();
      }
    }
  }
  return ::testing::AssertionSuccess();
}

}  // namespace longmap::testing
