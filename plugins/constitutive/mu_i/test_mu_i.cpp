// mu_i: single-point (no SPH) strain-driven tests of the elasto-viscoplastic mu(I) update against
// closed forms, and one batch call through the loader.
//
// The references are written out here, never taken from the code under test:
//   mu(I) = mu_s + (mu_2 - mu_s) / (I0 / I + 1)          (Jop, Forterre & Pouliquen 2006)
// with Jop et al.'s glass beads mu_s = 0.38, mu_2 = 0.64, I0 = 0.279, d = 0.5 mm,
// rho_s = 2450 kg/m^3; the Drucker-Prager cone sqrt(J2) = -alpha I1 with alpha = mu_s / 3;
// Hooke's law with slope 2G in shear.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "../../../tests/test_util.hpp"
#include "../drucker_prager/drucker_prager.hpp"
#include "mu_i.hpp"
#include "seisph/errors.hpp"
#include "seisph/registry.hpp"

using namespace seisph;
namespace mi = seisph::mu_i;
namespace dp = seisph::drucker_prager;

namespace {

// E = 10 MPa, nu = 0.3
constexpr double kE = 1e7, kNu = 0.3;
constexpr double kG = kE / (2 * (1 + kNu)), kK = kE / (3 * (1 - 2 * kNu));

// Jop et al. (2006) glass beads.
constexpr double kMuS = 0.38, kMu2 = 0.64, kI0 = 0.279, kD = 0.5e-3, kRhoS = 2450.0;

mi::Params glass() {
    return {kK, kG, kMuS, kMu2, kI0, kD, kRhoS};
}

// The closed form, written out (not mi::friction).
double mu_closed(double I) {
    return kMuS + (kMu2 - kMuS) / (kI0 / I + 1);
}

Sym3 iso(double p) {
    return {-p, -p, -p, 0, 0, 0};
}

// Simple shear v_x = gdot y: D_xy = gdot / 2, no volume change.
Sym3 shear_increment(double gdot, double dt) {
    return {0, 0, 0, 0.5 * gdot * dt, 0, 0};
}

}  // namespace

TEST_CASE("mu_i: steady simple shear at imposed gdot and p gives tau/p = mu(I) at I = 1e-3 ... 1") {
    // At a steady state tau is constant, so the elastic rate G gdot is cancelled by the plastic
    // rate: gdot_p = gdot, and the return's tau = mu(I(gdot_p)) p is mu(I) of the imposed rate,
    // whatever dt. p stays at p0: the flow is isochoric and the normal stresses are not touched.
    const double p0 = 10e3;
    const mi::Params m = glass();
    for (double dt : {1e-5, 1e-4}) {
        for (double I : {1e-3, 1e-2, 0.1, 1.0}) {
            const double gdot = I * std::sqrt(p0 / kRhoS) / kD;  // I = gdot d / sqrt(p / rho_s)
            Sym3 s = iso(p0);
            mi::Step st;
            for (int n = 0; n < 4000; ++n) {
                st = mi::update(s, shear_increment(gdot, dt), dt, m);
                s = st.stress;
            }
            const double mu = s.xy / p0, want = mu_closed(I);
            MESSAGE("dt = " << dt << " s, I = " << I << " (gdot = " << gdot
                            << " /s): tau/p = " << mu << ", closed form mu(I) = " << want
                            << ", rel. error " << (mu - want) / want
                            << "; gdot_p/gdot = " << st.d_gamma_p / dt / gdot);
            CHECK(st.state == mi::State::flowing);
            CHECK(mu == doctest::Approx(want).epsilon(1e-9));
            CHECK(st.d_gamma_p / dt == doctest::Approx(gdot).epsilon(1e-9));
            CHECK(st.inertial == doctest::Approx(I).epsilon(1e-9));
            CHECK(-mean_stress(s) == doctest::Approx(p0).epsilon(1e-12));
            CHECK(s.xx == doctest::Approx(-p0).epsilon(1e-12));
            CHECK(s.zz == doctest::Approx(-p0).epsilon(1e-12));
        }
    }
}

