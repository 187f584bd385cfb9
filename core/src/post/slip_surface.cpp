// The slip surfaces in the initial configuration: the lowest boundary of the sheared soil
// (max shear strain) and of the moved soil (displacement threshold), their distance and the
// overlap of the masses above them, and both against the critical Bishop circle.
#include <algorithm>
#include <cmath>
#include <map>
#include <ostream>
#include <string>
#include <unordered_map>
#include <vector>

#include "metric.hpp"
#include "seisph/case.hpp"
#include "seisph/motion.hpp"

namespace seisph::post {

namespace {


using Cell = std::pair<long, long>;
struct CellHash {
    std::size_t operator()(const Cell& c) const {
        return std::hash<long>()(c.first) * 1000003u ^ std::hash<long>()(c.second);
    }
};

// Initial-lattice cells of the soil particles: neighbours in the initial configuration.
std::unordered_map<Cell, std::size_t, CellHash> soil_lattice(const PostParticles& p, double dx) {
    std::unordered_map<Cell, std::size_t, CellHash> cells;
    for (std::size_t i = 0; i < p.size(); ++i)
        if (p.kind[i] == Kind::soil)
            cells.emplace(Cell{static_cast<long>(std::floor(p.pos0[0][i] / dx)),
                               static_cast<long>(std::floor(p.pos0[kDim - 1][i] / dx))},
                          i);
    return cells;
}

Cell cell_of(const PostParticles& p, std::size_t i, double dx) {
    return {static_cast<long>(std::floor(p.pos0[0][i] / dx)),
            static_cast<long>(std::floor(p.pos0[kDim - 1][i] / dx))};
}

// Maximum engineering shear strain from the displacement field, small strain:
// gamma_max = sqrt((e_xx - e_yy)^2 + 4 e_xy^2), with grad u fitted by least squares to the
// displacements of the (up to 8) lattice neighbours in the initial configuration.
std::vector<double> shear_strain_from_displacement(
    const PostParticles& p, double dx,
    const std::unordered_map<Cell, std::size_t, CellHash>& cells) {
    std::vector<double> g(p.size(), 0.0);
    const int up = kDim - 1;
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (p.kind[i] != Kind::soil) continue;
        const Cell ci = cell_of(p, i, dx);
        double A[2][2] = {}, B[2][2] = {};  // sum dX dX^T, sum du dX^T
        for (long di = -1; di <= 1; ++di)
            for (long dj = -1; dj <= 1; ++dj) {
                if (!di && !dj) continue;
                const auto it = cells.find({ci.first + di, ci.second + dj});
                if (it == cells.end()) continue;
                const std::size_t j = it->second;
                const double X[2] = {p.pos0[0][j] - p.pos0[0][i], p.pos0[up][j] - p.pos0[up][i]};
                const double U[2] = {p.u[0][j] - p.u[0][i], p.u[up][j] - p.u[up][i]};
                for (int a = 0; a < 2; ++a)
                    for (int b = 0; b < 2; ++b) A[a][b] += X[a] * X[b], B[a][b] += U[a] * X[b];
            }
        const double det = A[0][0] * A[1][1] - A[0][1] * A[1][0];
        if (!(std::abs(det) > 1e-6 * dx * dx * dx * dx)) continue;  // neighbours on a line
        const double inv[2][2] = {{A[1][1] / det, -A[0][1] / det}, {-A[1][0] / det, A[0][0] / det}};
        double G[2][2];
        for (int a = 0; a < 2; ++a)
            for (int b = 0; b < 2; ++b) G[a][b] = B[a][0] * inv[0][b] + B[a][1] * inv[1][b];
        const double exx = G[0][0], eyy = G[1][1], exy = 0.5 * (G[0][1] + G[1][0]);
        g[i] = std::sqrt((exx - eyy) * (exx - eyy) + 4 * exy * exy);
    }
    return g;
}

// The largest 8-connected group of flagged soil particles on the initial lattice, then per
// lattice column: without `ridge`, its lowest member (column centre, bottom of that
// particle's cell: the boundary of the region); with `ridge`, its member of largest ridge
// value (column centre, that particle's centre: the crest of the shear band).
SlipSurface lowest_boundary(const std::string& method, const PostParticles& p, double dx,
                            const std::vector<std::uint8_t>& flag,
                            const std::unordered_map<Cell, std::size_t, CellHash>& cells,
                            const std::vector<double>* ridge = nullptr) {
    SlipSurface s;
    s.method = method;
    std::vector<int> comp(p.size(), -1);
    std::vector<std::size_t> sizes;
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (!flag[i] || comp[i] >= 0) continue;
        const int id = static_cast<int>(sizes.size());
        std::size_t count = 0;
        std::vector<std::size_t> stack{i};
        comp[i] = id;
        while (!stack.empty()) {
            const std::size_t k = stack.back();
            stack.pop_back();
            ++count;
            const Cell ck = cell_of(p, k, dx);
            for (long di = -1; di <= 1; ++di)
                for (long dj = -1; dj <= 1; ++dj) {
                    const auto it = cells.find({ck.first + di, ck.second + dj});
                    if (it == cells.end() || !flag[it->second] || comp[it->second] >= 0) continue;
                    comp[it->second] = id;
                    stack.push_back(it->second);
                }
        }
        sizes.push_back(count);
    }
    if (sizes.empty()) return s;
    const int big = static_cast<int>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
    std::map<long, std::size_t> pick;  // column -> particle
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (comp[i] != big) continue;
        const long col = cell_of(p, i, dx).first;
        auto [it, fresh] = pick.try_emplace(col, i);
        const std::size_t j = it->second;
        if (fresh) continue;
        const bool better =
            ridge ? (*ridge)[i] > (*ridge)[j] ||
                        ((*ridge)[i] == (*ridge)[j] && p.pos0[kDim - 1][i] < p.pos0[kDim - 1][j])
                  : p.pos0[kDim - 1][i] < p.pos0[kDim - 1][j];
        if (better) it->second = i;
    }
    for (const auto& [col, i] : pick)
        s.x.push_back((col + 0.5) * dx),
            s.y.push_back(p.pos0[kDim - 1][i] - (ridge ? 0.0 : 0.5 * dx));
    return s;
}

