// The closed-form verification checks of `seisph run --verify` (kept apart from the production
// post-processing in post.cpp): each compares a run against its reference (VERIFICATION.md) and
// says by how much; the tests check the references independently of these functions.
#include "seisph/verify.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <map>
#include <numbers>
#include <sstream>

#include "seisph/case.hpp"
#include "seisph/engine.hpp"
#include "seisph/intensity.hpp"
#include "seisph/motion.hpp"

namespace seisph {

namespace {
// Bounding box of all bodies (cells of their particles).
void soil_box(const Engine& e, Vec& lo, Vec& hi) {
    lo = e.bodies().front().lo, hi = e.bodies().front().hi;
    for (const auto& b : e.bodies())
        for (int d = 0; d < kDim; ++d)
            lo[d] = std::min(lo[d], b.lo[d]), hi[d] = std::max(hi[d], b.hi[d]);
}

const MonitorSeries* find_monitor(const std::vector<MonitorSeries>& mons, const std::string& name) {
    for (const auto& s : mons)
        if (s.name == name) return &s;
    return nullptr;
}

// A figure both for programs (numbers) and for summary.json (values).
void record(VerificationResult& r, const std::string& key, double v) {
    r.numbers[key] = v;
    r.values[key] = v;
}
}  // namespace

VerificationResult verify_geostatic(const Engine& e) {
    VerificationResult r;
    r.kind = "geostatic";
    const ParticleStore& ps = e.particles();
    const Case& c = e.config();
    const FieldId f0 = ps.require(field::pos0), fs = ps.require(field::stress),
                  fv = ps.require(field::vel);
    // The column: the bounding box of the soil (one rectangular body expected).
    Vec lo, hi;
    soil_box(e, lo, hi);
    const double g = -c.gravity[kDim - 1];
    const double H = hi[kDim - 1] - lo[kDim - 1];
    const double margin = c.verification.surface_margin_h * e.smoothing_length();
    // Regions by the initial position: the interior (farther than the margin from every
    // face), and within the margin: the base corners (near the base and a side), the base,
    // the side walls (above the base band, below the top band) and the free surface on top.
    enum { interior, corner, base, side, top, regions };
    const char* region_names[regions] = {"interior", "corner", "base", "side", "top"};
    const char* region_words[regions] = {
        "over the interior", "within the margin of the base corners",
        "within the margin of the base (corners apart)", "within the margin of the side walls",
        "within the margin of the free surface"};
    double sq[regions][3] = {}, ref2[regions][3] = {}, maxerr[regions][3] = {}, vmax = 0;
    std::size_t count[regions] = {};
    double rho_ref = 0;
    for (std::size_t i = 0; i < ps.size(); ++i) {
        if (ps.kind[i] != Kind::soil) continue;
        const int mat = ps.material[i];
        const double rho0 = c.materials[mat].density;
        rho_ref = std::max(rho_ref, rho0);
        const ElasticModuli el = e.elastic(mat);
        const double nu = el.poisson();
        const double k0 = c.initial.k0 ? *c.initial.k0 : nu / (1 - nu);
        const double y0 = ps.data(f0, kDim - 1)[i], x0 = ps.data(f0, 0)[i];
        // Lagrangian reference: the weight of the soil above the particle's initial position.
        const double syy = -rho0 * g * (hi[kDim - 1] - y0);
        // sxx, syy, szz: the vertical one is syy in 2D, szz in 3D
        const double ref[3] = {k0 * syy, kDim == 2 ? syy : k0 * syy, kDim == 2 ? k0 * syy : syy};
        const double got[3] = {ps.data(fs, 0)[i], ps.data(fs, 1)[i], ps.data(fs, 2)[i]};
        bool near_side = x0 <= lo[0] + margin || x0 >= hi[0] - margin;
        if constexpr (kDim == 3) {
            const double z0 = ps.data(f0, 1)[i];  // the second horizontal axis (y in 3D)
            near_side = near_side || z0 <= lo[1] + margin || z0 >= hi[1] - margin;
        }
        const bool near_base = y0 <= lo[kDim - 1] + margin, near_top = y0 >= hi[kDim - 1] - margin;
        const int reg = near_base   ? (near_side ? corner : base)
                        : near_top  ? top
                        : near_side ? side
                                    : interior;
        double v2 = 0;
        for (int d = 0; d < kDim; ++d) v2 += std::pow(ps.data(fv, d)[i], 2);
        vmax = std::max(vmax, std::sqrt(v2));
        for (int k = 0; k < 3; ++k) {
            const double err = std::abs(got[k] - ref[k]);
            sq[reg][k] += err * err, ref2[reg][k] += ref[k] * ref[k];
            maxerr[reg][k] = std::max(maxerr[reg][k], err);
        }
        ++count[reg];
    }
    const double scale = rho_ref * g * H;  // vertical stress at the base
    const double tol_surface = c.verification.surface_tolerance;
    const char* names[3] = {"sxx", "syy", "szz"};
    std::ostringstream os;
    os.precision(3);
    os << "geostatic column H = " << H << " m: sigma_v(base) = " << scale / 1e3 << " kPa; "
       << count[interior] << " interior particles (farther than " << c.verification.surface_margin_h
       << " h from a surface), " << count[corner] << " within it of the base corners, "
       << count[base] << " of the base, " << count[side] << " of the side walls, " << count[top]
       << " of the free surface";
    r.lines.push_back(os.str());
    for (int k = 0; k < 3; ++k) {
        double near_surface = 0;
        for (int g_ = corner; g_ < regions; ++g_)
            near_surface = std::max(near_surface, maxerr[g_][k]);
        const double l2 =
            ref2[interior][k] > 0 ? std::sqrt(sq[interior][k] / ref2[interior][k]) : NAN;
        const double mx = maxerr[interior][k] / scale, ms = near_surface / scale;
        r.numbers[std::string(names[k]) + "_l2_error"] = l2;
        r.numbers[std::string(names[k]) + "_max_error"] = mx;
        r.values[std::string(names[k]) + "_l2_error"] = l2;
        r.values[std::string(names[k]) + "_max_error"] = mx;
        r.values[std::string(names[k]) + "_max_error_near_surface"] = ms;
        // Gate: the L2 error over the interior (tolerance), and next to the walls (the base
        // corners, the base and the side walls: surface_tolerance, VERIFICATION.md A.1 5 %).
        // The free surface is reported, not gated: its reference goes to zero there, so its
        // relative error measures a few hundred pascals.
        const bool ok = l2 <= c.verification.tolerance;
        r.passed = r.passed && ok;
        std::ostringstream l;
        l.precision(3);
        l << "  " << names[k] << ": L2 error over the interior " << 100 * l2 << " % (tolerance "
          << 100 * c.verification.tolerance << " %) " << (ok ? "PASS" : "FAIL")
          << "; pointwise max " << 100 * mx << " % of sigma_v(base) in the interior, " << 100 * ms
          << " % within the margin";
        r.lines.push_back(l.str());
        for (int g_ = corner; g_ < regions; ++g_) {
            if (count[g_] == 0) continue;
            const double l2r = std::sqrt(sq[g_][k] / ref2[g_][k]), mr = maxerr[g_][k] / scale;
            const std::string key = std::string(region_names[g_]) + "_" + names[k];
            record(r, key + "_l2_error", l2r);
            record(r, key + "_max_error", mr);
            const bool gated = g_ != top, okr = !gated || l2r <= tol_surface;
            r.passed = r.passed && okr;
            std::ostringstream lr;
            lr.precision(3);
            lr << "    " << names[k] << ": L2 error " << region_words[g_] << " " << 100 * l2r
               << " %";
            if (gated)
                lr << " (tolerance " << 100 * tol_surface << " %) " << (okr ? "PASS" : "FAIL");
            else
                lr << " (reported)";
            lr << "; pointwise max " << 100 * mr << " % of sigma_v(base)";
            r.lines.push_back(lr.str());
        }
    }
    const double vlim = 1e-3 * std::sqrt(g * H);
    r.values["max_velocity_m_s"] = vmax;
    r.numbers["max_velocity_m_s"] = vmax;
    record(r, "velocity_limit_m_s", vlim);
    const bool settled = vmax <= vlim;
    r.passed = r.passed && settled;
    std::ostringstream l;
    l.precision(3);
    l << "  settled: max |v| = " << vmax << " m/s (limit 1e-3 sqrt(g H) = " << vlim << ") "
      << (settled ? "PASS" : "FAIL");
    r.lines.push_back(l.str());
    r.values["passed"] = r.passed;
    return r;
}

double peak_time(const std::vector<double>& t, const std::vector<double>& y) {
    if (t.size() < 3) return NAN;
    std::size_t k = 0;
    for (std::size_t i = 1; i < y.size(); ++i)
        if (std::abs(y[i]) > std::abs(y[k])) k = i;
    if (k == 0 || k + 1 >= y.size()) return t[k];
    // Parabola through three samples (non-uniform spacing allowed).
    const double t0 = t[k - 1], t1 = t[k], t2 = t[k + 1];
    const double y0 = std::abs(y[k - 1]), y1 = std::abs(y[k]), y2 = std::abs(y[k + 1]);
    const double d0 = (y1 - y0) / (t1 - t0), d1 = (y2 - y1) / (t2 - t1);
    const double curv = (d1 - d0) / (0.5 * (t2 - t0));
    if (curv >= 0) return t1;
    // y'(t) = d0 + curv (t - (t0 + t1)/2) = 0
    return 0.5 * (t0 + t1) - d0 / curv;
}

VerificationResult verify_p_wave(const Engine& e, const std::vector<MonitorSeries>& mons) {
    // p_wave, and s_wave (the same arrival times, the pulse's velocity across its axis, against
    // Vs = sqrt(G / rho)). The monitors record x and the vertical axis (kDim - 1).
    VerificationResult r;
    const Case& c = e.config();
    const bool shear = c.verification.kind == "s_wave";
    r.kind = shear ? "s_wave" : "p_wave";
    const MonitorSeries* m[2] = {nullptr, nullptr};
    for (int k = 0; k < 2; ++k)
        for (const auto& s : mons)
            if (s.name == c.verification.monitors[k]) m[k] = &s;
    const int axis = c.initial.pulse ? c.initial.pulse_axis : 0;
    const int comp = c.initial.pulse ? c.initial.pulse_component : axis;
    if ((axis != 0 && axis != kDim - 1) || (comp != 0 && comp != kDim - 1))
        throw InputError("verification." + r.kind +
                         ": the monitors record x and the vertical axis; the pulse's axis and "
                         "component must be one of them");
    double tp[2], xp[2];
    for (int k = 0; k < 2; ++k) {
        const auto& v = comp == 0 ? m[k]->vx : m[k]->vy;
        tp[k] = peak_time(m[k]->t, v);
        xp[k] = axis == 0 ? m[k]->x.front() : m[k]->y.front();
    }
    const int mat = e.particles().material[e.index_of(m[0]->particle_id)];
    const ElasticModuli el = e.elastic(mat);
    const double vp =
        std::sqrt((shear ? el.shear : el.p_wave_modulus()) / c.materials[mat].density);
    const double speed = std::abs(xp[1] - xp[0]) / std::abs(tp[1] - tp[0]);
    const double err = std::abs(speed - vp) / vp;
    r.passed = std::isfinite(err) && err <= c.verification.tolerance;
    record(r, "speed_m_s", speed);
    record(r, "reference_m_s", vp);
    record(r, "relative_error", err);
    r.values["arrival_times_s"] = Json(Json::Array{tp[0], tp[1]});
    r.values["passed"] = r.passed;
    std::ostringstream l;
    l.precision(4);
    l << (shear ? "S-wave" : "P-wave") << ": arrivals " << tp[0] << " s at x = " << xp[0]
      << " m and " << tp[1] << " s at x = " << xp[1] << " m: speed " << speed
      << (shear ? " m/s vs Vs = sqrt(G/rho) = " : " m/s vs Vp = sqrt((K + 4G/3)/rho) = ") << vp
      << " m/s, error " << 100 * err << " % (tolerance " << 100 * c.verification.tolerance << " %) "
      << (r.passed ? "PASS" : "FAIL");
    r.lines.push_back(l.str());
    return r;
}

double timoshenko_cantilever_period(double E, double G, double kappa, double rho, double H,
                                    double L) {
    // Per unit width: A = H, I = H^3 / 12. With b^2 = rho A omega^2 L^4 / (E I), r^2 = I / (A L^2)
    // (rotary inertia) and s^2 = E I / (kappa A G L^2) (shear), the clamped-free frequency
    // equation (Huang 1961, below the second spectrum, b r s < 1) reads
    // 2 + (b^2 (r^2 - s^2)^2 + 2) cosh(b a) cos(b c) - b (r^2 + s^2) / sqrt(1 - b^2 r^2 s^2)
    //   sinh(b a) sin(b c) = 0, a, c = sqrt((-+(r^2 + s^2) + sqrt((r^2 - s^2)^2 + 4 / b^2)) / 2).
    // Its first root lies below Euler-Bernoulli's b = 1.8751^2; bisection from half of that.
    const double A = H, I = H * H * H / 12, r2 = I / (A * L * L),
                 s2 = E * I / (kappa * A * G * L * L);
    auto f = [&](double b) {
        const double d = std::sqrt((r2 - s2) * (r2 - s2) + 4 / (b * b));
        const double a = std::sqrt(0.5 * (d - (r2 + s2))), cc = std::sqrt(0.5 * (d + (r2 + s2)));
        return 2 + (b * b * (r2 - s2) * (r2 - s2) + 2) * std::cosh(b * a) * std::cos(b * cc) -
               b * (r2 + s2) / std::sqrt(1 - b * b * r2 * s2) * std::sinh(b * a) * std::sin(b * cc);
    };
    const double b_eb = kCantileverFirstModeKL * kCantileverFirstModeKL;
    double lo = 0.5 * b_eb, hi = b_eb;
    if (!(hi * hi * r2 * s2 < 1) || !(f(lo) * f(hi) <= 0)) return NAN;
    for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
        const double mid = 0.5 * (lo + hi);
        (f(lo) * f(mid) <= 0 ? hi : lo) = mid;
    }
    const double b = 0.5 * (lo + hi);
    return 2 * std::numbers::pi / (b * std::sqrt(E * I / (rho * A * std::pow(L, 4))));
}

