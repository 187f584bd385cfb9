// Limit-equilibrium cross-checks (VERIFICATION.md E.15-E.19). The [lit] and "computed"
// references there come with a tolerance each test states; where a reference was found to
// be off, the comment says so instead of the tolerance being widened.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "seisph/limit_equilibrium.hpp"

using namespace seisph;

namespace {

constexpr double kDeg = std::numbers::pi / 180;
// Table 4 soil of E.15: rho_dry = 2650 / 1.8 kg/m^3, gamma ~ 14.44 kN/m^3.
constexpr double kGammaT4 = 14.44e3;

SlopeSection stand_fail_slope(double c) {
    return SlopeSection::simple(2, 40 * kDeg, kGammaT4, c, 20 * kDeg);
}

// Toe circles only, as the "computed" references of E.17 and E.19 were searched. With the
// rigid base at the toe level a toe circle is admissible only with its centre right above
// the toe (tangent to the base there; any other centre puts the arc below the base), so
// the search is the single column of centres x = x_toe.
CircleSearch toe_circles_only(const SlopeSection& s) {
    CircleSearch g = default_circle_search(s);
    g.x_min = g.x_max = s.toe().x;
    g.nx = 1;
    g.base_tangent_circles = false;
    g.radius_sweep = false;
    return g;
}

void print(const std::string& what, const BishopResult& r) {
    MESSAGE(what << ": FS = " << r.fs << ", centre (" << r.circle.xc << ", " << r.circle.yc
                 << "), R = " << r.circle.R << ", surface cut at x = " << r.x_entry << " .. "
                 << r.x_exit);
}

}  // namespace

TEST_CASE("Bishop: Griffiths & Lane (1999) example 1 gives FS 1.38-1.40 within 3 %") {
    // H = 10 m, 2H:1V, no foundation layer (rigid base at toe level), phi' = 20 deg,
    // c' / (gamma H) = 0.05 with gamma = 20 kN/m^3. References: 1.4 by FE strength reduction,
    // 1.38 from the Bishop & Morgenstern charts [lit]; 3 % on [1.38, 1.40] is [1.339, 1.442].
    const SlopeSection s = SlopeSection::simple(10, std::atan(0.5), 20e3, 10e3, 20 * kDeg);
    const BishopResult r = bishop_search(s);
    REQUIRE(r.ok());
    print("Griffiths & Lane ex. 1, full search", r);
    CHECK(r.fs >= 1.339);
    CHECK(r.fs <= 1.442);
    // The critical circle touches the rigid base (no foundation layer to go deeper into).
    CHECK(r.circle.yc - r.circle.R == doctest::Approx(s.y_base).epsilon(1e-9).scale(10));

    // E.17 "computed": toe circles alone give 1.41 with the centre about 32 m above the toe.
    // Here 1.405 (an independent script with 4000 slices gives 1.4048), centre 31.5 m above.
    // The full search goes 2 % lower, through circles tangent to the base that leave the
    // face just above the toe, which toe circles cannot represent.
    const BishopResult t = bishop_search(s, {}, toe_circles_only(s));
    REQUIRE(t.ok());
    print("Griffiths & Lane ex. 1, toe circles", t);
    CHECK(t.fs == doctest::Approx(1.41).epsilon(0.01));
    CHECK(t.circle.yc == doctest::Approx(32).epsilon(0.05));
    CHECK(r.fs <= t.fs);
}

TEST_CASE("Bishop: the E.19 stand/fail pair stands at c = 3.2 kPa and fails at c = 0.74 kPa") {
    // 2 m at 40 deg, phi = 20 deg, gamma = 14.44 kN/m^3, no foundation layer. The references
    // (FS ~ 1.50 and ~ 0.80) are "computed" with toe circles, not from the literature, so
    // they are checked to +-7 %. This search gives 1.45 and 0.79 (toe circles alone 1.457
    // and 0.809, confirmed by an independent script): the 1.50 quoted for the stand case
    // looks about 3 % high, as from a coarser search; 0.80 agrees.
    const BishopResult stand = bishop_search(stand_fail_slope(3.2e3));
    const BishopResult fail = bishop_search(stand_fail_slope(0.74e3));
    REQUIRE(stand.ok());
    REQUIRE(fail.ok());
    print("E.19 c = 3.2 kPa", stand);
    print("E.19 c = 0.74 kPa", fail);
    CHECK(stand.fs == doctest::Approx(1.50).epsilon(0.07));
    CHECK(fail.fs == doctest::Approx(0.80).epsilon(0.07));
    CHECK(stand.fs > 1.0);
    CHECK(fail.fs < 1.0);

    const SlopeSection s = stand_fail_slope(3.2e3), f = stand_fail_slope(0.74e3);
    CHECK(bishop_search(s, {}, toe_circles_only(s)).fs == doctest::Approx(1.50).epsilon(0.07));
    CHECK(bishop_search(f, {}, toe_circles_only(f)).fs == doctest::Approx(0.80).epsilon(0.07));
}

