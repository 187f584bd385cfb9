#include "seisph/limit_equilibrium.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "seisph/errors.hpp"

namespace seisph {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double sq(double v) {
    return v * v;
}

// Length scale of the section, for tolerances that must not depend on the units' size.
double section_scale(const SlopeSection& s) {
    double span = s.surface.back().x - s.surface.front().x;
    for (const auto& p : s.surface) span = std::max(span, p.y - s.y_base);
    return std::max(span, 1e-12);
}

double distance_to_segment(double px, double py, const SectionPoint& a, const SectionPoint& b) {
    const double dx = b.x - a.x, dy = b.y - a.y;
    const double t =
        std::clamp(((px - a.x) * dx + (py - a.y) * dy) / (dx * dx + dy * dy), 0.0, 1.0);
    return std::hypot(px - (a.x + t * dx), py - (a.y + t * dy));
}

double distance_to_surface(const SlopeSection& s, double px, double py) {
    double d = kInf;
    for (std::size_t i = 0; i + 1 < s.surface.size(); ++i)
        d = std::min(d, distance_to_segment(px, py, s.surface[i], s.surface[i + 1]));
    return d;
}

// x of the points where the lower half of the circle (y <= yc) meets the surface polyline.
std::vector<double> lower_arc_crossings(const SlopeSection& s, const SlipCircle& c) {
    std::vector<double> xs;
    for (std::size_t i = 0; i + 1 < s.surface.size(); ++i) {
        const SectionPoint& p = s.surface[i];
        const double dx = s.surface[i + 1].x - p.x, dy = s.surface[i + 1].y - p.y;
        // |p + t d - centre|^2 = R^2 as a t^2 + 2 b t + k = 0.
        const double a = dx * dx + dy * dy;
        const double b = dx * (p.x - c.xc) + dy * (p.y - c.yc);
        const double k = sq(p.x - c.xc) + sq(p.y - c.yc) - c.R * c.R;
        const double disc = b * b - a * k;
        if (disc < 0) continue;
        for (double sign : {-1.0, 1.0}) {
            const double t = (-b + sign * std::sqrt(disc)) / a;
            if (t < -1e-12 || t > 1 + 1e-12) continue;
            if (p.y + t * dy > c.yc + 1e-12 * c.R) continue;  // upper half: not on the slip surface
            xs.push_back(p.x + t * dx);
        }
    }
    return xs;
}

struct Slice {
    double W, sin_a, cos_a, u_b, y_g;
};

}  // namespace

// ------------------------------------------------------------------ SlopeSection

SlopeSection SlopeSection::simple(double H, double beta, double gamma, double c, double phi,
                                  double foundation_depth, double toe_length, double crest_length) {
    if (!(H > 0) || !(beta > 0 && beta < std::numbers::pi / 2))
        throw InputError("SlopeSection::simple: need H > 0 and 0 < beta < 90 deg");
    if (toe_length <= 0) toe_length = 3 * H;
    if (crest_length <= 0) crest_length = 3 * H;
    const double face = H / std::tan(beta);
    SlopeSection s;
    s.surface = {{-toe_length, 0}, {0, 0}, {face, H}, {face + crest_length, H}};
    s.y_base = -foundation_depth;
    s.gamma = gamma, s.c = c, s.phi = phi;
    s.validate();
    return s;
}

void SlopeSection::validate() const {
    if (surface.size() < 2) throw InputError("slope section: the surface needs at least 2 points");
    for (std::size_t i = 0; i < surface.size(); ++i) {
        if (!std::isfinite(surface[i].x) || !std::isfinite(surface[i].y))
            throw InputError("slope section: surface point " + std::to_string(i) +
                             " is not finite");
        if (i > 0 && !(surface[i].x > surface[i - 1].x))
            throw InputError("slope section: surface x must increase strictly (point " +
                             std::to_string(i) + ")");
        if (surface[i].y < y_base)
            throw InputError("slope section: surface point " + std::to_string(i) +
                             " lies below the rigid base");
    }
    if (!(gamma > 0)) throw InputError("slope section: gamma must be > 0");
    if (!(c >= 0)) throw InputError("slope section: c must be >= 0");
    if (!(phi >= 0 && phi < std::numbers::pi / 2))
        throw InputError("slope section: phi must lie in [0, 90) deg");
    if (!(ru >= 0 && ru < 1)) throw InputError("slope section: ru must lie in [0, 1)");
}