TEST_CASE("mu_i: I -> 0 gives the Drucker-Prager cone sqrt(J2) = mu_s p (alpha = mu_s / 3)") {
    // Quasi-static simple shear from p0 = 100 kPa at gdot = 1e-6 /s: I = 7.8e-11, so
    // tau/p - mu_s = (mu_2 - mu_s) I / (I0 + I) = 7e-11. With mu_s = 3 alpha of the
    // drucker_prager plugin's plane-strain fit at phi = 30 deg (alpha = 1/sqrt(39)), the cone is
    // that plugin's: tau_f = 3 p0 / sqrt(39) = 48.038 kPa (its closed form, VERIFICATION A.6).
    const double p0 = 100e3, gdot = 1e-6, dt = 1.0;
    const double mu_s = 3 / std::sqrt(39.0), tau_f = 3 * p0 / std::sqrt(39.0);
    mi::Params m = glass();
    m.mu_s = mu_s, m.mu_2 = mu_s + (kMu2 - kMuS);
    const dp::Params d{kK, kG, 1 / std::sqrt(39.0), 0, 0};
    Sym3 s = iso(p0), sd = iso(p0);
    double dep = 0, gamma = 0;
    for (int n = 0; n < 14000; ++n) {  // yield at gamma = tau_f / G = 1.25e-2: 12,490 steps
        s = mi::update(s, shear_increment(gdot, dt), dt, m).stress;
        sd = dp::update(sd, shear_increment(gdot, dt), d, &dep);
        gamma += gdot * dt;
        // elastic up to the cone, then on it: tau = min(G gamma, tau_f) (to the cone's I ~ 1e-10)
        REQUIRE(s.xy == doctest::Approx(std::min(kG * gamma, tau_f)).epsilon(1e-9));
    }
    MESSAGE("quasi-static mu_i tau = " << s.xy << " Pa, drucker_prager tau = " << sd.xy
                                       << " Pa, closed form 3 p0/sqrt(39) = " << tau_f << " Pa");
    CHECK(s.xy == doctest::Approx(tau_f).epsilon(1e-9));
    CHECK(s.xy == doctest::Approx(sd.xy).epsilon(1e-9));

    // Anywhere in stress space: random compressive states pushed past the cone by random strain
    // increments, with grains so small that I ~ 0, return onto sqrt(J2) = mu_s p at the trial's
    // pressure, i.e. onto the DP cone f = sqrt(J2) + (mu_s / 3) I1 = 0.
    mi::Params q = glass();
    q.d = 1e-15;  // I = gdot d sqrt(rho_s / p) ~ 1e-12 at these rates
    const dp::Fit cone{kMuS / 3, 0};
    std::uint64_t seed = 7;
    auto uniform = [&seed](double lo, double hi) {  // xorshift64*, deterministic
        seed ^= seed >> 12, seed ^= seed << 25, seed ^= seed >> 27;
        const double u = static_cast<double>((seed * 2685821657736338717ULL) >> 11) * 0x1.0p-53;
        return lo + (hi - lo) * u;
    };
    int flowed = 0;
    double worst = 0;
    for (int n = 0; n < 2000; ++n) {
        const double p = uniform(1e3, 300e3);
        const Sym3 s0 = {-p + uniform(-0.2, 0.2) * p, -p + uniform(-0.2, 0.2) * p,
                         -p + uniform(-0.2, 0.2) * p, uniform(-0.2, 0.2) * p,
                         uniform(-0.2, 0.2) * p,      uniform(-0.2, 0.2) * p};
        // mostly deviatoric (a volume change of up to 20 % of the shear part)
        const double e = uniform(0.0, 0.5) * p / kG;
        Sym3 de = {uniform(-1, 1) * e, uniform(-1, 1) * e, uniform(-1, 1) * e,
                   uniform(-1, 1) * e, uniform(-1, 1) * e, uniform(-1, 1) * e};
        const double ev = uniform(-0.2, 0.2) * e - de.trace() / 3;
        de.xx += ev, de.yy += ev, de.zz += ev;
        const mi::Step st = mi::update(s0, de, 1e-3, q);
        if (st.state != mi::State::flowing) continue;
        ++flowed;
        const Sym3 tr = dp::axpy(s0, 1.0, seisph::elastic_increment(de, kK, kG));
        CHECK(mean_stress(st.stress) == doctest::Approx(mean_stress(tr)).epsilon(1e-12));
        const double f = dp::yield(st.stress, cone) / p;
        worst = std::max(worst, std::abs(f));
    }
    MESSAGE(flowed << " of 2000 random steps flow; largest |f|/p on the DP cone alpha = mu_s/3: "
                   << worst);
    CHECK(flowed > 500);
    CHECK(worst < 1e-9);
}

