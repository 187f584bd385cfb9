#include "seisph/post.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <complex>
#include <cstdio>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <unordered_map>

#include "seisph/case.hpp"
#include "seisph/csv.hpp"
#include "seisph/engine.hpp"
#include "seisph/errors.hpp"
#include "seisph/geometry.hpp"
#include "seisph/intensity.hpp"
#include "seisph/newmark.hpp"
#include "seisph/output.hpp"
#include "seisph/plot.hpp"
#include "post/metric.hpp"

namespace seisph {

using post::fmt;
using post::metric;

namespace {
// The key of a threshold or thickness in summary.json ("0.1", "0.005").
std::string value_key(double v) {
    char key[32];
    std::snprintf(key, sizeof key, "%g", v);
    return key;
}

}  // namespace

Json run_metrics(const Engine& e) {
    return run_metrics(e.config(), post_particles(e));
}

Json run_metrics(const Case& c, const PostParticles& p) {
    double umax = 0, uxmax = 0, ymax = -INFINITY, ke = 0, vmax = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (p.kind[i] != Kind::soil) continue;
        double u2 = 0, v2 = 0;
        for (int d = 0; d < kDim; ++d) {
            const double u = p.u[d][i];
            u2 += u * u;
            v2 += p.vel[d][i] * p.vel[d][i];
        }
        umax = std::max(umax, std::sqrt(u2));
        uxmax = std::max(uxmax, std::abs(p.u[0][i]));
        ymax = std::max(ymax, p.pos[kDim - 1][i]);
        ke += 0.5 * p.mass[i] * v2;
        vmax = std::max(vmax, std::sqrt(v2));
    }
    // The front of the deposit: the end of the contiguous run of columns (width dx) holding at
    // least two particles, from the soil's leftmost column, allowing a one-column gap. A trail
    // of single particles thrown ahead of the mass does not count as run-out.
    double xmin = INFINITY;
    for (std::size_t i = 0; i < p.size(); ++i)
        if (p.kind[i] == Kind::soil) xmin = std::min(xmin, p.pos[0][i]);
    // A run of occupied columns with one-column gaps spans at most 2 n_soil columns: particles
    // beyond that cannot belong to it, and a far-flung one must not size the table.
    std::size_t n_soil = 0;
    for (std::size_t i = 0; i < p.size(); ++i) n_soil += p.kind[i] == Kind::soil;
    const double max_bins = 2.0 * static_cast<double>(n_soil) + 2.0;
    std::vector<int> occupied;
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (p.kind[i] != Kind::soil) continue;
        const double q = (p.pos[0][i] - xmin) / c.dx;
        if (!(q < max_bins)) continue;
        const auto col = static_cast<std::size_t>(q);
        if (col >= occupied.size()) occupied.resize(col + 1, 0);
        ++occupied[col];
    }
    std::size_t last = 0;
    for (std::size_t col = 0; col < occupied.size(); ++col) {
        if (occupied[col] >= 2)
            last = col;
        else if (col > last + 1)
            break;
    }
    // The far end of the deposit ("maximum run-out distance", Nguyen, Bui & Fukagawa 2015):
    // the same contiguous run of columns, counting any column that holds soil.
    std::size_t tip = 0;
    for (std::size_t col = 0; col < occupied.size(); ++col) {
        if (occupied[col] >= 1)
            tip = col;
        else if (col > tip + 1)
            break;
    }
    const double xfront = xmin + (last + 0.5) * c.dx;
    Json m = Json::object();
    m["runout_m"] =
        xfront + 0.5 * c.dx - c.post.runout_origin;  // front of the foremost particle's cell
    m["deposit_tip_m"] = xmin + (tip + 1.0) * c.dx - c.post.runout_origin;
    if (!c.post.front_thickness.empty()) {
        // Deposit thickness h(x) = soil area per unit length in bins of width b from the left
        // edge of the soil's leftmost cell (x_min - dx/2). For each thickness t, the front is
        // where h falls below t at the end of the contiguous run of bins (one thinner bin
        // allowed, as for runout_m), linearly interpolated between bin centres.
        const double b = c.post.front_bin > 0 ? c.post.front_bin : 4.0 * c.dx,
                     x0 = xmin - 0.5 * c.dx;
        std::vector<double> h;
        for (std::size_t i = 0; i < p.size(); ++i) {
            if (p.kind[i] != Kind::soil) continue;
            const double q = (p.pos[0][i] - x0) / b;
            if (!(q < max_bins)) continue;  // beyond any contiguous run, as above
            const auto k = static_cast<std::size_t>(q);
            if (k >= h.size()) h.resize(k + 1, 0.0);
            h[k] += c.dx * c.dx / b;  // 2D: each particle stands for dx^2 of soil
        }
        for (double t : c.post.front_thickness) {
            std::size_t lastk = h.size();  // none yet
            for (std::size_t k = 0; k < h.size(); ++k) {
                if (h[k] >= t)
                    lastk = k;
                else if (lastk == h.size() || k > lastk + 1)
                    break;
            }
            const std::string key = value_key(t);
            if (lastk == h.size()) {
                m["front_at_thickness_m"][key] = Json();
                continue;
            }
            const double next = lastk + 1 < h.size() ? h[lastk + 1] : 0.0;
            const double frac = (h[lastk] - t) / (h[lastk] - next);
            m["front_at_thickness_m"][key] = x0 + (lastk + 0.5 + frac) * b - c.post.runout_origin;
        }
    }
    m["max_displacement_m"] = umax;
    m["influence_range_m"] = uxmax;
    m["final_height_m"] = ymax + 0.5 * c.dx;  // top of the highest particle's cell
    m["max_velocity_m_s"] = vmax;
    m["kinetic_energy_J_per_m"] = ke;
    // Sliding volume (paper, Figures 8-9): the area of soil whose displacement exceeds each
    // threshold, times 1 m of slope length.
    for (double thr : c.post.thresholds) {
        std::size_t n = 0;
        for (std::size_t i = 0; i < p.size(); ++i) {
            if (p.kind[i] != Kind::soil) continue;
            double u2 = 0;
            for (int d = 0; d < kDim; ++d) u2 += std::pow(p.u[d][i], 2);
            n += u2 > thr * thr;
        }
        const std::string key = value_key(thr);
        m["sliding_volume_m3"][key] = static_cast<double>(n) * std::pow(c.dx, kDim);
    }
    if (c.post.failure_angle) {
        const double angle = failure_angle_deg(c, p);
        m["failure_angle_deg"] = std::isfinite(angle) ? Json(angle) : Json();
    }
    return m;
}