double SlopeSection::surface_y(double x) const {
    if (x <= surface.front().x) return surface.front().y;
    if (x >= surface.back().x) return surface.back().y;
    const auto it = std::upper_bound(surface.begin(), surface.end(), x,
                                     [](double v, const SectionPoint& p) { return v < p.x; });
    const SectionPoint& b = *it;
    const SectionPoint& a = *(it - 1);
    return a.y + (b.y - a.y) * (x - a.x) / (b.x - a.x);
}

// Walk from the crest side's far end towards the toe side: the crest is the first vertex at
// the highest level, the toe the first vertex after it at the lowest level.
SectionPoint SlopeSection::crest() const {
    const double eps = 1e-9 * section_scale(*this);
    double ymax = -kInf;
    for (const auto& p : surface) ymax = std::max(ymax, p.y);
    const bool right = rises_to_the_right();
    const std::size_t n = surface.size();
    for (std::size_t k = 0; k < n; ++k) {
        const SectionPoint& p = surface[right ? k : n - 1 - k];
        if (p.y >= ymax - eps) return p;
    }
    return surface.back();
}

SectionPoint SlopeSection::toe() const {
    const double eps = 1e-9 * section_scale(*this);
    const SectionPoint top = crest();
    const bool right = rises_to_the_right();
    double ymin = kInf;
    for (const auto& p : surface)
        if (right ? p.x <= top.x : p.x >= top.x) ymin = std::min(ymin, p.y);
    const std::size_t n = surface.size();
    SectionPoint toe = surface[right ? 0 : n - 1];
    for (std::size_t k = 0; k < n; ++k) {
        const SectionPoint& p = surface[right ? k : n - 1 - k];
        if (right ? p.x > top.x : p.x < top.x) break;
        if (p.y <= ymin + eps) toe = p;  // the last such vertex before the crest
    }
    return toe;
}

// ------------------------------------------------------------------ Bishop, one circle

const char* circle_status_name(CircleStatus s) {
    switch (s) {
        case CircleStatus::ok:
            return "ok";
        case CircleStatus::no_slip_mass:
            return "no_slip_mass";
        case CircleStatus::below_base:
            return "below_base";
        case CircleStatus::no_driving:
            return "no_driving";
        case CircleStatus::small_m_alpha:
            return "small_m_alpha";
        case CircleStatus::not_converged:
            return "not_converged";
    }
    return "?";
}