// Soil particles above a polyline (in its columns, at or above its y there).
std::vector<std::uint8_t> mass_above(const PostParticles& p, double dx, const SlipSurface& s) {
    std::map<long, double> at;
    for (std::size_t k = 0; k < s.x.size(); ++k)
        at[static_cast<long>(std::floor(s.x[k] / dx))] = s.y[k];
    std::vector<std::uint8_t> m(p.size(), 0);
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (p.kind[i] != Kind::soil) continue;
        const auto it = at.find(cell_of(p, i, dx).first);
        m[i] = it != at.end() && p.pos0[kDim - 1][i] >= it->second;
    }
    return m;
}

double iou(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
    std::size_t both = 0, any = 0;
    for (std::size_t i = 0; i < a.size(); ++i) both += a[i] && b[i], any += a[i] || b[i];
    return any ? static_cast<double>(both) / static_cast<double>(any) : NAN;
}

}  // namespace

namespace {
void compute(const Inputs& x, [[maybe_unused]] Shared& sh, PostResult& r) {
    [[maybe_unused]] const auto& [c, p, monitors, base, le, sliding, input, shaken] = x;
    Json& m = r.metrics;
    // ---- slip surfaces (in the initial configuration)
    const double dx = c.dx;
    const auto cells = soil_lattice(p, dx);
    r.strain_field = p.has_eps_p ? "eps_p" : "shear_strain";
    r.shear_strain = p.has_eps_p ? p.eps_p : shear_strain_from_displacement(p, dx, cells);
    std::vector<double> soil_strain;
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (p.kind[i] != Kind::soil)
            r.shear_strain[i] = 0;
        else
            soil_strain.push_back(r.shear_strain[i]);
    }
    double p99 = 0;
    if (!soil_strain.empty()) {
        const std::size_t k =
            std::min(soil_strain.size() - 1, static_cast<std::size_t>(0.99 * soil_strain.size()));
        std::nth_element(soil_strain.begin(), soil_strain.begin() + static_cast<std::ptrdiff_t>(k),
                         soil_strain.end());
        p99 = soil_strain[k];
    }
    r.strain_threshold = c.post.slip_strain > 0 ? c.post.slip_strain : 0.5 * p99;
    const double thr = c.post.slip_threshold;
    r.sheared.assign(p.size(), 0);
    r.moved.assign(p.size(), 0);
    std::size_t& n_moved = sh.n_moved;
    double &umax_moved = sh.umax_moved, &usum_moved = sh.usum_moved;
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (p.kind[i] != Kind::soil) continue;
        r.sheared[i] = r.strain_threshold > 0 && r.shear_strain[i] >= r.strain_threshold;
        double u2 = 0;
        for (int d = 0; d < kDim; ++d) u2 += p.u[d][i] * p.u[d][i];
        r.moved[i] = u2 > thr * thr;
        if (r.moved[i])
            ++n_moved, umax_moved = std::max(umax_moved, std::sqrt(u2)),
                       usum_moved += std::sqrt(u2);
    }
    r.by_strain = lowest_boundary("max_shear_strain", p, dx, r.sheared, cells, &r.shear_strain);
    r.by_displacement = lowest_boundary("displacement", p, dx, r.moved, cells);
    {
        Json& s = m["slip_surface"];
        s["strain_field"] = r.strain_field;
        s["strain_threshold"] = r.strain_threshold;
        s["displacement_threshold_m"] = thr;
        s["points_max_shear_strain"] = r.by_strain.x.size();
        s["points_displacement"] = r.by_displacement.x.size();
        std::map<long, double> ya;
        for (std::size_t k = 0; k < r.by_strain.x.size(); ++k)
            ya[static_cast<long>(std::floor(r.by_strain.x[k] / dx))] = r.by_strain.y[k];
        double sum = 0, mx = 0, lo = INFINITY, hi = -INFINITY;
        std::size_t n = 0;
        for (std::size_t k = 0; k < r.by_displacement.x.size(); ++k) {
            const auto it = ya.find(static_cast<long>(std::floor(r.by_displacement.x[k] / dx)));
            if (it == ya.end()) continue;
            const double d = std::abs(it->second - r.by_displacement.y[k]);
            sum += d, mx = std::max(mx, d), ++n;
            lo = std::min(lo, r.by_displacement.x[k]), hi = std::max(hi, r.by_displacement.x[k]);
        }
        s["common_columns"] = n;
        s["common_x_m"] = n ? Json(Json::Array{lo, hi}) : Json();
        s["mean_vertical_distance_m"] = n ? Json(sum / static_cast<double>(n)) : Json();
        s["max_vertical_distance_m"] = n ? Json(mx) : Json();
        const auto mass_a = mass_above(p, dx, r.by_strain),
                   mass_b = mass_above(p, dx, r.by_displacement);
        s["iou"] = num(iou(mass_a, mass_b));
        if (le.applicable && !r.by_displacement.x.empty()) {
            // Against the critical Bishop circle: the arc under the displacement surface, and the
            // soil inside the circle (the Bishop slip mass) against the soil above that surface.
            const SlipCircle& cc = le.critical.circle;
            double bsum = 0;
            std::size_t bn = 0;
            for (std::size_t k = 0; k < r.by_displacement.x.size(); ++k) {
                const double x = r.by_displacement.x[k];
                if (x < le.critical.x_entry || x > le.critical.x_exit) continue;
                const double arc =
                    cc.yc - std::sqrt(std::max(0.0, cc.R * cc.R - (x - cc.xc) * (x - cc.xc)));
                bsum += std::abs(arc - r.by_displacement.y[k]), ++bn;
            }
            std::vector<std::uint8_t> inside(p.size(), 0);
            for (std::size_t i = 0; i < p.size(); ++i)
                inside[i] = p.kind[i] == Kind::soil &&
                            std::hypot(p.pos0[0][i] - cc.xc, p.pos0[kDim - 1][i] - cc.yc) < cc.R;
            s["bishop_mean_vertical_distance_m"] =
                bn ? Json(bsum / static_cast<double>(bn)) : Json();
            s["bishop_iou"] = num(iou(inside, mass_b));
        }
    }

}