TEST_CASE(
    "mu_i: I -> 0 in plane-strain biaxial compression is Mohr-Coulomb with sin(phi) = mu_s: "
    "q_f = 2 mu_s sigma3 / (1 - mu_s)") {
    // Axial compression in y at constant sigma_xx = -sigma3, eps_zz = 0, quasi-static (grains so
    // small that I ~ 1e-13). At steady flow the isochoric plastic rate, coaxial with s, and
    // eps_zz = 0 drive s_zz to 0, so sigma_zz = (sigma1 + sigma3)/2 = p and sqrt(J2) =
    // (sigma1 - sigma3)/2 = q/2: q/2 = mu_s (sigma3 + q/2), q = 2 mu_s sigma3 / (1 - mu_s), the
    // Mohr-Coulomb limit (sigma1 - sigma3)/(sigma1 + sigma3) = sin(phi) with sin(phi) = mu_s.
    // At mu_s = 0.38, sigma3 = 100 kPa: 122.58 kPa. The approach is asymptotic (sigma_zz relaxes
    // as in the drucker_prager test), so the test drives to 60 % axial strain.
    mi::Params m = glass();
    m.d = 1e-15;
    const double s3 = 100e3, total = 0.6, dt = 1e-3;
    const int steps = 20000;
    const double da = -total / steps, lam = kK - 2 * kG / 3;
    Sym3 s = iso(s3);
    auto strain = [&](double x) { return Sym3{x, da, 0, 0, 0, 0}; };
    auto residual = [&](double x) { return mi::update(s, strain(x), dt, m).stress.xx + s3; };
    for (int n = 0; n < steps; ++n) {
        double x0 = -lam * da / (lam + 2 * kG), x1 = 1.5 * x0;  // elastic guess: d sigma_xx = 0
        double r0 = residual(x0), r1 = residual(x1);
        for (int it = 0; it < 100 && std::abs(r1) > 1e-9 * s3 && r1 != r0; ++it) {
            const double x2 = x1 - r1 * (x1 - x0) / (r1 - r0);
            x0 = x1, r0 = r1, x1 = x2, r1 = residual(x1);
        }
        REQUIRE(std::abs(r1) <= 1e-9 * s3);
        s = mi::update(s, strain(x1), dt, m).stress;
    }
    const double q = s.xx - s.yy, want = 2 * kMuS * s3 / (1 - kMuS);
    MESSAGE("biaxial plane strain, I ~ 0: q = "
            << q << " Pa, closed form 2 mu_s sigma3 / (1 - mu_s) = " << want << " Pa; sigma_zz = "
            << s.zz << " Pa against (sigma1 + sigma3)/2 = " << 0.5 * (s.xx + s.yy) << " Pa");
    CHECK(s.xx == doctest::Approx(-s3).epsilon(1e-6));
    CHECK(q == doctest::Approx(want).epsilon(1e-6));
    CHECK(s.zz == doctest::Approx(0.5 * (s.xx + s.yy)).epsilon(1e-6));
}

