#pragma once

// The one helper that checks analytic Jacobians against central differences (STYLE.md). A function
// f: R^n -> R^m is given as a callable filling Eigen::VectorXd; the analytic Jacobian is m x n.
// For manifold quantities pass a callable that applies the perturbation the Jacobian is defined
// for (e.g. x -> f(T * Exp(dx))), so the check tests the convention as well as the formula.

#include <functional>
#include <string>

#include <Eigen/Core>
#include <gtest/gtest.h>

namespace longmap::testing {

using VectorFunction = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;

// Central-difference Jacobian of f at x with step h per coordinate.
Eigen::MatrixXd NumericJacobian(const VectorFunction& f, const Eigen::VectorXd& x,
                                double h = 1e-6);

// Passes when every entry agrees: |analytic - numeric| <= abs_tol + rel_tol * |numeric|.
::testing::AssertionResult JacobianMatches(const Eigen::MatrixXd& analytic,
                                           const VectorFunction& f, const Eigen::VectorXd& x,
                                           double abs_tol = 1e-6, double rel_tol = 1e-5,
                                           double h = 1e-6);

}  // namespace longmap::testing
