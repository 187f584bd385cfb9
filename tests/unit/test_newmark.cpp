// Newmark rigid sliding block against closed forms (VERIFICATION.md A.4, tolerance 0.5 %).
// g = 9.80665 m/s^2 (motion::kStandardGravity). The quoted numbers are given to 3-4 digits;
// each is checked both against the closed form derived below and against the quoted value.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "seisph/newmark.hpp"

using namespace seisph;

namespace {

constexpr double g = motion::kStandardGravity;
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180;

std::vector<double> sampled(double duration, double dt, auto&& a) {
    std::vector<double> x(static_cast<std::size_t>(std::llround(duration / dt)) + 1);
    for (std::size_t k = 0; k < x.size(); ++k) x[k] = a(k * dt);
    return x;
}

// Sine pulse a = A sin(w t) on [0, cycles * 2 pi / w], 0 after. One-way sliding starts at
// t1 = asin(a_y / A) / w. Integrating dv/dt = A sin(w t) - a_y from v(t1) = 0:
//   v(t) = (A / w)(cos w t1 - cos w t) - a_y (t - t1),
//   d(t) = (A / w)[(t - t1) cos w t1 - (sin w t - sin w t1) / w] - a_y (t - t1)^2 / 2,
// valid while v > 0 and the pulse lasts; afterwards a = 0 and the block stops after v / a_y,
// adding v^2 / (2 a_y).
struct SinePulse {
    double A, w, a_y;
    double t1() const { return std::asin(a_y / A) / w; }
    double v(double t) const {
        return A / w * (std::cos(w * t1()) - std::cos(w * t)) - a_y * (t - t1());
    }
    double d(double t) const {
        const double u = t - t1();
        return A / w * (u * std::cos(w * t1()) - (std::sin(w * t) - std::sin(w * t1())) / w) -
               0.5 * a_y * u * u;
    }
};

}  // namespace

TEST_CASE("Newmark: rectangular pulse, d = V^2 / (2 a_y) (1 - a_y / A)") {
    // a = A on [0, t0): the block slides from t = 0 with v = (A - a_y) t, reaching
    // v_p = (A - a_y) t0 and d_1 = (A - a_y) t0^2 / 2; then it stops under -a_y after
    // d_2 = v_p^2 / (2 a_y). d_1 + d_2 = A (A - a_y) t0^2 / (2 a_y) = V^2 / (2 a_y) (1 - a_y / A)
    // with V = A t0, as in A.4. A = 0.3 g, t0 = 0.2 s, a_y = 0.1 g: 0.11768 m (quoted 0.1177).
    const double A = 0.3 * g, t0 = 0.2, a_y = 0.1 * g, dt = 1e-4;
    const double exact = (A * t0) * (A * t0) / (2 * a_y) * (1 - a_y / A);
    CHECK(exact == doctest::Approx(0.1177).epsilon(0.005));
    // Sampled as a step: the linear ramp over the last step shortens the pulse by dt / 2.
    const auto a = sampled(1.0, dt, [&](double t) { return t < t0 - dt / 2 ? A : 0.0; });
    const NewmarkResult r = newmark_sliding_block(a, dt, a_y);
    MESSAGE("rectangular pulse: d = " << r.d_permanent << " m, closed form " << exact);
    CHECK(r.d_permanent == doctest::Approx(exact).epsilon(0.005));
    CHECK(r.d_permanent == doctest::Approx(0.1177).epsilon(0.005));
    CHECK_FALSE(r.sliding_at_end);  // it stops at t0 + v_p / a_y = 0.6 s
    CHECK(r.episodes == 1);
    CHECK(r.d_rel.back() == doctest::Approx(r.d_permanent).epsilon(1e-12));
    // Peak relative velocity at the end of the pulse.
    CHECK(r.v_rel[1999] == doctest::Approx((A - a_y) * 0.1999).epsilon(1e-9));

    // Cutting the record right after the pulse: the tail v^2 / (2 a_y) gives the same total.
    const std::vector<double> cut(a.begin(), a.begin() + 2001);
    const NewmarkResult rc = newmark_sliding_block(cut, dt, a_y);
    CHECK(rc.sliding_at_end);
    CHECK(rc.d_permanent == doctest::Approx(r.d_permanent).epsilon(1e-9));
}

