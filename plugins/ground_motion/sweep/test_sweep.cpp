// sweep through the loader: the instantaneous frequency from zero crossings, the integrals,
// the ramps.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "../../../tests/test_util.hpp"
#include "seisph/errors.hpp"
#include "seisph/registry.hpp"

using namespace seisph;

namespace {
ParamValues sweep(Registry& r, double f0, double f1, double D) {
    r.load("sweep");
    ParamValues p;
    for (const auto& s : r.describe("sweep").params)
        if (s.fallback) p.set(s.name, *s.fallback);
    p.set("amplitude", 1.0), p.set("f_start", f0), p.set("f_end", f1), p.set("duration", D);
    return p;
}
}  // namespace

TEST_CASE("sweep: the instantaneous frequency runs linearly from f_start to f_end") {
    Registry r;
    test::use_build_plugins(r);
    const double f0 = 0.5, f1 = 10.0, D = 20.0;
    ParamValues p = sweep(r, f0, f1, D);
    p.set("start_time", 2.0);
    auto m = r.make_ground_motion("sweep", p);
    CHECK(m->at(1.0).acc[0] == 0.0);
    // Zero crossings of a, interpolated; two consecutive ones are half a period apart.
    std::vector<double> zeros;
    const double h = 1e-4;
    double prev = m->at(2.0 + h).acc[0];
    for (double tau = 2 * h; tau < D; tau += h) {
        const double a = m->at(2.0 + tau).acc[0];
        if ((a > 0) != (prev > 0)) zeros.push_back(tau - h * a / (a - prev));
        prev = a;
    }
    int checked = 0;
    for (std::size_t i = 1; i < zeros.size(); i += 7) {
        const double tau = 0.5 * (zeros[i] + zeros[i - 1]), f = 0.5 / (zeros[i] - zeros[i - 1]);
        if (tau < 1.0 || tau > D - 1.0)
            continue;  // on the ramps the velocity's ramp term shifts zeros
        CHECK(f == doctest::Approx(f0 + (f1 - f0) * tau / D).epsilon(0.005));
        ++checked;
    }
    CHECK(checked > 20);
}

TEST_CASE("sweep: v and u integrate a in the engine's scheme, and the base ends at rest") {
    Registry r;
    test::use_build_plugins(r);
    const double f0 = 1.0, f1 = 5.0, D = 10.0;
    auto m = r.make_ground_motion("sweep", sweep(r, f0, f1, D));
    const double h = 1e-4;
    double v = 0, a_prev = 0, worst = 0, vmax = 0;
    for (int i = 1; i < int(D / h); ++i) {
        const BaseMotion b = m->at(i * h);
        v += 0.5 * h * (a_prev + b.acc[0]);
        a_prev = b.acc[0];
        worst = std::max(worst, std::abs(b.vel[0] - v));
        vmax = std::max(vmax, std::abs(v));
    }
    // The scheme's lag: dt/2 x A with dt = 1/(400 f_max) gives 2.5e-4 m/s here.
    CHECK(worst < 3e-4);
    const BaseMotion end = m->at(D - 1e-9);
    MESSAGE("sweep residual: v_end = " << end.vel[0] << " m/s (PGV " << vmax
                                       << "), u_end = " << end.disp[0] << " m");
    CHECK(std::abs(end.vel[0]) < 1e-5 * vmax);
    CHECK(std::abs(end.disp[0]) <
          1.0 / std::pow(2 * M_PI * f0, 2));    // bounded by A / (2 pi f0)^2, no drift
    CHECK(std::abs(m->at(0.25).acc[0]) < 0.5);  // still on the ramp
}

TEST_CASE("sweep refuses more cycles than it samples") {
    Registry r;
    test::use_build_plugins(r);
    CHECK_THROWS_AS(r.make_ground_motion("sweep", sweep(r, 1.0, 1e4, 1e4)), InputError);
}
