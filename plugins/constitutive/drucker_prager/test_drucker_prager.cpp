// drucker_prager: single-point (no SPH) strain-driven tests of the return mapping against
// closed forms (VERIFICATION A.6), and one batch call through the loader.
//
// The references are closed forms written out at phi = 30 deg, where tan(phi) = 1/sqrt(3)
// and sin(phi) = 1/2, so that no reference is computed by the code under test:
//   plane-strain fit  alpha = 1/sqrt(39),     k = 3c/sqrt(13)
//   compression cone  alpha = 2/(5 sqrt(3)),  k = 6c/5
//   extension cone    alpha = 2/(7 sqrt(3)),  k = 6c/7
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "../../../tests/test_util.hpp"
#include "drucker_prager.hpp"
#include "seisph/errors.hpp"
#include "seisph/registry.hpp"

using namespace seisph;
namespace dp = seisph::drucker_prager;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
// Relative, return mapping (VERIFICATION A.6). doctest's Approx compares against
// epsilon * (scale + max |value|) with scale 1 by default, which is relative for stresses (Pa)
// but absolute for plastic strains of order 1e-2: those checks set scale(0).
constexpr double kTol = 1e-6;
const double kSqrt3 = std::sqrt(3.0);

// E = 10 MPa, nu = 0.3: the yield strains here are ~1 %, far above the 1e-5 increments.
constexpr double kE = 1e7, kNu = 0.3;
constexpr double kG = kE / (2 * (1 + kNu)), kK = kE / (3 * (1 - 2 * kNu));

dp::Params material(double phi, double c, dp::FitKind kind, double psi = 0) {
    const dp::Fit f = dp::fit(phi, c, kind);
    return {kK, kG, f.alpha, f.k, std::sin(psi)};
}

Sym3 iso(double p) {
    return {p, p, p, 0, 0, 0};
}

// Axial compression in y at constant lateral stress sigma_xx = -sigma3, driven by axial strain
// increments; the lateral strain increment x is found by secant iteration each step.
// triaxial: eps_zz = eps_xx = x (sigma_zz = sigma_xx by symmetry); biaxial (plane strain):
// eps_zz = 0 and sigma_zz free. Returns the final stress.
Sym3 drive_axial(const dp::Params& m, double sigma3, bool triaxial, double total, int steps,
                 double* q_max = nullptr) {
    Sym3 s = iso(-sigma3);
    const double da = -total / steps, lam = kK - 2 * kG / 3;
    double dep = 0;
    auto strain = [&](double x) { return Sym3{x, da, triaxial ? x : 0.0, 0, 0, 0}; };
    auto residual = [&](double x) { return dp::update(s, strain(x), m, &dep).xx + sigma3; };
    if (q_max) *q_max = 0;
    for (int n = 0; n < steps; ++n) {
        // elastic guess: d sigma_xx = 0
        double x0 = triaxial ? -lam * da / (2 * (lam + kG)) : -lam * da / (lam + 2 * kG);
        double x1 = 1.5 * x0, r0 = residual(x0), r1 = residual(x1);
        for (int it = 0; it < 100 && std::abs(r1) > 1e-9 * sigma3 && r1 != r0; ++it) {
            const double x2 = x1 - r1 * (x1 - x0) / (r1 - r0);
            x0 = x1, r0 = r1, x1 = x2, r1 = residual(x1);
        }
        REQUIRE(std::abs(r1) <= 1e-9 * sigma3);
        s = dp::update(s, strain(x1), m, &dep);
        if (q_max) *q_max = std::max(*q_max, s.xx - s.yy);
    }
    return s;
}

}  // namespace