TEST_CASE("Newmark: half-sine pulse at 2 Hz gives 0.0595 m") {
    // Closed form of SinePulse with the pulse ending at t_p = pi / w while still sliding
    // (v_p = 0.236 m/s > 0): d = d(t_p) + v(t_p)^2 / (2 a_y) = 0.059493 m (quoted 0.0595).
    const SinePulse p{0.3 * g, 2 * kPi * 2, 0.1 * g};
    const double tp = kPi / p.w;
    REQUIRE(p.v(tp) > 0);
    const double exact = p.d(tp) + p.v(tp) * p.v(tp) / (2 * p.a_y);
    CHECK(exact == doctest::Approx(0.0595).epsilon(0.005));
    const double dt = 1e-3;
    const auto a =
        sampled(1.0, dt, [&](double t) { return t <= tp ? p.A * std::sin(p.w * t) : 0.0; });
    const NewmarkResult r = newmark_sliding_block(a, dt, p.a_y);
    MESSAGE("half-sine 2 Hz: d = " << r.d_permanent << " m, closed form " << exact);
    CHECK(r.d_permanent == doctest::Approx(exact).epsilon(0.005));
    CHECK(r.d_permanent == doctest::Approx(0.0595).epsilon(0.005));
    CHECK(r.episodes == 1);
    CHECK(*std::min_element(r.v_rel.begin(), r.v_rel.end()) >= 0);  // one-way sliding
}

TEST_CASE("Newmark: one full sine cycle gives 0.0442 m at 2 Hz and 0.1766 m at 1 Hz") {
    // During the negative half-cycle dv/dt = A sin(w t) - a_y < -a_y, so the block stops
    // before the cycle ends, at t_s with v(t_s) = 0 in (pi / w, 2 pi / w); d = d(t_s), the
    // one implicit step being the root t_s (by bisection here). t_s = 0.3437 s at 2 Hz.
    // d scales as A / w^2 at fixed a_y / A: 0.044146 m at 2 Hz, 4 x that = 0.176585 m at 1 Hz
    // (quoted 0.0442 and 0.1766: the 2 Hz figure is rounded up, 0.12 % above the closed form;
    // 4 x 0.0442 = 0.1768 would not match the quoted 1 Hz value, 4 x 0.04415 does).
    for (const auto& [f, quoted] : {std::pair{2.0, 0.0442}, std::pair{1.0, 0.1766}}) {
        const SinePulse p{0.3 * g, 2 * kPi * f, 0.1 * g};
        double lo = kPi / p.w, hi = 2 * kPi / p.w;
        REQUIRE(p.v(lo) > 0);
        REQUIRE(p.v(hi) < 0);
        for (int i = 0; i < 200; ++i) (p.v(0.5 * (lo + hi)) > 0 ? lo : hi) = 0.5 * (lo + hi);
        const double exact = p.d(lo);
        CHECK(exact == doctest::Approx(quoted).epsilon(0.005));
        const double dt = 1e-3, T = 2 * kPi / p.w;
        const auto a =
            sampled(2 * T, dt, [&](double t) { return t <= T ? p.A * std::sin(p.w * t) : 0.0; });
        const NewmarkResult r = newmark_sliding_block(a, dt, p.a_y);
        MESSAGE("full sine " << f << " Hz: d = " << r.d_permanent << " m, closed form " << exact
                             << ", stops at " << lo << " s");
        CHECK(r.d_permanent == doctest::Approx(exact).epsilon(0.005));
        CHECK(r.d_permanent == doctest::Approx(quoted).epsilon(0.005));
        CHECK(r.episodes == 1);
        CHECK_FALSE(r.sliding_at_end);
    }
}

