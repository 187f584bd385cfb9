// Grid convergence (seisph/convergence.hpp) against closed forms: f(h) = f0 + C h^p gives back
// p and f0; the GCI equals Fs |f3 - f2| / (r^p - 1) by hand; alternating or growing changes
// are flagged and fall back to the largest change.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "seisph/convergence.hpp"

using namespace seisph;

namespace {
std::vector<double> power_law(const std::vector<double>& h, double f0, double C, double p) {
    std::vector<double> f;
    for (double x : h) f.push_back(f0 + C * std::pow(x, p));
    return f;
}
}  // namespace

TEST_CASE(
    "convergence: f0 + C h^p at ratio 2 recovers p and f0 (p = 1, 1.5, 2, 3, C of both signs)") {
    const std::vector<double> h = {0.4, 0.2, 0.1};
    for (double p : {1.0, 1.5, 2.0, 3.0})
        for (double C : {0.7, -2.3}) {
            CAPTURE(p);
            CAPTURE(C);
            const double f0 = 1.234;
            const auto f = power_law(h, f0, C, p);
            const ConvergenceEstimate e = estimate_convergence(h, f);
            CHECK(e.status == "converged");
            CHECK(e.order == doctest::Approx(p).epsilon(1e-10));
            CHECK(e.extrapolated == doctest::Approx(f0).epsilon(1e-12));
            // the true error of the finest value is |C| h3^p; the GCI is Fs times it here
            const double true_err = std::abs(C) * std::pow(0.1, p);
            CHECK(std::abs(f[2] - e.extrapolated) == doctest::Approx(true_err).epsilon(1e-8));
            CHECK(e.error == doctest::Approx(1.25 * true_err).epsilon(1e-8));
            CHECK(e.fine == f[2]);
            CHECK(e.mid == f[1]);
            CHECK(e.coarse == f[0]);
        }
}

TEST_CASE("convergence: a general refinement ratio (h = 0.5, 0.3, 0.1) and four levels") {
    // r_c = 5/3, r_f = 3: Celik's fixed-point iteration recovers the exponent
    const std::vector<double> h = {0.5, 0.3, 0.1};
    const auto f = power_law(h, -4.0, 3.0, 1.7);
    const double hh[3] = {h[0], h[1], h[2]};
    const double ff[3] = {f[0], f[1], f[2]};
    CHECK(observed_order(hh, ff) == doctest::Approx(1.7).epsilon(1e-10));
    const ConvergenceEstimate e = estimate_convergence(h, f);
    CHECK(e.status == "converged");
    CHECK(e.extrapolated == doctest::Approx(-4.0).epsilon(1e-12));
    CHECK(e.ratio_fine == doctest::Approx(3.0));
    CHECK(e.ratio_coarse == doctest::Approx(5.0 / 3.0));
    // four levels: the three finest are used (the coarsest value is spoiled on purpose)
    std::vector<double> h4 = {0.8, 0.4, 0.2, 0.1};
    auto f4 = power_law(h4, 2.0, 1.0, 2.0);
    f4[0] = 100.0;
    const ConvergenceEstimate e4 = estimate_convergence(h4, f4);
    CHECK(e4.status == "converged");
    CHECK(e4.order == doctest::Approx(2.0).epsilon(1e-10));
    CHECK(e4.extrapolated == doctest::Approx(2.0).epsilon(1e-12));
    // Fs given: the GCI scales with it
    ConvergenceOptions o;
    o.safety_factor = 3.0;
    CHECK(estimate_convergence(h4, f4, o).error ==
          doctest::Approx(3.0 * std::abs(f4[3] - f4[2]) / 3.0).epsilon(1e-12));
}

TEST_CASE("convergence: oscillatory, diverging, too slow, too fast, constant and incomplete") {
    const std::vector<double> h = {0.4, 0.2, 0.1};
    SUBCASE("oscillatory: the changes alternate in sign; error = the largest change") {
        const ConvergenceEstimate e = estimate_convergence(h, {1.0, 1.3, 1.2});
        CHECK(e.status == "oscillatory");
        CHECK_FALSE(e.converged());
        CHECK(std::isnan(e.order));
        CHECK(std::isnan(e.extrapolated));
        CHECK(e.error == doctest::Approx(0.3));
    }
    SUBCASE("diverging: the changes grow (p = ln(0.1/0.3)/ln 2 < 0)") {
        const ConvergenceEstimate e = estimate_convergence(h, {1.0, 1.1, 1.4});
        CHECK(e.status == "diverging");
        CHECK(e.order == doctest::Approx(std::log(1.0 / 3.0) / std::log(2.0)));
        CHECK(e.error == doctest::Approx(0.3));
    }
    SUBCASE("order below 0.5: f0 + C h^0.3") {
        const ConvergenceEstimate e = estimate_convergence(h, power_law(h, 1.0, 1.0, 0.3));
        CHECK(e.status == "order_below_min");
        CHECK(e.order == doctest::Approx(0.3).epsilon(1e-10));
        CHECK(std::isnan(e.extrapolated));
        // the GCI at p = 0.5: 1.25 |f3 - f2| / (sqrt(2) - 1), larger than the largest change
        const double gci = 1.25 * (std::pow(0.2, 0.3) - std::pow(0.1, 0.3)) / (std::sqrt(2.0) - 1);
        CHECK(gci > std::pow(0.4, 0.3) - std::pow(0.2, 0.3));
        CHECK(e.error == doctest::Approx(gci));
    }
    SUBCASE("order above 4: f0 + C h^5, and a vanishing fine change") {
        const ConvergenceEstimate e = estimate_convergence(h, power_law(h, 1.0, 1.0, 5.0));
        CHECK(e.status == "order_above_max");
        CHECK(e.order == doctest::Approx(5.0).epsilon(1e-10));
        const ConvergenceEstimate z = estimate_convergence(h, {2.0, 1.0, 1.0});
        CHECK(z.status == "order_above_max");
        CHECK(z.error == doctest::Approx(1.0));
    }
    SUBCASE("constant: error 0, the value itself") {
        const ConvergenceEstimate e = estimate_convergence(h, {0.0, 0.0, 0.0});
        CHECK(e.status == "constant");
        CHECK(e.error == 0.0);
        CHECK(e.extrapolated == 0.0);
    }
    SUBCASE("incomplete: a missing level, two levels, h not decreasing") {
        CHECK(estimate_convergence(h, {1.0, NAN, 1.2}).status == "incomplete");
        CHECK(std::isnan(estimate_convergence(h, {1.0, NAN, 1.2}).error));
        CHECK(estimate_convergence({0.2, 0.1}, {1.0, 1.1}).status == "incomplete");
        CHECK(estimate_convergence({0.1, 0.2, 0.4}, {1.0, 1.1, 1.15}).status == "incomplete");
    }
}