TEST_CASE("drucker_prager: the three fits at phi = 30 deg, and zero strength at phi = c = 0") {
    const double phi = 30 * kDeg, c = 10e3;
    const dp::Fit ps = dp::fit(phi, c, dp::FitKind::plane_strain);
    CHECK(ps.alpha == doctest::Approx(1 / std::sqrt(39.0)).epsilon(1e-12));
    CHECK(ps.k == doctest::Approx(3 * c / std::sqrt(13.0)).epsilon(1e-12));
    const dp::Fit cc = dp::fit(phi, c, dp::FitKind::compression_cone);
    CHECK(cc.alpha == doctest::Approx(2 / (5 * kSqrt3)).epsilon(1e-12));
    CHECK(cc.k == doctest::Approx(6 * c / 5).epsilon(1e-12));
    const dp::Fit ec = dp::fit(phi, c, dp::FitKind::extension_cone);
    CHECK(ec.alpha == doctest::Approx(2 / (7 * kSqrt3)).epsilon(1e-12));
    CHECK(ec.k == doctest::Approx(6 * c / 7).epsilon(1e-12));

    for (auto kind :
         {dp::FitKind::plane_strain, dp::FitKind::compression_cone, dp::FitKind::extension_cone}) {
        const dp::Fit z = dp::fit(0, 0, kind);
        CHECK(z.alpha == 0);
        CHECK(z.k == 0);
        // no strength: any shear is removed, the mean stress is elastic
        double dep = 0;
        const Sym3 out = dp::update(iso(-100e3), {0, 0, 0, 1e-3, 0, 0}, material(0, 0, kind), &dep);
        CHECK(out.xy == doctest::Approx(0).epsilon(1e-12));
        CHECK(out.xx == doctest::Approx(-100e3).epsilon(1e-12));
        CHECK(std::isfinite(dep));
    }
    // f = sqrt(J2) + alpha I1 - k at a known state: sxx = -100 kPa, tau = 30 kPa
    const Sym3 st{-100e3, -100e3, -100e3, 30e3, 0, 0};
    CHECK(dp::yield(st, ps) ==
          doctest::Approx(30e3 - 300e3 / std::sqrt(39.0) - 30e3 / std::sqrt(13.0)));
}

TEST_CASE(
    "drucker_prager: simple shear from p0 = 100 kPa reaches tau = 3 alpha p0 + k = 48.04 kPa") {
    const dp::Params m = material(30 * kDeg, 0, dp::FitKind::plane_strain);
    const double p0 = 100e3, tau_f = 3 * p0 / std::sqrt(39.0);  // 48.038 kPa
    CHECK(tau_f == doctest::Approx(48.04e3).epsilon(1e-4));     // VERIFICATION A.6, rounded
    Sym3 s = iso(-p0);
    const double dg = 1e-4;  // engineering shear strain per step; yield at gamma = 1.25e-2
    double gamma = 0, eps_p = 0, dep = 0;
    for (int n = 0; n < 500; ++n) {
        s = dp::update(s, {0, 0, 0, 0.5 * dg, 0, 0}, m, &dep);
        gamma += dg, eps_p += dep;
        // tau = min(G gamma, tau_f); the normal stresses do not change (psi = 0, no volume change)
        REQUIRE(s.xy == doctest::Approx(std::min(kG * gamma, tau_f)).epsilon(kTol));
        REQUIRE(s.xx == doctest::Approx(-p0).epsilon(kTol));
        REQUIRE(s.zz == doctest::Approx(-p0).epsilon(kTol));
    }
    // eps_p is the plastic engineering shear strain: gamma - tau_f/G
    CHECK(eps_p == doctest::Approx(gamma - tau_f / kG).epsilon(kTol).scale(0));

    // phi = 0 (alpha = 0, Tresca-like), c = 10 kPa: tau_f = k = c with the plane-strain fit
    const dp::Params t = material(0, 10e3, dp::FitKind::plane_strain);
    Sym3 st = iso(-p0);
    for (int n = 0; n < 100; ++n) st = dp::update(st, {0, 0, 0, 0.5 * dg, 0, 0}, t, &dep);
    CHECK(st.xy == doctest::Approx(10e3).epsilon(kTol));
    CHECK(st.xx == doctest::Approx(-p0).epsilon(kTol));
}

