// Particle generation from simple geometry. Particles sit on one global lattice of spacing
// dx with centres at (i + 1/2) dx, so that bodies and boundary layers generated separately
// line up without gaps or overlaps.
#pragma once

#include <vector>

#include "seisph/types.hpp"

namespace seisph {

// 3D (for now): a body is an axis-aligned box, its "polygon" the box's eight corners; the
// functions below then take the box (its bounding box): polygon_area is its volume,
// point_in_polygon tests the open box, fill_polygon gives its lattice cells. slope_polygon and
// polygon bodies are 2D only (the config refuses them in 3D).

/// Signed area (counter-clockwise positive).
double polygon_area(const std::vector<Vec>& poly);
bool point_in_polygon(const Vec& p, const std::vector<Vec>& poly);
/// A simple slope (toe on the left): a base layer of `base` m under the whole model, level
/// ground of `toe` m at the toe, a face of `height` m at `angle` (radians) and a crest of
/// `crest` m, starting at x0. With base = 0 the model starts at the toe of the face.
std::vector<Vec> slope_polygon(double height, double angle, double crest, double toe, double base,
                               double x0 = 0);

/// Lattice points (cell centres) inside the polygon.
std::vector<Vec> fill_polygon(const std::vector<Vec>& poly, double dx);
/// Lattice index of a point (for overlap checks between bodies).
std::array<long, kDim> lattice_index(const Vec& p, double dx);

}  // namespace seisph
