#pragma once
// Small fixed-size value types for geometry outside the hot loops.
#include <Eigen/Core>

namespace dem {

using Vec2 = Eigen::Vector2d;

}  // namespace dem