double failure_angle_deg(const Engine& e) {
    return failure_angle_deg(e.config(), post_particles(e));
}

double failure_angle_deg(const Case& c, const PostParticles& p) {
    // In the initial configuration: per row of particles, the first moved particle from the
    // static side (smallest x0) marks the failure line; a least-squares line through those
    // points over the middle 80 % of the height gives the angle to the horizontal.
    const double thr = c.post.moved_threshold > 0 ? c.post.moved_threshold : c.dx;
    std::map<long, std::pair<double, double>> rows;  // row -> (min x0 of moved, max x0 of static)
    double ylo = INFINITY, yhi = -INFINITY;
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (p.kind[i] != Kind::soil) continue;
        double u2 = 0;
        for (int d = 0; d < kDim; ++d) u2 += std::pow(p.pos[d][i] - p.pos0[d][i], 2);
        const double x0 = p.pos0[0][i], y0 = p.pos0[1][i];
        ylo = std::min(ylo, y0), yhi = std::max(yhi, y0);
        auto [it, fresh] =
            rows.try_emplace(static_cast<long>(std::floor(y0 / c.dx)), INFINITY, -INFINITY);
        if (std::sqrt(u2) > thr)
            it->second.first = std::min(it->second.first, x0);
        else
            it->second.second = std::max(it->second.second, x0);
    }
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int n = 0;
    for (const auto& [row, xs] : rows) {
        const double y = (row + 0.5) * c.dx;
        if (y < ylo + 0.1 * (yhi - ylo) || y > ylo + 0.9 * (yhi - ylo)) continue;
        if (!std::isfinite(xs.first) || !std::isfinite(xs.second)) continue;
        const double x = 0.5 * (xs.first + xs.second);  // between the last static and first moved
        sx += x, sy += y, sxx += x * x, sxy += x * y, ++n;
    }
    if (n < 3) return NAN;
    const double den = n * sxx - sx * sx;
    if (std::abs(den) < 1e-300) return 90.0;
    const double slope = (n * sxy - sx * sy) / den;
    return std::atan(std::abs(slope)) * 180.0 / std::numbers::pi;
}

Json primary_slip_metrics(const Case& c, const PostParticles& p) {
    Json j = Json::object();
    j["time_s"] = p.time;
    double vmax = 0, ylo = INFINITY, yhi = -INFINITY;
    std::vector<double> speed(p.size(), 0.0);
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (p.kind[i] != Kind::soil) continue;
        double v2 = 0;
        for (int d = 0; d < kDim; ++d) v2 += p.vel[d][i] * p.vel[d][i];
        speed[i] = std::sqrt(v2);
        vmax = std::max(vmax, speed[i]);
        ylo = std::min(ylo, p.pos[kDim - 1][i]), yhi = std::max(yhi, p.pos[kDim - 1][i]);
    }
    j["peak_speed_m_s"] = vmax;
    // Rows of the current configuration, each sorted by x.
    std::map<long, std::vector<std::size_t>> rows;
    for (std::size_t i = 0; i < p.size(); ++i)
        if (p.kind[i] == Kind::soil)
            rows[static_cast<long>(std::floor(p.pos[kDim - 1][i] / c.dx))].push_back(i);
    for (auto& [row, ids] : rows)
        std::sort(ids.begin(), ids.end(),
                  [&](std::size_t a, std::size_t b) { return p.pos[0][a] < p.pos[0][b]; });
    for (double thr : c.post.primary_slip_thresholds) {
        const std::string key = value_key(thr);
        const double vcut = thr * vmax;
        double sy = 0, sx = 0, syy = 0, sxy = 0;
        int n = 0;
        for (const auto& [row, ids] : rows) {
            const double y = (row + 0.5) * c.dx;
            if (y < ylo + 0.1 * (yhi - ylo) || y > ylo + 0.9 * (yhi - ylo)) continue;
            double x_rest = NAN, x_move = NAN;
            for (std::size_t i : ids) {
                if (speed[i] > vcut) {
                    x_move = p.pos[0][i];
                    break;
                }
                x_rest = p.pos[0][i];
            }
            if (!std::isfinite(x_rest) || !std::isfinite(x_move)) continue;
            const double x = 0.5 * (x_rest + x_move);
            sx += x, sy += y, syy += y * y, sxy += x * y, ++n;
        }
        j["rows"][key] = n;
        if (n < 3 || !(vmax > 0)) {
            j["angle_deg"][key] = Json();
            continue;
        }
        const double den = n * syy - sy * sy;
        const double b = std::abs(den) > 1e-300 ? (n * sxy - sx * sy) / den : 0.0;  // dx/dy
        j["angle_deg"][key] = std::atan2(1.0, std::abs(b)) * 180.0 / std::numbers::pi;
    }
    return j;
}