BishopResult bishop_fs(const SlopeSection& slope, const SlipCircle& circle,
                       const BishopOptions& opt) {
    BishopResult res;
    res.circle = circle;
    const double xc = circle.xc, yc = circle.yc, R = circle.R;
    if (!(R > 0) || opt.n_slices < 1) return res;
    const double scale = section_scale(slope);
    const double tol_x = 1e-9 * scale;
    const auto arc_y = [&](double x) { return yc - std::sqrt(std::max(0.0, R * R - sq(x - xc))); };
    const auto excess = [&](double x) { return slope.surface_y(x) - arc_y(x); };

    // The slip mass is where the surface lies above the lower arc. Split the arc's span at
    // every crossing, then require exactly one run of "soil above the arc" closed by a
    // crossing at each end: a run ending at the polyline's end or at the arc's vertical
    // tangent is not closed by this circle, and two runs are two masses.
    const double lo = std::max(xc - R, slope.surface.front().x);
    const double hi = std::min(xc + R, slope.surface.back().x);
    if (!(hi - lo > tol_x)) return res;
    struct Cut {
        double x;
        bool crossing;
    };
    std::vector<Cut> cuts = {{lo, false}, {hi, false}};
    for (double x : lower_arc_crossings(slope, circle))
        if (x > lo - tol_x && x < hi + tol_x) cuts.push_back({std::clamp(x, lo, hi), true});
    std::sort(cuts.begin(), cuts.end(), [](const Cut& a, const Cut& b) { return a.x < b.x; });
    std::vector<Cut> merged;
    for (const Cut& c : cuts) {
        if (!merged.empty() && c.x - merged.back().x < tol_x)
            merged.back().crossing = merged.back().crossing || c.crossing;
        else
            merged.push_back(c);
    }
    struct Run {
        double xa, xb;
        bool closed;
    };
    std::vector<Run> runs;
    bool in_soil = false;
    for (std::size_t i = 0; i + 1 < merged.size(); ++i) {
        const bool soil = excess(0.5 * (merged[i].x + merged[i + 1].x)) > 1e-12 * scale;
        if (soil && !in_soil) runs.push_back({merged[i].x, 0, merged[i].crossing});
        if (!soil && in_soil) runs.back().closed = runs.back().closed && merged[i].crossing;
        if (soil) runs.back().xb = merged[i + 1].x;
        in_soil = soil;
    }
    if (in_soil) runs.back().closed = runs.back().closed && merged.back().crossing;

    // The arc's lowest point is at x = xc; elsewhere under soil it is higher, and the run's
    // ends lie on the surface, which validate() keeps above the base. Tangency is allowed.
    for (const Run& run : runs)
        if (xc > run.xa && xc < run.xb && yc - R < slope.y_base - tol_x) {
            res.status = CircleStatus::below_base;
            return res;
        }
    if (runs.size() != 1 || !runs[0].closed) return res;
    const double xa = runs[0].xa, xb = runs[0].xb;
    res.x_entry = xa, res.x_exit = xb;

    // Slices of equal width, properties at the slice's mid-line. alpha is the base angle,
    // positive where the base rises away from the toe (the driving side).
    const double dir = slope.rises_to_the_right() ? 1.0 : -1.0;
    const int n = opt.n_slices;
    const double b = (xb - xa) / n;
    std::vector<Slice> slices(n);
    double driving = 0;
    for (int i = 0; i < n; ++i) {
        const double x = xa + (i + 0.5) * b;
        const double top = slope.surface_y(x), bottom = arc_y(x);
        const double h = std::max(0.0, top - bottom);
        Slice& s = slices[i];
        s.W = slope.gamma * b * h;
        s.sin_a = dir * (x - xc) / R;
        s.cos_a = (yc - bottom) / R;
        s.u_b = slope.ru * slope.gamma * h * b;  // u = ru gamma h (Bishop & Morgenstern 1960)
        s.y_g = 0.5 * (top + bottom);
        // Moment of W about the centre, and of k_h W at the centroid (header convention), / R.
        driving += s.W * s.sin_a + opt.k_h * s.W * (yc - s.y_g) / R;
    }
    if (!(driving > 0)) {
        res.status = CircleStatus::no_driving;
        return res;
    }

    // Bishop (1955) simplified: m_alpha = cos a (1 + tan a tan phi / FS) = cos a + sin a tan phi /
    // FS.
    const double tan_phi = std::tan(slope.phi);
    const auto resisting = [&](double fs, double* m_neg_min) {
        double sum = 0;
        for (const Slice& s : slices) {
            const double m = s.cos_a + s.sin_a * tan_phi / fs;
            if (!(m > 0)) return -1.0;
            if (s.sin_a < 0) *m_neg_min = std::min(*m_neg_min, m);
            sum += (slope.c * b + (s.W - s.u_b) * tan_phi) / m;
        }
        return sum;
    };
    double fs = 1.0, m_neg_min = kInf;
    for (res.iterations = 1; res.iterations <= opt.max_iterations; ++res.iterations) {
        m_neg_min = kInf;
        const double r = resisting(fs, &m_neg_min);
        if (r < 0) {  // m_alpha <= 0 on some slice: FS would be meaningless
            res.status = CircleStatus::small_m_alpha;
            return res;
        }
        const double next = r / driving;
        const bool done = std::abs(next - fs) <= opt.tolerance * std::max(1.0, next);
        fs = next;
        if (done) break;
    }
    res.fs = fs;
    if (res.iterations > opt.max_iterations)
        res.status = CircleStatus::not_converged;
    else if (m_neg_min < opt.m_alpha_min)
        res.status = CircleStatus::small_m_alpha;
    else
        res.status = CircleStatus::ok;
    return res;
}

// ------------------------------------------------------------------ search

CircleSearch default_circle_search(const SlopeSection& slope) {
    const SectionPoint toe = slope.toe(), crest = slope.crest();
    const double H = std::max(crest.y - toe.y, 1e-9 * section_scale(slope));
    CircleSearch s;
    s.x_min = std::min(toe.x, crest.x) - H;
    s.x_max = std::max(toe.x, crest.x) + H;
    s.y_min = toe.y + 0.5 * H;
    s.y_max = crest.y + 4 * H;
    return s;
}