TEST_CASE("mu_i: unloading is elastic, slope 2G, once the trial is below mu_s p") {
    const mi::Params m = glass();
    const double p0 = 10e3, dt = 1e-5, lam = kK - 2 * kG / 3;
    auto hooke = [&](const Sym3& from, const Sym3& de, const mi::Step& st) {
        const double ev = de.trace();
        CHECK(st.state == mi::State::elastic);
        CHECK(st.d_gamma_p == 0);
        CHECK(st.stress.xx - from.xx == doctest::Approx(lam * ev + 2 * kG * de.xx).epsilon(1e-9));
        CHECK(st.stress.yy - from.yy == doctest::Approx(lam * ev + 2 * kG * de.yy).epsilon(1e-9));
        CHECK(st.stress.zz - from.zz == doctest::Approx(lam * ev + 2 * kG * de.zz).epsilon(1e-9));
        CHECK(st.stress.xy - from.xy == doctest::Approx(2 * kG * de.xy).epsilon(1e-9));
    };
    // 1. After quasi-static plastic loading (gdot = 1e-6 /s, on the static cone tau = mu_s p):
    //    any increment that unloads is elastic.
    Sym3 s = iso(p0);
    for (int n = 0; n < 2000; ++n) s = mi::update(s, shear_increment(1e-6, 1.0), 1.0, m).stress;
    REQUIRE(s.xy / p0 == doctest::Approx(kMuS).epsilon(1e-9));
    const Sym3 incs[] = {{0, 0, 0, -0.5e-5, 0, 0},
                         {-1e-4, -1e-4, -1e-4, 0, 0, 0},
                         {-2e-5, 1e-5, -1e-5, -1e-5, 0, 0}};
    for (const Sym3& de : incs) hooke(s, de, mi::update(s, de, dt, m));
    // A whole reversed path: tau falls along 2G eps_xy (G gamma) from the cone, 100 steps.
    Sym3 u = s;
    const double tau0 = s.xy, dg = 1e-5;
    for (int n = 1; n <= 100; ++n) {
        const mi::Step st = mi::update(u, {0, 0, 0, -0.5 * dg, 0, 0}, dt, m);
        u = st.stress;
        REQUIRE(st.state == mi::State::elastic);
        REQUIRE(u.xy == doctest::Approx(tau0 - kG * dg * n).epsilon(1e-9));
    }
    MESSAGE("unloading from the static cone: tau "
            << tau0 << " -> " << u.xy << " Pa over a reversed gamma of 1e-3 (G = " << kG << " Pa)");

    // 2. From steady flow at I = 0.1 (tau = mu(0.1) p = 0.4486 p) the stress above mu_s p is a
    //    rate-dependent overstress: a reversed increment too small to bring the trial below
    //    mu_s p still flows (the overstress relaxes, tau falls by more than G dgamma) ...
    const double gdot = 0.1 * std::sqrt(p0 / kRhoS) / kD;
    Sym3 f = iso(p0);
    for (int n = 0; n < 2000; ++n) f = mi::update(f, shear_increment(gdot, dt), dt, m).stress;
    REQUIRE(f.xy / p0 == doctest::Approx(mu_closed(0.1)).epsilon(1e-9));
    const mi::Step small = mi::update(f, {0, 0, 0, -0.5e-5, 0, 0}, dt, m);
    CHECK(small.state == mi::State::flowing);
    CHECK(small.stress.xy < f.xy - kG * 1e-5);
    CHECK(small.stress.xy > kMuS * p0);
    // ... and one that does (gamma reversed by 2e-4 > (mu(0.1) - mu_s) p / G = 1.78e-4) is
    //    elastic, slope 2G.
    const Sym3 big = {0, 0, 0, -1e-4, 0, 0};
    hooke(f, big, mi::update(f, big, dt, m));
}

TEST_CASE("mu_i: tension separates the grains: stress-free, and no shear without pressure") {
    const mi::Params m = glass();
    const double dt = 1e-5;
    // expansion from p = 1 kPa: the trial mean stress is -1e3 + 3 K 1e-3 = +24 kPa
    const mi::Step a = mi::update(iso(1e3), {1e-3, 1e-3, 1e-3, 2e-4, 0, 0}, dt, m);
    // a state already in tension, no increment
    const mi::Step b = mi::update({5e3, 2e3, 1e3, 3e3, 1e3, -1e3}, {}, dt, m);
    // from the stress-free state, shear alone (p = 0): no strength
    const mi::Step c = mi::update({}, {0, 0, 0, 1e-3, 0, 0}, dt, m);
    for (const mi::Step& st : {a, b, c}) {
        CHECK(st.state == mi::State::separated);
        for (double v :
             {st.stress.xx, st.stress.yy, st.stress.zz, st.stress.xy, st.stress.xz, st.stress.yz})
            CHECK(v == 0.0);
        CHECK(st.d_gamma_p == 0);
    }
    // recompressed from stress-free, isotropically: elastic again, sigma = 3K eps_v / 3 delta
    const mi::Step r = mi::update({}, {-1e-4, -1e-4, -1e-4, 0, 0, 0}, dt, m);
    CHECK(r.state == mi::State::elastic);
    CHECK(r.stress.xx == doctest::Approx(-3e-4 * kK).epsilon(1e-12));
    CHECK(r.stress.xy == 0.0);
}