// ================================================================== particle data

PostParticles post_particles(const Engine& e) {
    const ParticleStore& ps = e.particles();
    const std::size_t n = ps.size();
    const FieldId fp = ps.require(field::pos), f0 = ps.require(field::pos0),
                  fr = e.displacement_reference(), fv = ps.require(field::vel),
                  fm = ps.require(field::mass), fs = ps.require(field::stress),
                  frho = ps.require(field::rho), fe = ps.find(field::eps_p);
    PostParticles p;
    p.time = e.time();
    p.has_eps_p = fe >= 0;
    p.kind.resize(n), p.group.resize(n), p.material.resize(n), p.mass.resize(n),
        p.density.resize(n);
    p.eps_p.assign(n, 0.0);
    for (int d = 0; d < kDim; ++d)
        p.pos[d].resize(n), p.pos0[d].resize(n), p.u[d].resize(n), p.vel[d].resize(n);
    for (auto& s : p.stress) s.resize(n);
    // Original-id order, as particles/final.csv: sums then run in the same order either way.
    std::vector<std::uint32_t> by_id(n);
    for (std::size_t i = 0; i < n; ++i) by_id[ps.id[i]] = static_cast<std::uint32_t>(i);
    for (std::size_t k = 0; k < n; ++k) {
        const std::uint32_t i = by_id[k];
        p.kind[k] = ps.kind[i];
        p.group[k] = e.group_name(i);
        p.material[k] = ps.kind[i] == Kind::soil ? ps.material[i] : -1;
        for (int d = 0; d < kDim; ++d) {
            p.pos[d][k] = ps.data(fp, d)[i];
            p.pos0[d][k] = ps.data(f0, d)[i];
            p.u[d][k] = ps.data(fp, d)[i] - ps.data(fr, d)[i];
            p.vel[d][k] = ps.data(fv, d)[i];
        }
        p.mass[k] = ps.data(fm)[i];
        p.density[k] = ps.data(frho)[i];
        for (int s = 0; s < 4; ++s) p.stress[s][k] = ps.data(fs, s)[i];
        if (fe >= 0) p.eps_p[k] = ps.data(fe)[i];
    }
    return p;
}

namespace {

}  // namespace


PostParticles read_particles_csv(const std::filesystem::path& file, const Case& c) {
    if (kDim != 2) throw InputError(file.string() + ": reading particles back is 2D only");
    const auto lines = csv::read_lines(file);
    const auto h = csv::header_columns(csv::split(lines[0]), file);
    const char* names[] = {"kind", "material", "x",       "y",   "x0",  "y0",  "ux",  "uy",
                           "vx",   "vy",       "density", "sxx", "syy", "szz", "sxy", "eps_p"};
    std::size_t col[16];
    for (int k = 0; k < 16; ++k) col[k] = csv::need_column(h, names[k], file);
    PostParticles p;
    const double vol = std::pow(c.dx, kDim);  // as the engine sets the mass
    for (std::size_t ln = 1; ln < lines.size(); ++ln) {
        if (lines[ln].empty()) continue;
        const auto f = csv::row_fields(lines[ln], h.size(), file, ln + 1);
        const std::string& kind = f[col[0]];
        Kind k = Kind::soil;
        bool known = false;
        for (Kind candidate : {Kind::soil, Kind::wall, Kind::fixity, Kind::free_field})
            if (kind == kind_name(candidate)) k = candidate, known = true;
        if (!known)
            throw InputError(file.string() + ":" + std::to_string(ln + 1) + ": kind \"" + kind +
                             "\" is not soil, wall, fixity or free_field");
        p.kind.push_back(k);
        p.group.push_back(f[col[1]]);
        int mat = -1;
        if (k == Kind::soil) {
            mat = c.material_index(f[col[1]]);
            if (mat < 0)
                throw InputError(file.string() + ":" + std::to_string(ln + 1) + ": material \"" +
                                 f[col[1]] + "\" is not a material of resolved.toml");
        }
        p.material.push_back(mat);
        double v[16];
        for (int j = 2; j < 16; ++j) v[j] = csv::number(f[col[j]], file, ln + 1, names[j]);
        for (int d = 0; d < 2; ++d) {
            p.pos[d].push_back(v[2 + d]);
            p.pos0[d].push_back(v[4 + d]);
            p.u[d].push_back(v[6 + d]);
            p.vel[d].push_back(v[8 + d]);
        }
        p.density.push_back(v[10]);
        for (int s = 0; s < 4; ++s) p.stress[s].push_back(v[11 + s]);
        p.eps_p.push_back(v[15]);
        p.has_eps_p = p.has_eps_p || v[15] != 0;
        p.mass.push_back(mat >= 0 ? c.materials[mat].density * vol : 0.0);
    }
    if (p.size() == 0) throw InputError(file.string() + ": no particles");
    return p;
}

