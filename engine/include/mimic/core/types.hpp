#pragma once
// core: the vocabulary every room shares: value types, errors, strategy parameters.
// Basic value types shared by the engine and every plugin.
#include <Eigen/Dense>
#include <vector>

namespace mimic {

using Vec3 = Eigen::Vector3d;
// #points by 3, one point per row, world units (the reference mesh's units).
using Points = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
// Triangles as vertex ids, #F by 3 (what Mesh::faces() returns).
using Triangles = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

// One candidate correspondence: target point `target` (index into the Target) is matched to
// mesh vertex `vertex`. `error` is the strategy's own score (E' for `ratio`, distance for
// `closest`); lower is better.
struct Pair {
  int target = -1;
  int vertex = -1;
  double error = 0.0;
};

// A soft positional constraint handed to a deformation strategy: pull `vertex` toward
// `position` with weight `weight` (dimensionless, relative to the strategy's own energy).
struct Constraint {
  int vertex = -1;
  Vec3 position = Vec3::Zero();
  double weight = 1.0;
};

}  // namespace mimic
