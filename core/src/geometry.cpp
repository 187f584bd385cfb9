#include "seisph/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace seisph {

double polygon_area(const std::vector<Vec>& poly) {
    if constexpr (kDim == 3) {  // a box given by its corners: its volume
        if (poly.empty()) return 0;
        Vec lo = poly[0], hi = poly[0];
        for (const auto& v : poly)
            for (int d = 0; d < kDim; ++d)
                lo[d] = std::min(lo[d], v[d]), hi[d] = std::max(hi[d], v[d]);
        return (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);
    }
    double a = 0;
    for (std::size_t i = 0, n = poly.size(); i < n; ++i) {
        const Vec& p = poly[i];
        const Vec& q = poly[(i + 1) % n];
        a += p[0] * q[1] - q[0] * p[1];
    }
    return 0.5 * a;
}

bool point_in_polygon(const Vec& p, const std::vector<Vec>& poly) {
    if constexpr (kDim == 3) {  // a box given by its corners: inside its bounding box
        if (poly.empty()) return false;
        Vec lo = poly[0], hi = poly[0];
        for (const auto& v : poly)
            for (int d = 0; d < kDim; ++d)
                lo[d] = std::min(lo[d], v[d]), hi[d] = std::max(hi[d], v[d]);
        for (int d = 0; d < kDim; ++d)
            if (!(p[d] > lo[d] && p[d] < hi[d])) return false;
        return true;
    }
    bool inside = false;
    for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
        const Vec& a = poly[i];
        const Vec& b = poly[j];
        if ((a[1] > p[1]) != (b[1] > p[1]) &&
            p[0] < (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1]) + a[0])
            inside = !inside;
    }
    return inside;
}

std::vector<Vec> slope_polygon(double height, double angle, double crest, double toe, double base,
                               double x0) {
    const double run = height / std::tan(angle);
    const double right = x0 + toe + run + crest;
    if (base > 0)
        return {
            {x0, 0.0},        {right, 0.0}, {right, base + height}, {x0 + toe + run, base + height},
            {x0 + toe, base}, {x0, base}};
    return {{x0 + toe, 0.0}, {right, 0.0}, {right, height}, {x0 + toe + run, height}};
}

std::array<long, kDim> lattice_index(const Vec& p, double dx) {
    std::array<long, kDim> k{};
    for (int d = 0; d < kDim; ++d) k[d] = static_cast<long>(std::floor(p[d] / dx));
    return k;
}

std::vector<Vec> fill_polygon(const std::vector<Vec>& poly, double dx) {
    std::vector<Vec> pts;
    if (poly.size() < 3) return pts;
    if constexpr (kDim == 3) {  // a box given by its corners: the cells of its bounding box
        Vec lo = poly[0], hi = poly[0];
        for (const auto& v : poly)
            for (int d = 0; d < kDim; ++d)
                lo[d] = std::min(lo[d], v[d]), hi[d] = std::max(hi[d], v[d]);
        const double eps = 1e-9 * dx;
        long a[3], b[3];
        for (int d = 0; d < 3; ++d)
            a[d] = static_cast<long>(std::floor((lo[d] + eps) / dx)),
            b[d] = static_cast<long>(std::ceil((hi[d] - eps) / dx));
        for (long k = a[2]; k < b[2]; ++k)
            for (long j = a[1]; j < b[1]; ++j)
                for (long i = a[0]; i < b[0]; ++i) {
                    Vec p{};
                    const long c[3] = {i, j, k};
                    for (int d = 0; d < kDim; ++d) p[d] = (c[d] + 0.5) * dx;
                    pts.push_back(p);
                }
        return pts;
    }
    Vec lo = poly[0], hi = poly[0];
    for (const auto& v : poly)
        for (int d = 0; d < 2; ++d) lo[d] = std::min(lo[d], v[d]), hi[d] = std::max(hi[d], v[d]);
    // A tiny tolerance keeps a rectangle [0, 1] with dx = 0.1 at exactly 10 columns
    // regardless of round-off in the bounds.
    const double eps = 1e-9 * dx;
    const long i0 = static_cast<long>(std::floor((lo[0] + eps) / dx)),
               i1 = static_cast<long>(std::ceil((hi[0] - eps) / dx));
    const long j0 = static_cast<long>(std::floor((lo[1] + eps) / dx)),
               j1 = static_cast<long>(std::ceil((hi[1] - eps) / dx));
    for (long j = j0; j < j1; ++j)
        for (long i = i0; i < i1; ++i) {
            Vec p{};
            p[0] = (i + 0.5) * dx, p[1] = (j + 0.5) * dx;
            if (point_in_polygon(p, poly)) pts.push_back(p);
        }
    return pts;
}

}  // namespace seisph
