// harmonic through the loader: velocity and displacement against the closed forms (no ramp)
// and against quadrature of the acceleration (with ramps); the residual at the end.
#include <doctest/doctest.h>

#include <cmath>

#include "../../../tests/test_util.hpp"
#include "seisph/errors.hpp"
#include "seisph/registry.hpp"

using namespace seisph;

namespace {
ParamValues harmonic(Registry& r, double A, double f, double D, double ramp, double start) {
    r.load("harmonic");
    ParamValues p;
    for (const auto& s : r.describe("harmonic").params)
        if (s.fallback) p.set(s.name, *s.fallback);
    p.set("amplitude", A), p.set("frequency", f), p.set("duration", D), p.set("ramp", ramp),
        p.set("start_time", start);
    return p;
}
}  // namespace

TEST_CASE("harmonic without ramps: v = A/w (1 - cos w tau), u = A/w (tau - sin(w tau)/w)") {
    Registry r;
    test::use_build_plugins(r);
    const double A = 2.0, f = 1.25, w = 2 * M_PI * f, t0 = 1.0, D = 4.0;
    auto m = r.make_ground_motion("harmonic", harmonic(r, A, f, D, 0.0, t0));
    CHECK(m->at(0.5).acc[0] == 0.0);
    CHECK(m->at(0.5).disp[0] == 0.0);
    for (double tau : {0.1, 0.7, 1.33, 2.9, 3.99}) {
        const BaseMotion b = m->at(t0 + tau);
        CHECK(b.acc[0] == doctest::Approx(A * std::sin(w * tau)));
        CHECK(b.vel[0] == doctest::Approx(A / w * (1 - std::cos(w * tau))));
        CHECK(b.disp[0] == doctest::Approx(A / w * (tau - std::sin(w * tau) / w)));
        CHECK(b.acc[1] == 0.0);
    }
    // Five whole periods: at rest at u = A D / w, the drift of the unramped sine.
    CHECK(m->at(t0 + D + 1).vel[0] == 0.0);
    CHECK(m->at(t0 + D + 1).disp[0] == doctest::Approx(A * D / w));
}

TEST_CASE(
    "harmonic with ramps: v, u are the integrals of a, 2.5-period ramps leave the base at rest") {
    Registry r;
    test::use_build_plugins(r);
    const double A = 1.0, f = 1.25, w = 2 * M_PI * f, D = 10.0, ramp = 2.0;  // f ramp = 2.5
    ParamValues p = harmonic(r, A, f, D, ramp, 0.0);
    p.set("direction", std::string("vertical"));
    auto m = r.make_ground_motion("harmonic", p);
    // Trapezoidal quadrature of the plugin's own acceleration (error ~ h^2, far below the
    // tolerance).
    const double h = 1e-4;
    double v = 0, u = 0, a_prev = 0, v_prev = 0, worst_v = 0, worst_u = 0;
    for (int i = 1; i < int(D / h); ++i) {
        const BaseMotion b = m->at(i * h);
        v += 0.5 * h * (a_prev + b.acc[1]);
        u += 0.5 * h * (v_prev + v);
        a_prev = b.acc[1], v_prev = v;
        worst_v = std::max(worst_v, std::abs(b.vel[1] - v));
        worst_u = std::max(worst_u, std::abs(b.disp[1] - u));
    }
    CHECK(worst_v < 1e-6 * A / w);
    CHECK(worst_u < 1e-6 * A / (w * w));
    CHECK(m->at(5.2).acc[1] ==
          doctest::Approx(A * std::sin(w * 5.2)));  // full amplitude between the ramps
    CHECK(m->at(1.0).acc[1] ==
          doctest::Approx(0.5 * A * std::sin(w * 1.0)));  // half-way up the ramp
    const BaseMotion end = m->at(D - 1e-12);
    MESSAGE("2.5-period ramps: v_end = " << end.vel[1] << " m/s, u_end = " << end.disp[1]
                                         << " m (A/w^2 = " << A / (w * w) << " m)");
    CHECK(std::abs(end.vel[1]) < 1e-9 * A / w);
    CHECK(std::abs(end.disp[1]) < A / (w * w));  // an offset of the oscillation, not a drift
    CHECK(m->at(D + 1).disp[1] == doctest::Approx(end.disp[1]).epsilon(1e-6));
    CHECK(m->at(D + 1).vel[1] == 0.0);
    CHECK(m->at(D + 1).disp[0] == 0.0);
}

TEST_CASE("harmonic: any other ramp drifts at (A/w) (1 + cos k pi) / (2 (1 - k^2)), k = 2 f ramp") {
    Registry r;
    test::use_build_plugins(r);
    const double A = 1.0, f = 1.25, w = 2 * M_PI * f, D = 10.0, ramp = 1.0, k = 2 * f * ramp;
    auto m = r.make_ground_motion("harmonic", harmonic(r, A, f, D, ramp, 0.0));
    // Mean of v over the four whole periods from 2 s to 5.2 s, on the plateau.
    double mean = 0;
    const int n = 32000;
    for (int i = 0; i < n; ++i) mean += m->at(2.0 + (i + 0.5) * 3.2 / n).vel[0] / n;
    const double drift = A / w * (1 + std::cos(k * M_PI)) / (2 * (1 - k * k));
    MESSAGE("ramp 1 s at 1.25 Hz: mean velocity " << mean << " m/s (" << mean / (A / w) << " A/w)");
    CHECK(mean == doctest::Approx(drift).epsilon(1e-6));
}

TEST_CASE("harmonic refuses ramps longer than half the duration") {
    Registry r;
    test::use_build_plugins(r);
    try {
        r.make_ground_motion("harmonic", harmonic(r, 1, 1, 2.0, 1.5, 0));
        FAIL("no error");
    } catch (const InputError& e) {
        CHECK(std::string(e.what()).find("ramp = 1.5") != std::string::npos);
    }
    const auto& spec = r.describe("harmonic").params;
    CHECK(spec[1].name == "frequency");
    CHECK(check_param(spec[1], -1.0).find("> 0") != std::string::npos);
}
