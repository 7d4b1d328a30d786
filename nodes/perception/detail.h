// Small helpers shared by the perception algorithms (not part of their API).
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <utility>
#include <vector>

#include "messages/messages.h"

namespace graspflow::perception::detail {

inline Eigen::Vector3d at(const PointCloud& c, int i) {
  const auto& p = c.points[i];
  return {p[0], p[1], p[2]};
}

inline Vec3 arr(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// Principal axes of 2D points: (major, minor), unit.
inline std::pair<Eigen::Vector2d, Eigen::Vector2d> principal_axes_2d(
    const std::vector<Eigen::Vector2d>& q) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : q) mean += p;
  mean /= static_cast<double>(q.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : q) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
  return {es.eigenvectors().col(1), es.eigenvectors().col(0)};
}

// Mean and principal axes of cloud points: the eigen decomposition of their
// scatter matrix (sum of outer products about the mean; eigenvalues
// ascending, N times the variances).
struct Scatter {
  Eigen::Vector3d mean;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> axes;
};
inline Scatter scatter(const PointCloud& c, const std::vector<int>& pixels) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i : pixels) mean += at(c, i);
  mean /= static_cast<double>(pixels.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int i : pixels) cov += (at(c, i) - mean) * (at(c, i) - mean).transpose();
  return {mean, Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov)};
}

// The q-quantile of v (reorders v).
inline double quantile(std::vector<double>& v, double q) {
  auto it = v.begin() + static_cast<std::ptrdiff_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), it, v.end());
  return *it;
}

}  // namespace graspflow::perception::detail