std::vector<MonitorSeries> read_monitors_csv(const std::filesystem::path& file, const Case& c,
                                             MonitorSeries& base, MonitorSeries* sliding) {
    const auto lines = csv::read_lines(file);
    const auto h = csv::header_columns(csv::split(lines[0]), file);
    const char* names[] = {"time_s", "monitor", "x_m",    "y_m",     "ux_m",
                           "uy_m",   "vx_m_s",  "vy_m_s", "ax_m_s2", "ay_m_s2"};
    std::size_t col[10];
    for (int k = 0; k < 10; ++k) col[k] = csv::need_column(h, names[k], file);
    std::vector<MonitorSeries> mons;
    std::map<std::string, std::size_t> index;
    for (const auto& m : c.monitors) {
        index[m.name] = mons.size();
        mons.push_back({});
        mons.back().name = m.name;
    }
    base = MonitorSeries{};
    MonitorSeries sliding_read;
    for (std::size_t ln = 1; ln < lines.size(); ++ln) {
        if (lines[ln].empty()) continue;
        const auto f = csv::row_fields(lines[ln], h.size(), file, ln + 1);
        const std::string& name = f[col[1]];
        MonitorSeries* m = nullptr;
        if (name == "base_input")
            m = &base, base.name = name;
        else if (name == "sliding_mass")
            m = &sliding_read, sliding_read.name = name;
        else if (auto it = index.find(name); it != index.end())
            m = &mons[it->second];
        else
            throw InputError(file.string() + ":" + std::to_string(ln + 1) + ": monitor \"" + name +
                             "\" is not a monitor of resolved.toml");
        double v[10];
        for (int j = 0; j < 10; ++j)
            if (j != 1) v[j] = csv::number(f[col[j]], file, ln + 1, names[j]);
        m->t.push_back(v[0]), m->x.push_back(v[2]), m->y.push_back(v[3]), m->ux.push_back(v[4]);
        m->uy.push_back(v[5]), m->vx.push_back(v[6]), m->vy.push_back(v[7]), m->ax.push_back(v[8]);
        m->ay.push_back(v[9]);
    }
    if (sliding) *sliding = std::move(sliding_read);
    return mons;
}

motion::InputMotion read_input_motion_csv(const std::filesystem::path& file) {
    const auto lines = csv::read_lines(file);
    motion::InputMotion in;
    std::size_t ln = 0;
    const std::string tag = "# applied base acceleration, sampled ";
    if (ln < lines.size() && lines[ln].rfind(tag, 0) == 0) in.grid = lines[ln++].substr(tag.size());
    if (ln >= lines.size()) throw InputError(file.string() + ": no header line");
    const auto h = csv::header_columns(csv::split(lines[ln]), file);
    const char* names[] = {"time_s", "ax_m_s2", "ay_m_s2"};
    std::size_t col[3];
    for (int k = 0; k < 3; ++k) col[k] = csv::need_column(h, names[k], file);
    std::vector<double> t;
    for (++ln; ln < lines.size(); ++ln) {
        if (lines[ln].empty()) continue;
        const auto f = csv::row_fields(lines[ln], h.size(), file, ln + 1);
        t.push_back(csv::number(f[col[0]], file, ln + 1, names[0]));
        in.ax.push_back(csv::number(f[col[1]], file, ln + 1, names[1]));
        in.ay.push_back(csv::number(f[col[2]], file, ln + 1, names[2]));
    }
    if (t.size() < 2) throw InputError(file.string() + ": fewer than two samples");
    in.t0 = t.front();
    in.dt = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
    for (std::size_t k = 1; k < t.size(); ++k)
        if (!(std::abs(t[k] - t[k - 1] - in.dt) <= 1e-6 * in.dt))
            throw InputError(file.string() + ":" + std::to_string(k + 2) +
                             ": the time step is not uniform");
    return in;
}

std::vector<double> particle_quantity(const PostParticles& p, const std::string& name) {
    const std::size_t n = p.size();
    std::vector<double> q(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
        if (name == "displacement") {
            double s = 0;
            for (int d = 0; d < kDim; ++d) s += p.u[d][i] * p.u[d][i];
            q[i] = std::sqrt(s);
        } else if (name == "ux")
            q[i] = p.u[0][i];
        else if (name == "uy")
            q[i] = p.u[1][i];
        else if (name == "vx")
            q[i] = p.vel[0][i];
        else if (name == "vy")
            q[i] = p.vel[1][i];
        else if (name == "speed")
            q[i] = std::hypot(p.vel[0][i], p.vel[1][i]);
        else if (name == "density")
            q[i] = p.density[i];
        else if (name == "sxx")
            q[i] = p.stress[0][i];
        else if (name == "syy")
            q[i] = p.stress[1][i];
        else if (name == "szz")
            q[i] = p.stress[2][i];
        else if (name == "sxy")
            q[i] = p.stress[3][i];
        else if (name == "pressure")
            q[i] = -(p.stress[0][i] + p.stress[1][i] + p.stress[2][i]) / 3.0;
        else if (name == "eps_p")
            q[i] = p.eps_p[i];
    }
    return q;
}

