#pragma once
// The Gauss-Newton polish: where a derivative-free local method stalls on the rough DEM
// objective (a parameter step of 0.3% can move a packing's strength by a few per cent, and the
// trust region shrinks into that noise), a linear model of the log properties over a step much
// larger than the noise lands closer. J = d log(property) / d x by forward differences of
// step h (one parallel batch), then minimum-norm steps that zero the weighted log residuals,
// with Broyden updates of J after each step.
#include <vector>

#include <Eigen/Dense>

namespace dem::calibrate {

struct PolishSettings {
  double difference_step = 0.05;  // h in normalised coordinates
  double max_step = 0.15;         // largest coordinate change of one Gauss-Newton step
  int failures = 4;               // stop after this many steps in a row without a better point (each halves the step)
};

// Forward-difference points x + h e_j (x - h e_j where x + h leaves [0, 1]).
std::vector<std::vector<double>> difference_points(const std::vector<double>& x, double h);

// The minimum-norm step s with J s = residual (rows weighted by sqrt(weight)), scaled down so
// that no coordinate moves more than max_step.
Eigen::VectorXd gauss_newton_step(const Eigen::MatrixXd& jacobian, const Eigen::VectorXd& residual,
                                  const Eigen::VectorXd& weights, double max_step);

// Broyden's rank-one update: the J that maps the step taken, s, to the change observed, dy.
void broyden_update(Eigen::MatrixXd& jacobian, const Eigen::VectorXd& s, const Eigen::VectorXd& dy);

}  // namespace dem::calibrate
