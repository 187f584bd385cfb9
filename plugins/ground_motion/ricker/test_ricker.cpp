// ricker through the loader: peak value and time, exact integrals, rest at the end.
#include <doctest/doctest.h>

#include <cmath>

#include "../../../tests/test_util.hpp"
#include "seisph/errors.hpp"
#include "seisph/registry.hpp"

using namespace seisph;

namespace {
ParamValues ricker(Registry& r, double A, double f, double tp, double start) {
    r.load("ricker");
    ParamValues p;
    for (const auto& s : r.describe("ricker").params)
        if (s.fallback) p.set(s.name, *s.fallback);
    p.set("peak_acceleration", A), p.set("frequency", f), p.set("peak_time", tp),
        p.set("start_time", start);
    return p;
}
}  // namespace

TEST_CASE(
    "ricker: the peak is A at start_time + peak_time, v and u are the integrals, rest after") {
    Registry r;
    test::use_build_plugins(r);
    const double A = 3.0, f = 5.0, tp = 0.3, t0 = 0.5;
    auto m = r.make_ground_motion("ricker", ricker(r, A, f, tp, t0));
    double peak = 0, t_peak = 0;
    const double h = 1e-5;
    double v = 0, u = 0, a_prev = 0, v_prev = 0, worst_v = 0, worst_u = 0;
    for (int i = 1; i <= int(2 * tp / h); ++i) {
        const double t = t0 + i * h;
        const BaseMotion b = m->at(t);
        if (std::abs(b.acc[0]) > peak) peak = std::abs(b.acc[0]), t_peak = t;
        v += 0.5 * h * (a_prev + b.acc[0]);
        u += 0.5 * h * (v_prev + v);
        a_prev = b.acc[0], v_prev = v;
        worst_v = std::max(worst_v, std::abs(b.vel[0] - v));
        worst_u = std::max(worst_u, std::abs(b.disp[0] - u));
    }
    CHECK(peak == doctest::Approx(A).epsilon(1e-9));
    CHECK(t_peak == doctest::Approx(t0 + tp).epsilon(1e-6));
    CHECK(m->at(t0 + tp).acc[0] == doctest::Approx(A));
    // Side lobes: a = -2 A e^{-3/2} at tau = +-sqrt(3/2) / (pi f).
    CHECK(m->at(t0 + tp + std::sqrt(1.5) / (M_PI * f)).acc[0] ==
          doctest::Approx(-2 * A * std::exp(-1.5)));
    CHECK(worst_v < 1e-8);
    CHECK(worst_u < 1e-9);
    CHECK(m->at(t0 - 0.01).disp[0] == 0.0);
    const BaseMotion end = m->at(t0 + 2 * tp + 1);
    CHECK(end.vel[0] == 0.0);
    CHECK(end.acc[0] == 0.0);
    CHECK(std::abs(m->at(t0 + 2 * tp - 1e-9).vel[0]) <
          1e-8);  // 2 A tp exp(-(pi f tp)^2) = 3e-9 m/s
    CHECK(std::abs(end.disp[0]) < 1e-8);
}

TEST_CASE("ricker: peak_time 0 means 1.5/f, and a peak_time under 1/f is refused") {
    Registry r;
    test::use_build_plugins(r);
    auto m = r.make_ground_motion("ricker", ricker(r, 1.0, 2.0, 0.0, 0.0));
    CHECK(m->at(0.75).acc[0] == doctest::Approx(1.0));
    try {
        r.make_ground_motion("ricker", ricker(r, 1.0, 2.0, 0.2, 0.0));
        FAIL("no error");
    } catch (const InputError& e) {
        CHECK(std::string(e.what()).find("at least 1/frequency") != std::string::npos);
    }
}
