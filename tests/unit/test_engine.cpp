// engine*.cpp: a free 2 m x 1 m elastic block (200 particles, no boundary) for a few steps,
// against what must hold exactly or by hand: rest stays rest, a uniform velocity translates,
// free fall follows symplectic Euler, a free body's momentum is conserved; the step's size and
// clipping, the stage's derived quantities (period, Rayleigh coefficients).
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "../test_util.hpp"
#include "seisph/engine.hpp"
#include "seisph/registry.hpp"

using namespace seisph;

namespace {

// E = 1e7 Pa, nu = 0.3, rho = 2000 kg/m^3: M = E (1 - nu) / ((1 + nu)(1 - 2 nu)) = 1.3462e7 Pa,
// c_p = sqrt(M / rho) = 82.04 m/s; G = E / (2 (1 + nu)) = 3.846e6 Pa, V_s = 43.85 m/s.
constexpr double kE = 1e7, kNu = 0.3, kRho = 2000, kDx = 0.1;
const double kM = kE * (1 - kNu) / ((1 + kNu) * (1 - 2 * kNu)), kG = kE / (2 * (1 + kNu));

const char* kFreeBlock = R"(
[discretisation]
spacing = 0.1

[physics]
gravity = [0.0, 0.0]

[materials.soil]
model = "linear_elastic"
density = 2000.0
young_modulus = 1.0e7
poisson_ratio = 0.3

[bodies.block]
material = "soil"
min = [0.0, 0.0]
max = [2.0, 1.0]

[[stages]]
duration = 1.0
)";

struct Run {
    Registry reg;
    Case c;
    std::unique_ptr<Engine> e;
    explicit Run(const std::vector<Override>& o = {}) {
        test::use_build_plugins(reg);
        c = parse_case(kFreeBlock, "free_block.toml", o, reg);
        e = std::make_unique<Engine>(c, reg);
        e->begin_stage(0);
    }
    const ParticleStore& ps() const { return e->particles(); }
    const double* f(const char* name, int k = 0) const { return ps().data(ps().require(name), k); }
};

double total(const Run& r, const double* x) {
    double s = 0;
    const double* m = r.f(field::mass);
    for (std::size_t i = 0; i < r.ps().size(); ++i) s += m[i] * x[i];
    return s;
}

}  // namespace

TEST_CASE("engine: a free elastic block at rest without gravity stays exactly at rest") {
    Run r;
    Engine& e = *r.e;
    REQUIRE(e.count(Kind::soil) == 200);  // (2 / 0.1) x (1 / 0.1)
    CHECK(e.particles().size() == 200);   // no boundary
    CHECK(e.smoothing_length() == doctest::Approx(1.2 * kDx));
    CHECK(e.sound_speed() == doctest::Approx(std::sqrt(kM / kRho)).epsilon(1e-12));
    double t = 0;
    for (int k = 0; k < 20; ++k) {
        e.step();
        // dt = cfl h / (c_p + |v|max) with |v|max = 0: 0.2 x 0.12 / 82.04 = 2.925e-4 s
        CHECK(e.dt() == doctest::Approx(0.2 * 0.12 / std::sqrt(kM / kRho)).epsilon(1e-12));
        t += e.dt();
    }
    CHECK(e.time() == doctest::Approx(t).epsilon(1e-14));
    CHECK(e.stats().steps == 20);
    const ParticleStore& ps = e.particles();
    const std::size_t n = ps.size();
    for (int d = 0; d < kDim; ++d)
        for (std::size_t i = 0; i < n; ++i) {
            CHECK(r.f(field::pos, d)[i] == r.f(field::pos0, d)[i]);
            CHECK(r.f(field::vel, d)[i] == 0.0);
        }
    for (int k = 0; k < kStressComponents; ++k)
        for (std::size_t i = 0; i < n; ++i) CHECK(r.f(field::stress, k)[i] == 0.0);
    for (std::size_t i = 0; i < n; ++i) {
        CHECK(r.f(field::rho)[i] == kRho);
        CHECK(r.f(field::mass)[i] == doctest::Approx(kRho * kDx * kDx));  // rho dx^2 per metre
    }
    CHECK(e.kinetic_energy() == 0.0);
}