TEST_CASE("Bishop: a cohesionless slope tends to the infinite-slope limit from above") {
    // c = 0: FS has no length scale, and shallow circles approach a plane parallel to the
    // face, FS -> tan(phi) / tan(beta) (E.16). Any curvature adds resistance, so the limit is
    // approached from above: the searched minimum must lie in [limit, limit (1 + 1 %)].
    const double phi = 25 * kDeg, beta = 30 * kDeg;
    const double limit = std::tan(phi) / std::tan(beta);  // 0.8077
    CHECK(infinite_slope_fs(0, 18e3, phi, beta, 1.0) == doctest::Approx(limit).epsilon(1e-12));
    const SlopeSection s = SlopeSection::simple(20, beta, 18e3, 0, phi);
    const BishopResult r = bishop_search(s);
    REQUIRE(r.ok());
    print("c = 0, long 30 deg slope", r);
    CHECK(r.fs >= limit * (1 - 1e-9));
    CHECK(r.fs <= limit * 1.01);

    // Circles normal to the middle of the face, ever shallower (depth / R = 10 % .. 0.1 %):
    // FS falls monotonically and ends within 0.1 % of the limit.
    const double xm = 10 / std::tan(beta), ym = 10;
    const double nx = -std::sin(beta), ny = std::cos(beta);  // outward normal of the face
    const double R = 5;
    double previous = 1e9;
    for (double depth : {0.5, 0.15, 0.05, 0.015, 0.005}) {
        const SlipCircle c{xm + nx * (R - depth), ym + ny * (R - depth), R};
        const BishopResult b = bishop_fs(s, c);
        REQUIRE(b.ok());
        CHECK(b.fs < previous);
        CHECK(b.fs > limit);
        previous = b.fs;
    }
    CHECK(previous == doctest::Approx(limit).epsilon(1e-3));
}

TEST_CASE("Culmann: critical heights of the E.15 Table 4 soil") {
    // phi = 20 deg, c = 500 Pa, gamma = 14.44 kN/m^3: 4.28 / 1.39 / 0.74 / 0.48 m at
    // 30 / 40 / 50 / 60 deg (E.15, computed, given to 2 decimals; checked to 1 %).
    const double beta[] = {30, 40, 50, 60};
    const double expected[] = {4.28, 1.39, 0.74, 0.48};
    // The cohesion giving H_c = 10 m (H_c is proportional to c): 1.2 / 3.6 / 6.7 / 10.4 kPa,
    // quoted to 0.1 kPa, so checked to the rounding (+-0.05 kPa).
    const double c_for_10m[] = {1.2e3, 3.6e3, 6.7e3, 10.4e3};
    for (int i = 0; i < 4; ++i) {
        const double hc = culmann_critical_height(500, kGammaT4, 20 * kDeg, beta[i] * kDeg);
        CHECK(hc == doctest::Approx(expected[i]).epsilon(0.01));
        CHECK(std::abs(500 * 10 / hc - c_for_10m[i]) <= 50);
    }
    // A slope no steeper than phi has no planar critical height.
    CHECK(std::isinf(culmann_critical_height(500, kGammaT4, 20 * kDeg, 20 * kDeg)));
    // E.15: Culmann is an upper bound. At 1.2 H_c the slope fails by Bishop.
    const double hc40 = culmann_critical_height(500, kGammaT4, 20 * kDeg, 40 * kDeg);
    const BishopResult r =
        bishop_search(SlopeSection::simple(1.2 * hc40, 40 * kDeg, kGammaT4, 500, 20 * kDeg));
    REQUIRE(r.ok());
    CHECK(r.fs < 1);
}