TEST_CASE("mu_i: a resting state below mu_s p stays elastic: no creep") {
    const mi::Params m = glass();
    const double dt = 1e-5;
    // A K0 state sigma_h = 0.75 sigma_v at sigma_v = -20 kPa: sqrt(J2)/p = 0.17 < mu_s, plus a
    // shear stress of 2 kPa: sqrt(J2)/p = 0.21. Held without straining for 1e5 steps (1 s):
    // nothing moves, bit for bit.
    const Sym3 s0 = {-15e3, -20e3, -15e3, 2e3, 0, 0};
    REQUIRE(std::sqrt(j2(s0)) / (-mean_stress(s0)) < kMuS);
    Sym3 s = s0;
    double gp = 0;
    for (int n = 0; n < 100000; ++n) {
        const mi::Step st = mi::update(s, {}, dt, m);
        REQUIRE(st.state == mi::State::elastic);
        s = st.stress, gp += st.d_gamma_p;
    }
    CHECK(s.xx == s0.xx);
    CHECK(s.yy == s0.yy);
    CHECK(s.zz == s0.zz);
    CHECK(s.xy == s0.xy);
    CHECK(gp == 0);
    // Cyclic straining inside the cone (eps_xy amplitude 6.4e-5, tau = 2 +- 0.49 kPa):
    // Hooke's law at every step and back to the start after whole cycles.
    Sym3 c = s0;
    for (int n = 0; n < 4000; ++n) {
        const double de = 1e-6 * std::cos(2 * std::numbers::pi * n / 400.0);
        const mi::Step st = mi::update(c, {0, 0, 0, de, 0, 0}, dt, m);
        REQUIRE(st.state == mi::State::elastic);
        REQUIRE(st.stress.xy - c.xy == doctest::Approx(2 * kG * de).epsilon(1e-9));
        c = st.stress;
    }
    MESSAGE("after 10 cycles inside the cone: sigma_xy " << c.xy << " Pa (started at " << s0.xy
                                                         << ")");
    CHECK(c.xy == doctest::Approx(s0.xy).epsilon(1e-9));
}

TEST_CASE("mu_i: through the loader, eps_p grows in flow, and mu_2 < mu_s is refused") {
    Registry r;
    test::use_build_plugins(r);
    ParamValues p;
    p.set("young_modulus", kE);
    p.set("poisson_ratio", kNu);
    p.set("mu_s", kMuS);
    p.set("mu_2", kMu2);
    p.set("i0", kI0);
    p.set("grain_diameter", kD);
    p.set("grain_density", kRhoS);
    auto model = r.make_constitutive("mu_i", p);
    CHECK(model->elastic().shear == doctest::Approx(kG));
    CHECK(model->elastic().bulk == doctest::Approx(kK));
    CHECK(model->strength().defined);
    CHECK(model->strength().cohesion == 0);
    // tan(phi) = mu_s = 0.38: phi = 20.8068 deg, in radians across the plugin boundary
    CHECK(model->strength().friction_angle ==
          doctest::Approx(20.8068 * std::numbers::pi / 180).epsilon(1e-5));

    ParticleStore ps;
    const FieldId fs = ps.add_field(field::stress, kStressComponents),
                  fl = ps.add_field(field::velgrad, kDim * kDim),
                  fr = ps.add_field(field::rho, 1, 2000);
    model->bind(ps);
    const FieldId fe = ps.find(field::eps_p);
    REQUIRE(fe >= 0);
    ps.append(Kind::soil, 0, 0);
    ps.append(Kind::soil, 0, 0);
    for (int k = 0; k < 3; ++k) ps.data(fs, k)[0] = ps.data(fs, k)[1] = -10e3;
    // particle 0: dv_x/dy = gdot of I = 0.1 at p = 10 kPa; particle 1: 1e-2 /s, elastic
    const double gdot = 0.1 * std::sqrt(10e3 / kRhoS) / kD, dt = 1e-5;
    ps.data(fl, 1)[0] = gdot;
    ps.data(fl, 1)[1] = 1e-2;
    StressBatch b;
    b.store = &ps;
    const std::vector<std::uint32_t> idx = {0, 1};
    b.index = idx;
    b.dt = dt;
    for (int k = 0; k < kStressComponents; ++k) b.s[k] = ps.data(fs, k);
    for (int k = 0; k < kDim * kDim; ++k) b.L[k] = ps.data(fl, k);
    b.rho = ps.data(fr);
    for (int n = 0; n < 2000; ++n) model->update(b);
    MESSAGE("batch: tau/p = " << ps.data(fs, 3)[0] / 10e3
                              << " against mu(0.1) = " << mu_closed(0.1));
    CHECK(ps.data(fs, 3)[0] / 10e3 == doctest::Approx(mu_closed(0.1)).epsilon(1e-9));
    CHECK(ps.data(fe)[0] > 0.9 * gdot * 2000 * dt);  // nearly all of the shear is plastic
    CHECK(ps.data(fs, 3)[1] == doctest::Approx(kG * 1e-2 * 2000 * dt).epsilon(1e-9));
    CHECK(ps.data(fe)[1] == 0);

    p.set("mu_2", 0.3);
    std::string msg;
    try {
        r.make_constitutive("mu_i", p);
    } catch (const InputError& e) {
        msg = e.what();
    }
    MESSAGE(msg);
    CHECK(msg.find("mu_2 (0.3) must not be below mu_s (0.38)") != std::string::npos);
}