TEST_CASE("Newmark: piecewise-linear input is integrated exactly") {
    // A coarse triangle-and-dip record, and the same piecewise-linear function resampled
    // 50x finer: the two are one a(t), so the results may differ by round-off only. This
    // checks that starts and stops inside a step are located exactly.
    const std::vector<double> coarse = {0, 3, 1, -2, 4, 4, 0.5, -1, 0, 0, 0, 0, 0, 0};
    const double dt = 0.05, a_y = 1.0;
    const int m = 50;
    std::vector<double> fine;
    for (std::size_t k = 0; k + 1 < coarse.size(); ++k)
        for (int j = 0; j < m; ++j) fine.push_back(coarse[k] + (coarse[k + 1] - coarse[k]) * j / m);
    fine.push_back(coarse.back());
    const NewmarkResult rc = newmark_sliding_block(coarse, dt, a_y);
    const NewmarkResult rf = newmark_sliding_block(fine, dt / m, a_y);
    MESSAGE("coarse d = " << rc.d_permanent << ", fine d = " << rf.d_permanent);
    CHECK(rc.d_permanent > 0);
    CHECK(rc.d_permanent == doctest::Approx(rf.d_permanent).epsilon(1e-10));
    CHECK(rc.episodes == 2);
    CHECK(rf.episodes == 2);
    for (std::size_t k = 0; k < coarse.size(); ++k)
        CHECK(rc.v_rel[k] == doctest::Approx(rf.v_rel[k * m]).epsilon(1e-10).scale(1e-3));
}

TEST_CASE("Newmark: no sliding below the yield acceleration, and separate pulses add up") {
    const double dt = 1e-3, a_y = 0.1 * g, w = 2 * kPi * 2;
    const auto weak = sampled(2.0, dt, [&](double t) { return 0.09 * g * std::sin(w * t); });
    const NewmarkResult r = newmark_sliding_block(weak, dt, a_y);
    CHECK(r.d_permanent == 0.0);
    CHECK(r.episodes == 0);
    // Touching a_y without exceeding it does not start sliding either.
    const auto touch =
        sampled(0.5, dt, [&](double t) { return t <= 0.25 ? a_y * std::sin(w * t) : 0.0; });
    CHECK(newmark_sliding_block(touch, dt, a_y).d_permanent == doctest::Approx(0.0).scale(1e-12));

    // Two half-sine pulses 2 s apart: two episodes, twice the single-pulse displacement.
    const double A = 0.3 * g, tp = kPi / w;
    const auto one =
        sampled(4.0, dt, [&](double t) { return t <= tp ? A * std::sin(w * t) : 0.0; });
    const auto two = sampled(4.0, dt, [&](double t) {
        const double u = t >= 2.0 ? t - 2.0 : t;
        return u <= tp ? A * std::sin(w * u) : 0.0;
    });
    const NewmarkResult r1 = newmark_sliding_block(one, dt, a_y),
                        r2 = newmark_sliding_block(two, dt, a_y);
    CHECK(r2.episodes == 2);
    CHECK(r2.d_permanent == doctest::Approx(2 * r1.d_permanent).epsilon(1e-6));
}

TEST_CASE("Newmark: yield accelerations of an infinite slope, phi = 30, alpha = 20 deg") {
    const double phi = 30 * kDeg, alpha = 20 * kDeg;
    // Horizontal shaking: the block's limit equilibrium along the slope with the inertial
    // force m a_h added, m g sin a + m a_h cos a = tan phi (m g cos a - m a_h sin a), gives
    // a_h = g (tan phi cos a - sin a) / (cos a + tan phi sin a) = g tan(phi - a).
    const double ah = yield_acceleration_horizontal(phi, alpha);
    CHECK(ah == doctest::Approx(g * (std::tan(phi) * std::cos(alpha) - std::sin(alpha)) /
                                (std::cos(alpha) + std::tan(phi) * std::sin(alpha)))
                    .epsilon(1e-12));
    CHECK(ah / g == doctest::Approx(0.176).epsilon(0.005));  // 0.1763 g
    // Shaking along the slope: m g sin a + m a = tan phi m g cos a, a = g (cos a tan phi - sin a)
    // = (FS - 1) g sin a with FS = tan phi / tan a = 1.586.
    const double fs = std::tan(phi) / std::tan(alpha);
    const double ap = yield_acceleration_parallel(fs, alpha);
    CHECK(ap ==
          doctest::Approx(g * (std::cos(alpha) * std::tan(phi) - std::sin(alpha))).epsilon(1e-12));
    CHECK(ap / g == doctest::Approx(0.201).epsilon(0.005));  // 0.2005 g
    // No resistance to spare: a slope at or steeper than phi has a zero yield acceleration.
    CHECK(yield_acceleration_horizontal(phi, phi) == 0.0);
    CHECK(yield_acceleration_parallel(0.9, alpha) == 0.0);
}