TEST_CASE("Bishop pseudo-static: FS falls with k_h and k_y gives FS = 1") {
    const SlopeSection s = stand_fail_slope(3.2e3);
    double previous = 1e9;
    for (double k : {0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3}) {
        BishopOptions o;
        o.k_h = k;
        const BishopResult r = bishop_search(s, o);
        REQUIRE(r.ok());
        MESSAGE("k_h = " << k << ": FS = " << r.fs);
        CHECK(r.fs < previous);
        previous = r.fs;
    }
    const double ky = yield_coefficient(s);
    BishopOptions o;
    o.k_h = ky;
    const BishopResult at_ky = bishop_search(s, o);
    print("at k_y", at_ky);
    MESSAGE("k_y = " << ky);
    CHECK(ky > 0.05);
    CHECK(at_ky.fs == doctest::Approx(1.0).epsilon(1e-3));
    // A slope that fails under gravity has no positive yield coefficient.
    CHECK(yield_coefficient(stand_fail_slope(0.74e3)) == 0.0);
}

TEST_CASE("Bishop guards: misses, base cuts, steep exits, mirror image, pore pressure") {
    const SlopeSection s = SlopeSection::simple(10, std::atan(0.5), 20e3, 10e3, 20 * kDeg);
    // Above the ground; and past the end of the section (x = 50), where the arc is still
    // under the ground: the mass is not closed by this circle.
    CHECK(bishop_fs(s, {10, 30, 5}).status == CircleStatus::no_slip_mass);
    CHECK(bishop_fs(s, {60, 40, 45}).status == CircleStatus::no_slip_mass);
    // Its lowest point (y = -5) lies under the mass, below the rigid base at y = 0.
    CHECK(bishop_fs(s, {10, 15, 20}).status == CircleStatus::below_base);
    // With a 10 m foundation layer the same circle is admissible.
    const SlopeSection deep = SlopeSection::simple(10, std::atan(0.5), 20e3, 10e3, 20 * kDeg, 10);
    CHECK(bishop_fs(deep, {10, 15, 20}).ok());
    // A low centre makes the arc leave the toe ground at about -80 deg: m_alpha goes to 0
    // (negative normal force) and the circle is rejected rather than given a spurious FS.
    CHECK(bishop_fs(deep, {-7.5, 2, 11}).status == CircleStatus::small_m_alpha);

    // The mirror image of the section gives the same FS for the mirror-image circle.
    SlopeSection m = s;
    m.surface.clear();
    for (auto it = s.surface.rbegin(); it != s.surface.rend(); ++it)
        m.surface.push_back({-it->x, it->y});
    const SlipCircle c{3, 24, 24};
    CHECK(bishop_fs(m, {-c.xc, c.yc, c.R}).fs ==
          doctest::Approx(bishop_fs(s, c).fs).epsilon(1e-12));
    CHECK(bishop_search(m).fs == doctest::Approx(bishop_search(s).fs).epsilon(1e-6));
    BishopOptions o;
    o.k_h = 0.1;
    CHECK(bishop_fs(m, {-c.xc, c.yc, c.R}, o).fs ==
          doctest::Approx(bishop_fs(s, c, o).fs).epsilon(1e-12));

    // Pore pressure (ru) and fewer slices: FS lower with ru; 50 slices within 0.1 % of 1000.
    SlopeSection wet = s;
    wet.ru = 0.2;
    CHECK(bishop_fs(wet, c).fs < bishop_fs(s, c).fs);
    BishopOptions fine;
    fine.n_slices = 1000;
    CHECK(bishop_fs(s, c).fs == doctest::Approx(bishop_fs(s, c, fine).fs).epsilon(1e-3));
}

TEST_CASE("infinite slope: cohesion term against a hand calculation") {
    // beta = 30 deg, phi = 25 deg, c = 5 kPa, gamma = 18 kN/m^3, z = 2 m:
    // 5000 / (18000 * 2 * 0.75 * 0.57735) + 0.46631 / 0.57735 = 0.32075 + 0.80767 = 1.12842.
    CHECK(infinite_slope_fs(5e3, 18e3, 25 * kDeg, 30 * kDeg, 2) ==
          doctest::Approx(1.12842).epsilon(1e-5));
}