TEST_CASE("engine: a uniform velocity field translates the block by v dt a step, unchanged") {
    Run r(std::vector<Override>{{"bodies.block.velocity", "[1.0, 0.5]"}});
    Engine& e = *r.e;
    const std::size_t n = e.particles().size();
    // KE = M |v|^2 / 2 = (2000 x 2 m^2) x 1.25 / 2 = 2500 J per metre
    CHECK(e.kinetic_energy() == doctest::Approx(2500.0).epsilon(1e-12));
    const double v[2] = {1.0, 0.5};
    e.step();
    const double dt = e.dt();
    for (int d = 0; d < kDim; ++d)
        for (std::size_t i = 0; i < n; ++i) {
            CHECK(r.f(field::pos, d)[i] ==
                  doctest::Approx(r.f(field::pos0, d)[i] + dt * v[d]).epsilon(1e-15));
            CHECK(r.f(field::vel, d)[i] == v[d]);  // no velocity difference: no force
        }
    // Galilean invariance over more steps: still uniform, no stress, x = x0 + t v.
    for (int k = 0; k < 9; ++k) e.step();
    for (int d = 0; d < kDim; ++d)
        for (std::size_t i = 0; i < n; ++i) {
            CHECK(std::abs(r.f(field::pos, d)[i] - (r.f(field::pos0, d)[i] + e.time() * v[d])) <
                  1e-14);
            CHECK(r.f(field::vel, d)[i] == v[d]);
        }
    for (int k = 0; k < kStressComponents; ++k)
        for (std::size_t i = 0; i < n; ++i) CHECK(r.f(field::stress, k)[i] == 0.0);
    CHECK(e.kinetic_energy() == doctest::Approx(2500.0).epsilon(1e-12));
}

TEST_CASE("engine: a free block falls as symplectic Euler does, without internal stress") {
    // v_(n+1) = v_n + dt_n g, y_(n+1) = y_n + dt_n v_(n+1), each particle alike.
    Run r(std::vector<Override>{{"physics.gravity", "[0.0, -9.81]"}});
    Engine& e = *r.e;
    const std::size_t n = e.particles().size();
    double v = 0, u = 0;
    for (int k = 0; k < 20; ++k) {
        e.step();
        v += e.dt() * -9.81;
        u += e.dt() * v;
    }
    for (std::size_t i = 0; i < n; ++i) {
        CHECK(r.f(field::vel, 1)[i] == doctest::Approx(v).epsilon(1e-12));
        CHECK(r.f(field::vel, 0)[i] == 0.0);
        CHECK(r.f(field::pos, 1)[i] - r.f(field::pos0, 1)[i] == doctest::Approx(u).epsilon(1e-9));
        CHECK(r.f(field::pos, 0)[i] == r.f(field::pos0, 0)[i]);
    }
    for (int k = 0; k < kStressComponents; ++k)
        for (std::size_t i = 0; i < n; ++i) CHECK(std::abs(r.f(field::stress, k)[i]) < 1e-9);
}