VerificationResult verify_cantilever(const Engine& e, const std::vector<MonitorSeries>& mons) {
    VerificationResult r;
    r.kind = "cantilever_period";
    const Case& c = e.config();
    const MonitorSeries* m = find_monitor(mons, c.verification.monitors[0]);
    // Period from the zero crossings of the tip's vertical velocity (linear interpolation).
    std::vector<double> crossings;
    for (std::size_t k = 1; k < m->t.size(); ++k)
        if ((m->vy[k - 1] < 0) != (m->vy[k] < 0) && m->vy[k] != m->vy[k - 1])
            crossings.push_back(m->t[k - 1] +
                                (m->t[k] - m->t[k - 1]) * m->vy[k - 1] / (m->vy[k - 1] - m->vy[k]));
    const double period = crossings.size() >= 3 ? 2.0 * (crossings.back() - crossings.front()) /
                                                      (crossings.size() - 1)
                                                : NAN;
    // Reference: Euler-Bernoulli clamped-free plate in plane strain,
    // omega^2 = E H^2 k^4 / (12 rho (1 - nu^2)), k L = 1.8751 (Gray et al. 2001).
    const int mat = e.particles().material[e.index_of(m->particle_id)];
    const ElasticModuli el = e.elastic(mat);
    const double nu = el.poisson(), E = 2 * el.shear * (1 + nu), rho = c.materials[mat].density;
    const BodyInfo& b = e.bodies().front();
    const double H = b.hi[1] - b.lo[1], k = kCantileverFirstModeKL / c.initial.cantilever_length;
    const double omega = std::sqrt(E * H * H * std::pow(k, 4) / (12 * rho * (1 - nu * nu)));
    const double ref = 2 * std::numbers::pi / omega;
    const double err = std::abs(period - ref) / ref;
    r.passed = std::isfinite(err) && err <= c.verification.tolerance;
    record(r, "period_s", period);
    record(r, "reference_s", ref);
    record(r, "relative_error", err);
    // Shown beside it: the Timoshenko beam (shear, kappa = 5/6, and rotary inertia), which a
    // plate of H/L = 0.1 follows about 1 % more slowly. The tolerance stays on Euler-Bernoulli.
    const double timo = timoshenko_cantilever_period(E / (1 - nu * nu), el.shear, 5.0 / 6.0, rho, H,
                                                     c.initial.cantilever_length);
    record(r, "timoshenko_s", timo);
    record(r, "timoshenko_relative_error", std::abs(period - timo) / timo);
    r.numbers["crossings"] = static_cast<double>(crossings.size());
    r.values["passed"] = r.passed;
    std::ostringstream l;
    l.precision(4);
    l << "cantilever: period " << period << " s from " << crossings.size() << " zero crossings vs "
      << "2 pi / sqrt(E H^2 k^4 / (12 rho (1 - nu^2))) = " << ref << " s (H = " << H
      << " m, L = " << c.initial.cantilever_length << " m), error " << 100 * err << " % (tolerance "
      << 100 * c.verification.tolerance << " %) " << (r.passed ? "PASS" : "FAIL");
    r.lines.push_back(l.str());
    std::ostringstream lt;
    lt.precision(4);
    lt << "cantilever: against Timoshenko (kappa = 5/6, rotary inertia) " << timo << " s, error "
       << 100 * std::abs(period - timo) / timo << " % (shown, not the tolerance)";
    r.lines.push_back(lt.str());
    return r;
}

