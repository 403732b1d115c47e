#pragma once
// Editable paths: splines through (or guided by) a few control points on the ground, resampled by
// arc length into the polyline path following takes (SynthOptions::path). Points are (x, z) in
// metres.
//   centripetal Catmull-Rom (Yuksel et al. 2011: alpha 0.5, no cusps or self-intersections within
//     a segment): passes through every control point; the end segments mirror their neighbour
//     (a phantom point reflected through the end point);
//   cubic Bezier: 3n + 1 control points, n segments, each from a point through two handles to the
//     next point.
#include <array>
#include <vector>

#include "segue/base/error.h"

namespace segue {

enum class SplineKind { CatmullRom, Bezier };

using GroundPoint = std::array<double, 2>;

// Points along the curve every `spacing` metres of arc length (the last point is the curve's end).
// Errors: fewer than 2 control points (Catmull-Rom), not 3n + 1 >= 4 (Bezier), spacing <= 0, or a
// curve longer than 100 km.
Result<std::vector<GroundPoint>> sample_spline(SplineKind kind, const std::vector<GroundPoint>& control, double spacing = 0.1);

}  // namespace segue