BishopResult bishop_search(const SlopeSection& slope, const BishopOptions& opt,
                           const CircleSearch& search) {
    slope.validate();
    if (search.nx < 1 || search.ny < 1 || search.n_radii < 1 || search.refinements < 0)
        throw InputError("circle search: need nx, ny, n_radii >= 1 and refinements >= 0");
    const SectionPoint toe = slope.toe();
    BishopResult best;
    double best_R_step = 0;
    const auto consider = [&](const SlipCircle& c, double R_step) {
        const BishopResult r = bishop_fs(slope, c, opt);
        if (r.ok() && (!best.ok() || r.fs < best.fs)) best = r, best_R_step = R_step;
    };

    double x0 = search.x_min, x1 = search.x_max, y0 = search.y_min, y1 = search.y_max;
    double R_window = kInf;  // half-width of the radius range around the best; all at first
    for (int level = 0; level <= search.refinements; ++level) {
        // nx = 1 (or ny = 1) searches the single column x = x_min (row y = y_min).
        const double hx = search.nx > 1 ? (x1 - x0) / (search.nx - 1) : 0;
        const double hy = search.ny > 1 ? (y1 - y0) / (search.ny - 1) : 0;
        const SlipCircle centre_of_best = best.circle;
        const bool have_best = best.ok();
        for (int j = 0; j < search.ny; ++j)
            for (int i = 0; i < search.nx; ++i) {
                const double xc = x0 + i * hx, yc = y0 + j * hy;
                // Radii from the circle that just reaches the surface to the deepest that
                // the base allows (or the toe circle, whose lowest point may lie outside the mass).
                const double R_toe = std::hypot(toe.x - xc, toe.y - yc);
                const double R_lo = distance_to_surface(slope, xc, yc);
                double R_hi = std::max(yc - slope.y_base, R_toe);
                double R_from = R_lo;
                if (have_best) {
                    R_from = std::max(R_lo, centre_of_best.R - R_window);
                    R_hi = std::min(R_hi, centre_of_best.R + R_window);
                }
                if (search.toe_circles) consider({xc, yc, R_toe}, 0);
                if (search.base_tangent_circles && yc > slope.y_base)
                    consider({xc, yc, yc - slope.y_base}, 0);
                if (!search.radius_sweep || !(R_hi > R_from)) continue;
                const double hR = (R_hi - R_from) / search.n_radii;
                for (int k = have_best ? 0 : 1; k <= search.n_radii; ++k)
                    consider({xc, yc, R_from + k * hR}, hR);
            }
        if (!best.ok()) break;
        // Zoom in: +-2 spacings around the best centre; the radius window follows the
        // radius spacing, but no narrower than the centre spacing, as moving the centre by
        // one spacing moves the best radius by up to about as much.
        const SlipCircle& c = best.circle;
        x0 = c.xc - 2 * hx, x1 = c.xc + 2 * hx;
        y0 = c.yc - 2 * hy, y1 = c.yc + 2 * hy;
        R_window = 2 * std::max({best_R_step, hx, hy});
    }
    return best;
}

BishopResult bishop_search(const SlopeSection& slope, const BishopOptions& opt) {
    return bishop_search(slope, opt, default_circle_search(slope));
}

double yield_coefficient(const SlopeSection& slope, const BishopOptions& opt,
                         const CircleSearch& search, double k_tolerance) {
    const auto fs_at = [&](double k) {
        BishopOptions o = opt;
        o.k_h = k;
        const BishopResult r = bishop_search(slope, o, search);
        if (!r.ok())
            throw NumericalError("yield_coefficient: no valid slip circle at k_h = " +
                                 std::to_string(k));
        return r.fs;
    };
    if (fs_at(0) <= 1) return 0;
    double k_lo = 0, k_hi = 0.25;
    while (fs_at(k_hi) > 1) {
        k_lo = k_hi, k_hi *= 2;
        if (k_hi > 64) throw NumericalError("yield_coefficient: FS > 1 up to k_h = 64");
    }
    // The searched minimum decreases with k_h (each circle's FS does), so bisection holds.
    while (k_hi - k_lo > k_tolerance) {
        const double k = 0.5 * (k_lo + k_hi);
        (fs_at(k) > 1 ? k_lo : k_hi) = k;
    }
    return 0.5 * (k_lo + k_hi);
}

double yield_coefficient(const SlopeSection& slope, const BishopOptions& opt, double k_tolerance) {
    return yield_coefficient(slope, opt, default_circle_search(slope), k_tolerance);
}

// ------------------------------------------------------------------ closed forms

double culmann_critical_height(double c, double gamma, double phi, double beta) {
    if (beta <= phi) return kInf;  // a planar wedge never slides: the slope stands at any height
    // Culmann (1866), as in Taylor (1948): H_c = (4c/gamma) sin(beta) cos(phi) / (1 - cos(beta -
    // phi)).
    return 4 * c / gamma * std::sin(beta) * std::cos(phi) / (1 - std::cos(beta - phi));
}

double infinite_slope_fs(double c, double gamma, double phi, double beta, double z) {
    // Taylor (1948): FS = c / (gamma z cos^2(beta) tan(beta)) + tan(phi) / tan(beta), dry.
    return c / (gamma * z * sq(std::cos(beta)) * std::tan(beta)) + std::tan(phi) / std::tan(beta);
}

}  // namespace seisph