TEST_CASE(
    "drucker_prager: shear with compression, psi = 10 deg, follows the rate form (K in dlambda)") {
    // The limit tests above end on the cone whatever dlambda is (scaling back puts them there),
    // so this path checks the flow rule itself. Increment: d gamma = 1e-4 with a volumetric
    // strain d eps_v = -0.2 d gamma. The normal deviator stays zero, so s is pure xy and every
    // rate is constant: elastic, p = p0 + 0.2 K gamma, tau = G gamma, up to
    //   gamma_y = (3 alpha p0 + k)/(G - 0.6 alpha K);
    // then, from VERIFICATION A.6 with s:d eps = tau d gamma and sqrt(J2) = tau,
    //   dlambda/dgamma = (G - 0.6 alpha K)/(27 alpha K sin(psi) + G),
    //   dp/dgamma = 0.2 K + 9 K sin(psi) dlambda/dgamma,  tau = 3 alpha p + k.
    // (Without the K in the numerator, dlambda/dgamma = (G - 0.6 alpha)/(...) and p would
    // grow about 18 % faster.)
    const double psi = 10 * kDeg, c = 5e3, p0 = 100e3, dg = 1e-4;
    const dp::Params m = material(30 * kDeg, c, dp::FitKind::plane_strain, psi);
    const double alpha = 1 / std::sqrt(39.0), k = 3 * c / std::sqrt(13.0);
    const double gy = (3 * alpha * p0 + k) / (kG - 0.6 * alpha * kK);
    const double lam_rate = (kG - 0.6 * alpha * kK) / (27 * alpha * kK * std::sin(psi) + kG);
    const double p_rate = 0.2 * kK + 9 * kK * std::sin(psi) * lam_rate;
    Sym3 s = iso(-p0);
    double gamma = 0, eps_p = 0, dep = 0;
    for (int n = 0; n < 400; ++n) {
        const double dv = -0.2 * dg;
        s = dp::update(s, {dv / 3, dv / 3, dv / 3, 0.5 * dg, 0, 0}, m, &dep);
        gamma += dg, eps_p += dep;
        const double py = p0 + 0.2 * kK * gy;
        const double p = gamma < gy ? p0 + 0.2 * kK * gamma : py + p_rate * (gamma - gy);
        const double tau = gamma < gy ? kG * gamma : 3 * alpha * p + k;
        REQUIRE(-mean_stress(s) == doctest::Approx(p).epsilon(kTol));
        REQUIRE(s.xy == doctest::Approx(tau).epsilon(kTol));
        REQUIRE(s.xx - s.yy == doctest::Approx(0).epsilon(kTol * p));
    }
    REQUIRE(gamma > 2 * gy);  // well into plastic flow
    CHECK(eps_p == doctest::Approx(lam_rate * (gamma - gy)).epsilon(kTol).scale(0));
}

TEST_CASE(
    "drucker_prager: triaxial compression at sigma3 = 100 kPa, q_f = (3 alpha sigma3 + k)/(1/sqrt3 "
    "- alpha)") {
    // q = sigma_lateral - sigma_axial (= sigma1 - sigma3 in compression); sqrt(J2) = q/sqrt(3).
    const double s3 = 100e3, phi = 30 * kDeg;
    struct Case {
        dp::FitKind kind;
        double c, closed, doc;  // closed form, VERIFICATION A.6 value (rounded)
    };
    const Case cases[] = {
        {dp::FitKind::compression_cone, 0, 200e3, 200.0e3},  // (2/5)/(3/5) * 3 sigma3 = MC
        {dp::FitKind::plane_strain, 0, 3 * s3 / (std::sqrt(13.0) - 1), 115.1e3},
        {dp::FitKind::extension_cone, 0, 120e3, 120.0e3},  // (2/7)/(5/7) * 3 sigma3
        {dp::FitKind::compression_cone, 10e3, 200e3 + 10e3 * 2 * kSqrt3, 234.6e3},
        {dp::FitKind::plane_strain, 10e3, (3 * s3 + 3 * kSqrt3 * 10e3) / (std::sqrt(13.0) - 1),
         135.1e3},
    };
    for (const Case& cs : cases) {
        CAPTURE(static_cast<int>(cs.kind));
        CAPTURE(cs.c);
        CHECK(cs.closed == doctest::Approx(cs.doc).epsilon(5e-4));
        const dp::Params m = material(phi, cs.c, cs.kind);
        double q_max = 0;
        const Sym3 s = drive_axial(m, s3, true, 0.05, 5000, &q_max);
        CHECK(s.xx == doctest::Approx(-s3).epsilon(kTol));
        CHECK(s.zz == doctest::Approx(-s3).epsilon(kTol));
        CHECK(s.xx - s.yy == doctest::Approx(cs.closed).epsilon(kTol));
        CHECK(q_max <= cs.closed * (1 + kTol));  // perfectly plastic: no peak above the limit
    }
}