// ================================================================== limit equilibrium of a slope

namespace {

// The upper outline of a polygon from its leftmost to its rightmost vertex, as a slope
// surface (x strictly increasing). Empty, with the reason, when there is none.
std::vector<SectionPoint> upper_outline(const std::vector<Vec>& poly, std::string& why) {
    const std::size_t n = poly.size();
    const int up = kDim - 1;
    double xmin = INFINITY, xmax = -INFINITY;
    for (const auto& v : poly) xmin = std::min(xmin, v[0]), xmax = std::max(xmax, v[0]);
    const double eps = 1e-9 * std::max(1.0, xmax - xmin);
    std::size_t a = n, b = n;  // the highest vertex at xmin, at xmax
    for (std::size_t i = 0; i < n; ++i) {
        if (std::abs(poly[i][0] - xmin) <= eps && (a == n || poly[i][up] > poly[a][up])) a = i;
        if (std::abs(poly[i][0] - xmax) <= eps && (b == n || poly[i][up] > poly[b][up])) b = i;
    }
    // Counter-clockwise, the upper chain runs from b to a; clockwise from a to b.
    const bool ccw = polygon_area(poly) > 0;
    std::vector<SectionPoint> chain;
    for (std::size_t i = ccw ? b : a;; i = (i + 1) % n) {
        chain.push_back({poly[i][0], poly[i][up]});
        if (i == (ccw ? a : b)) break;
    }
    if (ccw) std::reverse(chain.begin(), chain.end());
    for (std::size_t i = 1; i < chain.size(); ++i)
        if (!(chain[i].x > chain[i - 1].x + eps)) {
            why = "its upper outline has a vertical or overhanging part";
            return {};
        }
    int rises = 0, falls = 0;
    for (std::size_t i = 1; i < chain.size(); ++i)
        rises += chain[i].y > chain[i - 1].y + eps, falls += chain[i].y < chain[i - 1].y - eps;
    if (rises == 0 && falls == 0) {
        why = "its upper outline is level (no slope face)";
        return {};
    }
    if (rises > 0 && falls > 0) {
        why = "its upper outline rises and falls (not a single slope)";
        return {};
    }
    return chain;
}

}  // namespace

SlopeLimitEquilibrium slope_limit_equilibrium(const Case& c) {
    SlopeLimitEquilibrium le;
    const double g = std::abs(c.gravity[kDim - 1]);
    if (!(g > 0)) {
        le.reason = "no gravity";
        return le;
    }
    // The body of largest area whose upper outline is a slope.
    double best_area = 0;
    std::string reasons;
    for (const auto& b : c.bodies) {
        std::string why;
        const auto surface = upper_outline(b.polygon, why);
        if (surface.empty()) {
            reasons += (reasons.empty() ? "" : "; ") +
                       std::string("body ").append(b.name).append(": ").append(why);
            continue;
        }
        const int mat = c.material_index(b.material);
        const MaterialCase& m = c.materials[mat];
        const ParamValues* strength = nullptr;
        if (auto it = m.params.find("drucker_prager"); it != m.params.end()) strength = &it->second;
        for (const auto& [model, pv] : m.params)
            if (!strength && pv.has("friction_angle") && pv.has("cohesion")) strength = &pv;
        if (!strength || !strength->has("friction_angle") || !strength->has("cohesion")) {
            reasons += (reasons.empty() ? "" : "; ") +
                       std::string("body ").append(b.name).append(
                           ": its material has no friction_angle and cohesion "
                           "(no strength model, e.g. elastic only)");
            continue;
        }
        const double area = std::abs(polygon_area(b.polygon));
        if (area <= best_area) continue;
        best_area = area;
        SlopeSection s;
        s.surface = surface;
        s.y_base = INFINITY;
        for (const auto& v : b.polygon) s.y_base = std::min(s.y_base, v[kDim - 1]);
        s.gamma = m.density * g;
        s.c = strength->real("cohesion");
        s.phi = strength->real("friction_angle");  // declared in deg, held in rad
        le.section = s;
        le.body = b.name;
        le.applicable = true;
    }
    if (!le.applicable) {
        le.reason = reasons.empty() ? "no body" : reasons;
        return le;
    }
    const SlopeSection& s = le.section;
    const SectionPoint toe = s.toe(), crest = s.crest();
    le.height = crest.y - toe.y;
    le.angle_deg = std::atan2(le.height, std::abs(crest.x - toe.x)) * 180.0 / std::numbers::pi;
    try {
        s.validate();
        BishopOptions opt;
        le.critical = bishop_search(s, opt);
        if (!le.critical.ok()) {
            le.applicable = false;
            le.reason = "no valid slip circle found";
            return le;
        }
        le.culmann_height =
            culmann_critical_height(s.c, s.gamma, s.phi, le.angle_deg * std::numbers::pi / 180.0);
        le.k_h = c.post.seismic_coefficient;
        if (le.k_h > 0) {
            BishopOptions o = opt;
            o.k_h = le.k_h;
            le.pseudo = bishop_search(s, o);
        }
        le.k_y = le.critical.fs > 1 ? yield_coefficient(s, opt, 1e-4) : 0.0;
        if (le.k_y > 0) {
            BishopOptions o = opt;
            o.k_h = le.k_y;
            le.yield = bishop_search(s, o);
        }
    } catch (const std::exception& e) {
        le.applicable = false;
        le.reason = e.what();
    }
    return le;
}