VerificationResult verify_harmonic_amplification(const Engine& e,
                                                 const std::vector<MonitorSeries>& mons,
                                                 const MonitorSeries& base) {
    // Steady-state surface/base amplitude ratio of a soil column on a rigid base under a
    // harmonic base motion: |H| = 1 / |cos(omega H / Vs)| (Kramer 1996, section 7.2).
    VerificationResult r;
    r.kind = "harmonic_amplification";
    const Case& c = e.config();
    const MonitorSeries* m = find_monitor(mons, c.verification.monitors[0]);
    double f = 0;
    for (const auto& g : c.ground_motions)
        if (g.type == "harmonic") f = g.params.real("frequency");
    const int mat = e.particles().material[e.index_of(m->particle_id)];
    const ElasticModuli el = e.elastic(mat);
    const double vs = std::sqrt(el.shear / c.materials[mat].density);
    Vec lo, hi;
    soil_box(e, lo, hi);
    const double H = hi[1] - lo[1];
    // With Rayleigh damping in the shaking stage: |H| = 1 / |cos(omega H / Vs*)| with the complex
    // shear-wave speed Vs* = Vs sqrt(1 + 2 i xi) at xi = xi(f) (Kramer 1996, section 7.2).
    double xi = 0;
    for (std::size_t s = 0; s < c.stages.size(); ++s)
        if (c.stages[s].shaken() && c.stages[s].rayleigh.on)
            xi = e.rayleigh(static_cast<int>(s)).ratio_at(f);
    const double ref =
        xi > 0 ? 1.0 / std::abs(std::cos(std::complex<double>(2 * std::numbers::pi * f * H / vs) /
                                         std::sqrt(std::complex<double>(1.0, 2.0 * xi))))
               : 1.0 / std::abs(std::cos(2 * std::numbers::pi * f * H / vs));
    auto amplitude = [&](const MonitorSeries& s) {
        double a = 0;
        for (std::size_t k = 0; k < s.t.size(); ++k)
            if (s.t[k] >= c.verification.window[0] && s.t[k] <= c.verification.window[1])
                a = std::max(a, std::abs(s.vx[k]));
        return a;
    };
    const double ratio = amplitude(*m) / amplitude(base);
    const double err = std::abs(ratio - ref) / ref;
    r.passed = std::isfinite(err) && err <= c.verification.tolerance;
    record(r, "ratio", ratio);
    record(r, "reference", ref);
    record(r, "relative_error", err);
    if (xi > 0) record(r, "damping_ratio", xi);
    r.values["passed"] = r.passed;
    std::ostringstream l;
    l.precision(4);
    if (!std::isfinite(ratio)) {  // no samples in the window, or a base that never moved
        l << "shear column: cannot be evaluated: surface/base velocity amplitudes " << amplitude(*m)
          << " / " << amplitude(base) << " m/s over t = [" << c.verification.window[0] << ", "
          << c.verification.window[1] << "] s (no samples there, or a base that did not move) FAIL";
        r.lines.push_back(l.str());
        return r;
    }
    l << "shear column: surface/base velocity amplitude " << ratio << " over t = ["
      << c.verification.window[0] << ", " << c.verification.window[1]
      << "] s vs 1/|cos(2 pi f H / Vs" << (xi > 0 ? "*" : "") << ")| = " << ref << " (f = " << f
      << " Hz, H = " << H << " m, Vs = " << vs << " m/s";
    if (xi > 0) l << ", Vs* = Vs sqrt(1 + 2 i xi), Rayleigh xi(f) = " << xi;
    l << "), error " << 100 * err << " % (tolerance " << 100 * c.verification.tolerance << " %) "
      << (r.passed ? "PASS" : "FAIL");
    r.lines.push_back(l.str());
    return r;
}

