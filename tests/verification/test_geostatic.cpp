// VERIFICATION.md A.1: the geostatic K0 column, from rest under gravity with damping and from
// direct K0 initialisation. Reference sigma_yy = -rho g (H - y0), sigma_xx = sigma_zz = K0
// sigma_yy, K0 = nu / (1 - nu). Tolerance: 2 % (L2 over the interior, farther than 2 h from a
// surface); settled max |v| < 1e-3 sqrt(g H).
#include <cmath>

#include "run_case.hpp"

using namespace seisph;

namespace {
void check(const test::CaseResult& r) {
    const auto& v = r.verification;
    REQUIRE(v.kind == "geostatic");
    for (const auto& line : v.lines) MESSAGE(line);
    for (const char* c : {"sxx", "syy", "szz"})
        CHECK(v.numbers.at(std::string(c) + "_l2_error") < 0.02);
    CHECK(v.numbers.at("max_velocity_m_s") < 1e-3 * std::sqrt(9.81 * 10.0));
    CHECK(v.passed);
}
}  // namespace

TEST_CASE("geostatic column settles under gravity with damping to the K0 state within 2 %") {
    check(test::run_case("configs/verification/geostatic.toml", {}, "geostatic-rest"));
}

TEST_CASE("geostatic column initialised with K0 stays in the K0 state within 2 %") {
    check(test::run_case("configs/verification/geostatic.toml",
                         {{"initial.stress", "\"k0\""}, {"stages[0].duration", "0.5"}},
                         "geostatic-k0"));
}