std::vector<std::uint8_t> sliding_mass_members(
    const SlopeLimitEquilibrium& le, std::span<const Kind> kind_by_id,
    const std::array<std::vector<double>, kDim>& pos0_by_id) {
    std::vector<std::uint8_t> in(kind_by_id.size(), 0);
    if (!le.applicable || !(le.k_y > 0) || !le.yield.ok()) return {};
    const SlipCircle& cc = le.yield.circle;
    std::size_t n = 0;
    for (std::size_t i = 0; i < in.size(); ++i)
        n += in[i] = kind_by_id[i] == Kind::soil &&
                     std::hypot(pos0_by_id[0][i] - cc.xc, pos0_by_id[kDim - 1][i] - cc.yc) < cc.R;
    if (n == 0) return {};
    return in;
}

// ================================================================== files

namespace {


const char* unit_of_field(const std::string& f) {
    if (f == "displacement" || f == "ux" || f == "uy") return "m";
    if (f == "vx" || f == "vy" || f == "speed") return "m/s";
    if (f == "density") return "kg/m³";
    if (f == "eps_p") return "-";
    return "Pa";
}


std::string report_md(const Case& c, const PostResult& r, const std::string& status) {
    const Json& m = r.metrics;
    std::ostringstream os;
    os << "# " << c.name << "\n\nStatus: " << status << ". Displacement is measured from the "
       << "displacement reference (the end of a stage with reset_displacement, else the "
          "start).\n\n";
    os << "Damping by stage: " << stage_damping_text(c) << ".\n\n";
    os << "## Metrics\n\n| metric | value |\n|---|---|\n";
    os << "| max_displacement_m | " << fmt(metric(m, "max_displacement_m")) << " |\n";
    os << "| influence_range_m (max horizontal displacement) | "
       << fmt(metric(m, "influence_range_m")) << " |\n";
    os << "| runout_m | " << fmt(metric(m, "runout_m")) << " |\n";
    os << "| deposit_tip_m (far end of the deposit) | " << fmt(metric(m, "deposit_tip_m"))
       << " |\n";
    if (const Json* fr = m.find("front_at_thickness_m"))
        for (double t : c.post.front_thickness) {
            const std::string key = value_key(t);
            const Json* v = fr->find(key);
            os << "| front_at_thickness_m at " << key
               << " m (deposit front where it thins below that) | " << fmt(v ? v->number() : NAN)
               << " |\n";
        }
    os << "| final_height_m | " << fmt(metric(m, "final_height_m")) << " |\n";
    for (double thr : c.post.thresholds) {
        const std::string key = value_key(thr);
        const Json* sv = m.find("sliding_volume_m3");
        const Json* v = sv ? sv->find(key) : nullptr;
        os << "| sliding_volume_m3 at " << key << " m | " << fmt(v ? v->number() : NAN) << " |\n";
    }
    for (const post::Metric& pm : post::metrics())
        if (pm.table_rows) pm.table_rows(os, c, r);
    for (const post::Metric& pm : post::metrics())
        if (pm.section) pm.section(os, c, r);
    return os.str();
}

}  // namespace