void section(std::ostream& os, [[maybe_unused]] const Case& c, const PostResult& r) {
    [[maybe_unused]] const Json& m = r.metrics;
    const Json& s = *m.find("slip_surface");
    os << "\n## Slip surfaces\n\nBy maximum shear strain (" << r.strain_field
       << " >= " << fmt(r.strain_threshold) << ", " << r.by_strain.x.size()
       << " columns) and by displacement (|u| > " << fmt(c.post.slip_threshold) << " m, "
       << r.by_displacement.x.size()
       << " columns), in the initial configuration, over the largest connected region of each: "
          "per lattice column the particle of largest strain (the crest of the shear band), and "
          "the bottom of the lowest moved particle (slip_surface.csv, slip_surfaces.png).\n\n";
    os << "| overlap | value |\n|---|---|\n";
    os << "| common columns | " << fmt(metric(s, "common_columns"), "%.0f") << " |\n";
    os << "| mean vertical distance (m) | " << fmt(metric(s, "mean_vertical_distance_m")) << " |\n";
    os << "| max vertical distance (m) | " << fmt(metric(s, "max_vertical_distance_m")) << " |\n";
    os << "| IoU of the soil above each | " << fmt(metric(s, "iou")) << " |\n";
}
}  // namespace

const Metric slip_surface = {"slip_surface",
    "slip_surface.{strain_field, strain_threshold, displacement_threshold_m, points_*, common_*, *_vertical_distance_m, iou, bishop_*}",
    "particles/final.csv; the limit equilibrium (critical circle)", compute, nullptr, section};

}  // namespace seisph::post