TEST_CASE(
    "drucker_prager: biaxial plane strain, psi = 0, each fit: q_f = 2 (k + 3 alpha sigma3) / (1 - "
    "3 "
    "alpha)") {
    // Here q = sigma1 - sigma3, the in-plane principal stress difference (not sqrt(3 J2)).
    // At steady plastic flow eps_zz = 0 and psi = 0 give s_zz = 0, so sigma_zz = (s1 + s3)/2,
    // sqrt(J2) = q/2 and I1 = -3 (sigma3 + q/2): f = 0 gives q = 2 (k + 3 alpha sigma3)/(1 - 3
    // alpha), for any alpha. At phi = 30 deg, c = 0, sigma3 = 100 kPa, written out:
    //   plane strain      6 sigma3 / (sqrt(39) - 3)     = 184.90 kPa (MC: 200 kPa)
    //   compression cone  12 sigma3 / (5 sqrt(3) - 6)   = 451.0 kPa
    //   extension cone    12 sigma3 / (7 sqrt(3) - 6)   = 195.9 kPa
    // and with c = 10 kPa on the plane-strain fit (k = 3c/sqrt(13)) 2 (k + 3 sigma3/sqrt(39)) /
    // (1 - 3/sqrt(39)) = 217.0 kPa.
    const double s3 = 100e3, c = 10e3;
    struct Case {
        dp::FitKind kind;
        double c, closed, doc;  // closed form, its value rounded
    };
    const double s39 = std::sqrt(39.0);
    const Case cases[] = {
        {dp::FitKind::plane_strain, 0, 6 * s3 / (s39 - 3), 184.9e3},
        {dp::FitKind::compression_cone, 0, 12 * s3 / (5 * kSqrt3 - 6), 451.0e3},
        {dp::FitKind::extension_cone, 0, 12 * s3 / (7 * kSqrt3 - 6), 195.9e3},
        {dp::FitKind::plane_strain, c, 2 * (3 * c / std::sqrt(13.0) + 3 * s3 / s39) / (1 - 3 / s39),
         217.0e3},
    };
    for (const Case& cs : cases) {
        CAPTURE(static_cast<int>(cs.kind));
        CAPTURE(cs.c);
        CHECK(cs.closed == doctest::Approx(cs.doc).epsilon(5e-4));
        const dp::Params m = material(30 * kDeg, cs.c, cs.kind);
        // The limit is approached asymptotically: sigma_zz relaxes towards (s1 + s3)/2 by a
        // factor of about 3.6 per 2 % of axial strain (here E = 10 MPa, plane-strain fit; more
        // slowly for the compression cone, still 5e-4 short of q_f at 30 %), independent of
        // the increment size, so the test drives to 60 % to be inside 1e-6 for every fit.
        const Sym3 s = drive_axial(m, s3, false, 0.6, 20000);
        CHECK(s.xx == doctest::Approx(-s3).epsilon(kTol));
        CHECK(s.xx - s.yy == doctest::Approx(cs.closed).epsilon(kTol));
        CHECK(s.zz == doctest::Approx(0.5 * (s.xx + s.yy)).epsilon(kTol));
    }
}

TEST_CASE("drucker_prager: a trial stress beyond the apex returns to I1 = k/alpha, s = 0") {
    const double c = 10e3;
    const dp::Params m = material(30 * kDeg, c, dp::FitKind::plane_strain);
    const double i1_apex = 3 * kSqrt3 * c;  // k/alpha = (3c/sqrt13) sqrt39 = 3 sqrt3 c = 51.96 kPa
    double dep = 0;
    // from rest, a large expansion with shear
    const Sym3 a = dp::update(iso(0), {0.01, 0.008, 0.006, 0.002, 0, 0}, m, &dep);
    // a state already beyond the apex with no strain increment
    const Sym3 b = dp::update({80e3, 60e3, 40e3, 20e3, 5e3, -5e3}, {}, m, &dep);
    for (const Sym3& s : {a, b}) {
        CHECK(s.trace() == doctest::Approx(i1_apex).epsilon(kTol));
        CHECK(std::sqrt(j2(s)) == doctest::Approx(0).epsilon(1e-9 * i1_apex));
        CHECK(s.xy == doctest::Approx(0).epsilon(1e-9 * i1_apex));
    }
}