void write_post_files(const std::filesystem::path& dir, const Case& c, const PostParticles& p,
                      const std::vector<MonitorSeries>& monitors, const MonitorSeries& base,
                      const PostResult& r, const std::string& status) {
    {
        csv::Writer w;
        w.row({"method", "x_m", "y_m"});
        for (const SlipSurface* s : {&r.by_strain, &r.by_displacement})
            for (std::size_t k = 0; k < s->x.size(); ++k)
                w.text(s->method).g(s->x[k], 9).g(s->y[k], 9).end();
        write_file_atomic(dir / "slip_surface.csv", w.str());
    }
    const int up = kDim - 1;
    std::vector<double> bx, by, bx0, by0;
    for (std::size_t i = 0; i < p.size(); ++i)
        if (p.kind[i] != Kind::soil)
            bx.push_back(p.pos[0][i]), by.push_back(p.pos[up][i]), bx0.push_back(p.pos0[0][i]),
                by0.push_back(p.pos0[up][i]);
    // Final state coloured by [output] png_field (the paper's Figure 6 for displacement).
    {
        const std::string& field_name = c.output.png_field;
        const auto q = particle_quantity(p, field_name);
        std::vector<double> sx, sy, sv;
        for (std::size_t i = 0; i < p.size(); ++i)
            if (p.kind[i] == Kind::soil)
                sx.push_back(p.pos[0][i]), sy.push_back(p.pos[up][i]), sv.push_back(q[i]);
        plot::ScatterSpec spec;
        char title[200];
        std::snprintf(title, sizeof title, "%s: %s at t = %.3g s", c.name.c_str(),
                      field_name.c_str(), p.time);
        spec.title = title;
        spec.field_label = field_name + " (" + unit_of_field(field_name) + ")";
        spec.marker_size_m = c.dx;
        plot::scatter_png((dir / ("final_" + field_name + ".png")).string(), sx, sy, sv, bx, by,
                          spec);
    }
    // Sliding mass at the slip threshold, final state (Figure 8).
    {
        std::vector<double> sx, sy, sv;
        for (std::size_t i = 0; i < p.size(); ++i)
            if (p.kind[i] == Kind::soil)
                sx.push_back(p.pos[0][i]), sy.push_back(p.pos[up][i]),
                    sv.push_back(r.moved[i] ? 1.0 : 0.0);
        plot::ScatterSpec spec;
        char thr[32], title[200];
        std::snprintf(thr, sizeof thr, "%g", c.post.slip_threshold);
        std::snprintf(title, sizeof title, "%s: sliding mass (|u| > %s m) at t = %.3g s",
                      c.name.c_str(), thr, p.time);
        spec.title = title;
        spec.field_label = "displacement";
        spec.categories = {{std::string("≤ ").append(thr).append(" m"), {120, 160, 200}},
                           {std::string("> ").append(thr).append(" m (sliding)"), {230, 120, 20}}};
        spec.marker_size_m = c.dx;
        plot::scatter_png((dir / ("sliding_mass_" + std::string(thr) + "m.png")).string(), sx, sy,
                          sv, bx, by, spec);
    }
    // Slip surfaces over the shear strain, initial configuration (Figure 7), with the critical
    // Bishop circle of a slope case.
    {
        std::vector<double> sx, sy, sv;
        for (std::size_t i = 0; i < p.size(); ++i)
            if (p.kind[i] == Kind::soil)
                sx.push_back(p.pos0[0][i]), sy.push_back(p.pos0[up][i]),
                    sv.push_back(r.shear_strain[i]);
        plot::ScatterSpec spec;
        char title[200];
        std::snprintf(title, sizeof title, "%s: potential slip surfaces (initial configuration)",
                      c.name.c_str());
        spec.title = title;
        spec.field_label =
            r.strain_field == "eps_p" ? "plastic shear strain εₚ" : "max shear strain (from u)";
        spec.marker_size_m = c.dx;
        spec.vmin = 0;
        // The colour scale tops at the 99th percentile's double: a few outliers do not wash it out.
        if (r.strain_threshold > 0) spec.vmax = 4 * r.strain_threshold;
        plot::Overlay a;
        a.label = "max shear strain";
        a.x = r.by_strain.x, a.y = r.by_strain.y;
        a.colour = {214, 39, 40};
        plot::Overlay b;
        char lb[64];
        std::snprintf(lb, sizeof lb, "displacement > %g m", c.post.slip_threshold);
        b.label = lb;
        b.x = r.by_displacement.x, b.y = r.by_displacement.y;
        b.colour = {23, 190, 207};
        b.dashed = true;
        spec.overlays = {a, b};
        if (r.le.applicable) {
            plot::Overlay circ;
            char lc[64];
            std::snprintf(lc, sizeof lc, "Bishop critical circle, FS %.3g", r.le.critical.fs);
            circ.label = lc;
            circ.colour = {255, 0, 255};
            const SlipCircle& cc = r.le.critical.circle;
            for (int k = 0; k <= 200; ++k) {
                const double x = r.le.critical.x_entry +
                                 (r.le.critical.x_exit - r.le.critical.x_entry) * k / 200.0;
                circ.x.push_back(x);
                circ.y.push_back(cc.yc -
                                 std::sqrt(std::max(0.0, cc.R * cc.R - (x - cc.xc) * (x - cc.xc))));
            }
            spec.overlays.push_back(circ);
        }
        plot::scatter_png((dir / "slip_surfaces.png").string(), sx, sy, sv, bx0, by0, spec);
    }
    const bool shaken = !base.t.empty();
    if (!monitors.empty()) {
        // The component the monitors move most in: horizontal for a shaken slope, vertical for
        // a cantilever or a settling column.
        double peak[2] = {0, 0};
        for (const auto& m : monitors)
            for (std::size_t k = 0; k < m.t.size(); ++k)
                peak[0] = std::max(peak[0], std::abs(m.vx[k])),
                peak[1] = std::max(peak[1], std::abs(m.vy[k]));
        const bool vertical = peak[1] > peak[0];
        std::vector<std::pair<std::string, std::vector<plot::Series>>> panels(3);
        if (vertical)
            panels[0].first = "uy (m)", panels[1].first = "vy (m/s)", panels[2].first = "ay (m/s²)";
        else
            panels[0].first = "ux (m)", panels[1].first = "vx (m/s)", panels[2].first = "ax (m/s²)";
        std::vector<const MonitorSeries*> all;
        for (const auto& m : monitors) all.push_back(&m);
        if (shaken) all.push_back(&base);
        for (const MonitorSeries* mp : all) {
            const MonitorSeries& m = *mp;
            panels[0].second.push_back({m.name, m.t, vertical ? m.uy : m.ux});
            panels[1].second.push_back({m.name, m.t, vertical ? m.vy : m.vx});
            panels[2].second.push_back({m.name, m.t, vertical ? m.ay : m.ax});
        }
        plot::LineSpec ls;
        ls.title =
            c.name + ": monitor time histories (" + (vertical ? "vertical" : "horizontal") + ")";
        ls.x_label = "time (s)";
        ls.height = 900;
        plot::panels_png((dir / "monitors.png").string(), panels, ls);
    }
    if (const auto& sp = r.spectra; sp.sa.size() > 1 || (!sp.sa.empty() && !sp.periods.empty())) {
        // Input against monitor spectra, and their ratio: the amplification the slope adds.
        std::vector<std::pair<std::string, std::vector<plot::Series>>> panels(sp.sa.size() > 1 ? 2
                                                                                               : 1);
        panels[0].first = "Sa (m/s²), 5 %";
        for (std::size_t k = 0; k < sp.sa.size(); ++k)
            panels[0].second.push_back({sp.names[k], sp.periods, sp.sa[k]});
        if (sp.sa.size() > 1) {
            panels[1].first = "Sa / Sa(input)";
            for (std::size_t k = 1; k < sp.sa.size(); ++k) {
                std::vector<double> ratio(sp.periods.size());
                for (std::size_t j = 0; j < ratio.size(); ++j)
                    ratio[j] = sp.sa[0][j] > 0 ? sp.sa[k][j] / sp.sa[0][j] : NAN;
                panels[1].second.push_back({sp.names[k], sp.periods, ratio, plot::palette(k)});
            }
        }
        plot::LineSpec ls;
        ls.title = c.name + ": pseudo-acceleration response spectra (5 % damping)";
        ls.x_label = "period (s)";
        ls.log_x = true;
        ls.height = 800;
        plot::panels_png((dir / "spectra.png").string(), panels, ls);
        // The Husid plot: the Arias intensity's build-up at the input and every monitor.
        std::vector<plot::Series> husid;
        for (std::size_t k = 0; k < sp.husid.size(); ++k) {
            std::vector<double> t(sp.husid[k].size());
            for (std::size_t j = 0; j < t.size(); ++j)
                t[j] = sp.t0[k] + static_cast<double>(j) * sp.dt[k];
            husid.push_back({sp.names[k], t, sp.husid[k]});
        }
        plot::LineSpec hs;
        hs.title = c.name + ": Arias intensity build-up (Husid)";
        hs.x_label = "time (s)";
        hs.y_label = "Arias intensity (m/s)";
        plot::line_png((dir / "arias.png").string(), husid, hs);
    }
    if (const auto& o = r.origin; !o.t.empty() && !o.a_in.empty()) {
        // Where the displacement comes from: the input against +-a_y; the mass's displacement
        // beside the rigid and decoupled blocks'; the Husid curve beside the displacement, both
        // as fractions of their final values.
        std::vector<double> tin(o.a_in.size());
        for (std::size_t k = 0; k < tin.size(); ++k) tin[k] = o.t0 + static_cast<double>(k) * o.dt;
        const std::vector<double> span{tin.front(), tin.back()};
        std::vector<std::pair<std::string, std::vector<plot::Series>>> panels(3);
        panels[0].first = "base ax (m/s²)";
        panels[0].second.push_back({"input", tin, o.a_in});
        panels[0].second.push_back({"+a_y", span, {o.a_y, o.a_y}, {214, 39, 40}});
        panels[0].second.push_back({"-a_y", span, {-o.a_y, -o.a_y}, {214, 39, 40}});
        panels[1].first = "displacement (m)";
        panels[1].second.push_back({"SPH sliding mass (mean)", o.t, o.d_sph});
        if (o.rigid.size() == tin.size())
            panels[1].second.push_back({"rigid Newmark", tin, o.rigid});
        if (o.decoupled.size() == tin.size())
            panels[1].second.push_back({"decoupled Newmark", tin, o.decoupled});
        panels[2].first = "fraction of final";
        std::vector<double> dn(o.d_sph);
        const double D = o.d_sph.back();
        for (double& v : dn) v = D != 0 ? v / D : NAN;
        panels[2].second.push_back({"SPH displacement", o.t, dn});
        panels[2].second.push_back({"input Arias intensity (Husid)", tin, o.husid});
        plot::LineSpec ls;
        ls.title = c.name + ": where the sliding mass's displacement comes from";
        ls.x_label = "time (s)";
        ls.height = 900;
        plot::panels_png((dir / "sliding_mass.png").string(), panels, ls);
    }
    write_file_atomic(dir / "report.md", report_md(c, r, status));
}

