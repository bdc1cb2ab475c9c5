#include "calibrate/polish.hpp"

#include <algorithm>
#include <cmath>

namespace dem::calibrate {

std::vector<std::vector<double>> difference_points(const std::vector<double>& x, double h) {
  std::vector<std::vector<double>> out;
  for (std::size_t j = 0; j < x.size(); ++j) {
    std::vector<double> p = x;
    p[j] = x[j] + h <= 1.0 ? x[j] + h : x[j] - h;
    out.push_back(p);
  }
  return out;
}

Eigen::VectorXd gauss_newton_step(const Eigen::MatrixXd& jacobian, const Eigen::VectorXd& residual,
                                  const Eigen::VectorXd& weights, double max_step) {
  const Eigen::VectorXd w = weights.cwiseSqrt();
  const Eigen::MatrixXd a = w.asDiagonal() * jacobian;
  const Eigen::VectorXd b = w.asDiagonal() * residual;
  Eigen::VectorXd s = a.completeOrthogonalDecomposition().solve(b);  // least squares, minimum norm
  const double largest = s.cwiseAbs().maxCoeff();
  if (largest > max_step) s *= max_step / largest;
  return s;
}

void broyden_update(Eigen::MatrixXd& jacobian, const Eigen::VectorXd& s, const Eigen::VectorXd& dy) {
  const double ss = s.squaredNorm();
  if (!(ss > 0)) return;
  jacobian += (dy - jacobian * s) * s.transpose() / ss;
}

}  // namespace dem::calibrate