TEST_CASE("engine: a free body's momentum is conserved while its stress waves run") {
    // A Gaussian pulse of v_x (0.1 m/s, width 0.2 m) at x = 0.7 m: pairwise-antisymmetric SPH
    // forces change no total momentum, so P stays P_0 to rounding and the centre of mass moves
    // at P_0 / M: sum m x (t) = sum m x0 + t P_0 (symplectic Euler drifts with v_(n+1)).
    Run r(std::vector<Override>{{"initial.velocity_pulse",
                                 "{ axis = \"x\", centre = 0.7, width = 0.2, amplitude = 0.1 }"}});
    Engine& e = *r.e;
    const std::size_t n = e.particles().size();
    const std::vector<double> vx0(r.f(field::vel, 0), r.f(field::vel, 0) + n);
    double p0[2], x0[2], scale = 0;
    for (int d = 0; d < 2; ++d)
        p0[d] = total(r, r.f(field::vel, d)), x0[d] = total(r, r.f(field::pos, d));
    for (std::size_t i = 0; i < n; ++i) scale += r.f(field::mass)[i] * std::abs(vx0[i]);
    REQUIRE(p0[0] > 0);
    for (int k = 0; k < 40; ++k) e.step();
    double changed = 0;
    for (std::size_t i = 0; i < n; ++i)
        changed = std::max(changed, std::abs(r.f(field::vel, 0)[i] - vx0[i]));
    MESSAGE("largest change of v_x over 40 steps: " << changed << " m/s");
    CHECK(changed > 1e-3);  // the pulse moved: forces acted
    for (int d = 0; d < 2; ++d) {
        CHECK(std::abs(total(r, r.f(field::vel, d)) - p0[d]) < 1e-12 * scale);
        CHECK(total(r, r.f(field::pos, d)) ==
              doctest::Approx(x0[d] + e.time() * p0[d]).epsilon(1e-12));
    }
}

TEST_CASE("engine: the step lands on `until` without a sliver") {
    // At rest the step is dt0 = cfl h / c_p. With 1.2 dt0 left the step is halved (0.6 dt0),
    // then the remaining 0.6 dt0 is taken whole: t = until exactly.
    Run r;
    Engine& e = *r.e;
    const double dt0 = 0.2 * 0.12 / std::sqrt(kM / kRho), until = 1.2 * dt0;
    e.step(until);
    CHECK(e.dt() == doctest::Approx(0.6 * dt0).epsilon(1e-12));
    e.step(until);
    CHECK(e.time() == until);
    CHECK(e.stats().steps == 2);
}

TEST_CASE("engine: fundamental period, Rayleigh coefficients and the base without shaking") {
    Run r(std::vector<Override>{
        {"stages[0].rayleigh", "{ ratio = 0.05, frequencies = [1.0, 5.0] }"}});
    Engine& e = *r.e;
    // T1 = 4 H / V_s, H = 1 m: 4 / sqrt(G / rho) = 4 / 43.85 = 0.0912 s
    CHECK(e.fundamental_period(0) == doctest::Approx(4.0 / std::sqrt(kG / kRho)).epsilon(1e-12));
    // alpha_M = 2 xi w_a w_b / (w_a + w_b) = 0.1 (2 pi)(10 pi) / (12 pi) = pi / 6 = 0.5236 1/s
    // beta_K = 2 xi / (w_a + w_b) = 0.1 / (12 pi) = 2.653e-3 s
    const RayleighDamping ray = e.rayleigh(0);
    CHECK(ray.on);
    CHECK(ray.alpha == doctest::Approx(std::numbers::pi / 6).epsilon(1e-12));
    CHECK(ray.beta == doctest::Approx(0.1 / (12 * std::numbers::pi)).epsilon(1e-12));
    CHECK(ray.ratio_at(1.0) == doctest::Approx(0.05).epsilon(1e-12));
    CHECK(ray.ratio_at(5.0) == doctest::Approx(0.05).epsilon(1e-12));
    CHECK(ray.ratio_at(std::sqrt(5.0)) < 0.05);  // lower between the two frequencies
    CHECK(ray.ratio_at(20.0) > 0.05);
    // xi_max = beta_K w_max / 2 with w_max = 2 c_p / dx; the step is cut by sqrt(1 + xi^2) - xi
    const double xi = ray.beta * (2 * std::sqrt(kM / kRho) / kDx) / 2;
    CHECK(ray.xi_max == doctest::Approx(xi).epsilon(1e-12));
    CHECK(ray.dt_factor == doctest::Approx(std::sqrt(1 + xi * xi) - xi).epsilon(1e-12));
    CHECK(!Run().e->rayleigh(0).on);
    // No ground motion: the base is at rest at the origin.
    CHECK(e.ground_motion() == nullptr);
    const BaseMotion b = e.base_motion(0.3);
    CHECK(b.acc == Vec{});
    CHECK(b.disp == Vec{});
    CHECK(e.end_time() == 1.0);
}