VerificationResult verify_resonance(const Engine& e, const std::vector<MonitorSeries>& mons,
                                    const MonitorSeries& base) {
    // First resonance of a uniform column on a rigid base, f1 = Vs / (4 H), from the peak of the
    // surface/base spectral ratio under a broadband (sweep) input; the peak's height measures
    // the damping, |H(f1)| ~ 2 / (pi xi) (Kramer 1996, section 7.2).
    VerificationResult r;
    r.kind = "resonance";
    const Case& c = e.config();
    const MonitorSeries* m = find_monitor(mons, c.verification.monitors[0]);
    const int mat = e.particles().material[e.index_of(m->particle_id)];
    const double vs = std::sqrt(e.elastic(mat).shear / c.materials[mat].density);
    Vec lo, hi;
    soil_box(e, lo, hi);
    const double H = hi[1] - lo[1], f1 = vs / (4 * H);
    // Fourier amplitudes by direct summation on the monitor samples (trapezoidal weights), on
    // a fine frequency grid over the band.
    auto amplitude = [](const MonitorSeries& s, double f) {
        double re = 0, im = 0;
        for (std::size_t k = 1; k < s.t.size(); ++k) {
            const double dt = s.t[k] - s.t[k - 1], tm = 0.5 * (s.t[k] + s.t[k - 1]),
                         v = 0.5 * (s.vx[k] + s.vx[k - 1]);
            re += v * std::cos(2 * std::numbers::pi * f * tm) * dt;
            im -= v * std::sin(2 * std::numbers::pi * f * tm) * dt;
        }
        return std::hypot(re, im);
    };
    const double f_lo = c.verification.window[0], f_hi = c.verification.window[1];
    double best_f = f_lo, best = 0;
    const int n = 400;
    for (int k = 0; k <= n; ++k) {
        const double f = f_lo + (f_hi - f_lo) * k / n;
        const double b = amplitude(base, f);
        const double ratio = b > 0 ? amplitude(*m, f) / b : 0.0;
        if (ratio > best) best = ratio, best_f = f;
    }
    const double err = std::abs(best_f - f1) / f1;
    r.passed = best > 0 && err <= c.verification.tolerance;
    const double xi = 2.0 / (std::numbers::pi * best);
    record(r, "f1_hz", best_f);
    record(r, "reference_hz", f1);
    record(r, "relative_error", err);
    record(r, "peak_ratio", best);
    r.numbers["damping_ratio"] = xi;
    r.values["numerical_damping_ratio"] = xi;
    r.values["passed"] = r.passed;
    std::ostringstream l;
    l.precision(4);
    if (!(best > 0)) {  // the surface or the base never moved in the band
        l << "resonance: cannot be evaluated: the surface/base spectral ratio is 0 over [" << f_lo
          << ", " << f_hi << "] Hz (a monitor that did not move) FAIL";
        r.lines.push_back(l.str());
        return r;
    }
    l << "resonance: surface/base spectral ratio peaks at " << best_f << " Hz (height " << best
      << ", i.e. numerical damping xi = 2/(pi peak) = " << 100 * xi
      << " %) vs f1 = Vs/(4H) = " << f1 << " Hz, error " << 100 * err << " % (tolerance "
      << 100 * c.verification.tolerance << " %) " << (r.passed ? "PASS" : "FAIL");
    r.lines.push_back(l.str());
    return r;
}

VerificationResult verify(const Engine& e, const std::vector<MonitorSeries>& monitors) {
    const std::string& k = e.config().verification.kind;
    if (k == "cantilever_period") return verify_cantilever(e, monitors);
    if (k == "geostatic") return verify_geostatic(e);
    if (k == "p_wave" || k == "s_wave") return verify_p_wave(e, monitors);
    VerificationResult r;
    r.kind = "none";
    return r;
}

}  // namespace seisph