TEST_CASE("drucker_prager: unloading from a yielded state is elastic") {
    const dp::Params m = material(30 * kDeg, 0, dp::FitKind::plane_strain);
    Sym3 s = iso(-100e3);
    double dep = 0;
    for (int n = 0; n < 300; ++n)
        s = dp::update(s, {0, 0, 0, 0.5e-4, 0, 0}, m, &dep);  // gamma = 3 %
    REQUIRE(dp::yield(s, {m.alpha, m.k}) == doctest::Approx(0).epsilon(1e-9 * 100e3));
    // reverse shear, and isotropic compression, from the yielded state
    const Sym3 incs[] = {
        {0, 0, 0, -0.5e-4, 0, 0}, {-1e-4, -1e-4, -1e-4, 0, 0, 0}, {-2e-4, 1e-4, 0, -1e-4, 0, 0}};
    for (const Sym3& de : incs) {
        const Sym3 out = dp::update(s, de, m, &dep);
        const double lam = kK - 2 * kG / 3, ev = de.trace();
        CHECK(dep == 0);
        CHECK(out.xx - s.xx == doctest::Approx(lam * ev + 2 * kG * de.xx).epsilon(kTol));
        CHECK(out.yy - s.yy == doctest::Approx(lam * ev + 2 * kG * de.yy).epsilon(kTol));
        CHECK(out.zz - s.zz == doctest::Approx(lam * ev + 2 * kG * de.zz).epsilon(kTol));
        CHECK(out.xy - s.xy == doctest::Approx(2 * kG * de.xy).epsilon(kTol));
    }
}

TEST_CASE("drucker_prager: through the loader, eps_p is registered and grows beyond yield") {
    Registry r;
    test::use_build_plugins(r);
    const double E = 1e8, nu = 0.3, G = E / (2 * (1 + nu));
    ParamValues p;
    p.set("young_modulus", E);
    p.set("poisson_ratio", nu);
    p.set("friction_angle", 30 * kDeg);  // radians, as the config layer passes it
    p.set("cohesion", 0.0);
    p.set("dilatancy_angle", 0.0);
    p.set("fit", std::string("plane_strain"));
    auto model = r.make_constitutive("drucker_prager", p);
    CHECK(model->elastic().shear == doctest::Approx(G));
    CHECK(model->elastic().bulk == doctest::Approx(E / (3 * (1 - 2 * nu))));

    ParticleStore ps;
    const FieldId fs = ps.add_field(field::stress, kStressComponents),
                  fl = ps.add_field(field::velgrad, kDim * kDim),
                  fr = ps.add_field(field::rho, 1, 2000);
    model->bind(ps);
    const FieldId fe = ps.find(field::eps_p);
    REQUIRE(fe >= 0);
    CHECK(ps.components(fe) == 1);
    ps.append(Kind::soil, 0, 0);
    ps.append(Kind::soil, 0, 0);
    for (int k = 0; k < 3; ++k) ps.data(fs, k)[0] = ps.data(fs, k)[1] = -100e3;
    // particle 0: dv_x/dy = 2e-2 /s (gamma = 1e-2 per step, yield at 1.25e-3);
    // particle 1: dv_x/dy = 1e-4 /s (gamma = 5e-5, elastic)
    ps.data(fl, 1)[0] = 2e-2;
    ps.data(fl, 1)[1] = 1e-4;
    StressBatch b;
    b.store = &ps;
    const std::vector<std::uint32_t> idx = {0, 1};
    b.index = idx;
    b.dt = 0.5;
    for (int k = 0; k < kStressComponents; ++k) b.s[k] = ps.data(fs, k);
    for (int k = 0; k < kDim * kDim; ++k) b.L[k] = ps.data(fl, k);
    b.rho = ps.data(fr);
    const double tau_f = 300e3 / std::sqrt(39.0);
    model->update(b);
    CHECK(ps.data(fs, 3)[0] == doctest::Approx(tau_f).epsilon(kTol));
    CHECK(ps.data(fe)[0] == doctest::Approx(1e-2 - tau_f / G).epsilon(kTol).scale(0));
    CHECK(ps.data(fs, 3)[1] == doctest::Approx(G * 5e-5).epsilon(kTol));
    CHECK(ps.data(fe)[1] == 0);
    model->update(b);  // a second step is fully plastic
    CHECK(ps.data(fs, 3)[0] == doctest::Approx(tau_f).epsilon(kTol));
    CHECK(ps.data(fe)[0] == doctest::Approx(2e-2 - tau_f / G).epsilon(kTol).scale(0));

    // dilatancy above friction is refused, as bad input (PluginError is an InputError)
    p.set("dilatancy_angle", 35 * kDeg);
    std::string msg;
    try {
        r.make_constitutive("drucker_prager", p);
    } catch (const InputError& e) {
        msg = e.what();
    }
    CHECK(msg.find("dilatancy_angle (35 deg) must not exceed friction_angle (30 deg)") !=
          std::string::npos);
}