std::string stage_damping_text(const Case& c) {
    auto f = [](double v, const char* form = "%.4g") {
        char b[64];
        std::snprintf(b, sizeof b, form, v);
        return std::string(b);
    };
    std::string os;
    for (std::size_t k = 0; k < c.stages.size(); ++k) {
        const StageCase& st = c.stages[k];
        os += std::string(k ? "; " : "") +
              (st.name.empty() ? "stage " + std::to_string(k) : st.name) + " ";
        std::string d;
        if (st.damping_critical) d = "critical mass-proportional";
        if (st.damping > 0) d = f(st.damping) + " 1/s mass-proportional";
        if (st.rayleigh.on) {
            d += (d.empty() ? "" : " + ") + std::string("Rayleigh ") +
                 f(100 * st.rayleigh.ratio, "%.3g") + " % at ";
            d += st.rayleigh.auto_frequencies
                     ? "f1 and " + f(st.rayleigh.multiple, "%.3g") + " f1"
                     : f(st.rayleigh.f_a) + " and " + f(st.rayleigh.f_b) + " Hz";
        }
        os += d.empty() ? "none" : d;
    }
    return os + " (artificial viscosity alpha = " + f(c.av_alpha) + ", beta = " + f(c.av_beta) +
           " throughout)";
}

}  // namespace seisph