TEST_CASE("drucker_prager: the elastic fraction of a step that crosses the cone, closed form") {
    // Against bisection on f written out here: states inside the cone, increments that end
    // outside it, for each fit, with and without cohesion, in 3D stress space.
    std::uint64_t seed = 12345;
    auto uniform = [&seed](double lo, double hi) {  // xorshift64*, deterministic
        seed ^= seed >> 12, seed ^= seed << 25, seed ^= seed >> 27;
        const double u = static_cast<double>((seed * 2685821657736338717ULL) >> 11) * 0x1.0p-53;
        return lo + (hi - lo) * u;
    };
    int tried = 0, crossed = 0, on_cone = 0;
    for (dp::FitKind kind :
         {dp::FitKind::plane_strain, dp::FitKind::compression_cone, dp::FitKind::extension_cone})
        for (double c : {0.0, 20e3}) {
            const dp::Fit cone = dp::fit(30 * kDeg, c, kind);
            for (int n = 0; n < 2000; ++n) {
                const double p = uniform(1e3, 300e3);
                const Sym3 s = {-p + uniform(-0.5, 0.5) * p, -p + uniform(-0.5, 0.5) * p,
                                -p + uniform(-0.5, 0.5) * p, uniform(-0.3, 0.3) * p,
                                uniform(-0.3, 0.3) * p,      uniform(-0.3, 0.3) * p};
                const double m = uniform(0.01, 2.0) * p;
                const Sym3 ds = {uniform(-1, 1) * m, uniform(-1, 1) * m, uniform(-1, 1) * m,
                                 uniform(-1, 1) * m, uniform(-1, 1) * m, uniform(-1, 1) * m};
                ++tried;
                auto f = [&](double r) {
                    const Sym3 t = {s.xx + r * ds.xx, s.yy + r * ds.yy, s.zz + r * ds.zz,
                                    s.xy + r * ds.xy, s.xz + r * ds.xz, s.yz + r * ds.yz};
                    return std::sqrt(j2(t)) + cone.alpha * t.trace() - cone.k;
                };
                if (!(f(0) < 0 && f(1) >= 0)) continue;
                ++crossed;
                double lo = 0, hi = 1;
                while (hi - lo > 1e-14) (f(0.5 * (lo + hi)) < 0 ? lo : hi) = 0.5 * (lo + hi);
                const double r = dp::elastic_fraction(s, ds, cone);
                CAPTURE(n);
                REQUIRE(r == doctest::Approx(hi).epsilon(1e-9).scale(0));
            }
            // A state the scaling back has put on the cone (sqrt(J2) = 180 kPa, above every
            // cone here at I1 = -300 kPa): no elastic part.
            const Sym3 s = dp::correct({0, -200e3, -100e3, 150e3, 0, 0}, cone);
            on_cone += dp::elastic_fraction(s, {-1e3, 1e3, 0, 1e3, 0, 0}, cone) == 0.0;
        }
    MESSAGE(crossed << " of " << tried << " random steps cross the cone");
    CHECK(crossed > 1000);
    CHECK(on_cone == 6);
}
