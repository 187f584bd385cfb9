// VERIFICATION.md A.2: the P-wave speed along an elastic strip within 2 % of
// Vp = sqrt((K + 4G/3)/rho) (259.4 m/s for E = 100 MPa, nu = 0.3, rho = 2000).
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "run_case.hpp"
#include "seisph/case.hpp"
#include "seisph/kernel.hpp"
#include "seisph/registry.hpp"

using namespace seisph;

TEST_CASE("P-wave pulse travels at sqrt((K + 4G/3)/rho) within 2 %") {
    const auto r = test::run_case("configs/verification/elastic_wave.toml", {}, "p-wave");
    const auto& v = r.verification;
    REQUIRE(v.kind == "p_wave");
    for (const auto& line : v.lines) MESSAGE(line);
    // The closed form, written here from the config's material (E = 100 MPa, nu = 0.3,
    // rho = 2000 kg/m^3; VERIFICATION.md section A, item 2): c_p = sqrt(M / rho) = 259.4 m/s. The
    // measured speed is checked against this value, not against the reference the post code
    // reports.
    const double E = 1e8, nu = 0.3, rho = 2000;
    const double M = E * (1 - nu) / ((1 + nu) * (1 - 2 * nu));
    const double c_p = std::sqrt(M / rho);
    CHECK(std::abs(v.numbers.at("speed_m_s") - c_p) / c_p < 0.02);
    // ... and the post code's printed reference is the same closed form (a wrong modulus in
    // the verifier would fail here).
    CHECK(v.numbers.at("reference_m_s") == doctest::Approx(c_p).epsilon(1e-9));
}

// momentum_correction keeps the pair term antisymmetric, m_i a_ij = -m_j a_ji, so the total
// momentum of a free body stays what it was (to round-off), also with jittered particles whose
// correction matrices C differ from pair to pair. A pulse off the centre gives the block a net
// momentum and puts parts of it in tension (artificial stress on).
TEST_CASE("momentum_correction conserves linear momentum of a free body") {
    Registry reg;
    test::use_build_plugins(reg);
    const std::string text =
        "[case]\nname = \"momentum\"\n"
        "[discretisation]\nspacing = 0.005\njitter = 0.1\nmomentum_correction = true\n"
        "[physics]\ngravity = [0.0, 0.0]\n[stabilisation]\nartificial_stress = \"on\"\n"
        "[materials.block]\nmodel = \"linear_elastic\"\ndensity = 1000.0\nyoung_modulus = 2.0e6\n"
        "poisson_ratio = 0.3975\n"
        "[bodies.block]\nmaterial = \"block\"\nmin = [0.0, 0.0]\nmax = [0.1, 0.05]\n"
        "[initial.velocity_pulse]\naxis = \"x\"\ncentre = 0.03\nwidth = 0.01\namplitude = 0.5\n"
        "[[stages]]\nduration = 1.0\n";
    Engine e(parse_case(text, "momentum.toml", {}, reg), reg);
    REQUIRE(e.config().momentum_correction);
    auto momentum = [&] {
        const ParticleStore& ps = e.particles();
        const FieldId fv = ps.find(field::vel), fm = ps.find(field::mass);
        std::array<double, 3> p{};  // x, y, sum of m |v|
        for (std::size_t i = 0; i < ps.size(); ++i) {
            const double m = ps.data(fm)[i], vx = ps.data(fv, 0)[i], vy = ps.data(fv, 1)[i];
            p[0] += m * vx, p[1] += m * vy, p[2] += m * std::hypot(vx, vy);
        }
        return p;
    };
    e.begin_stage(0);
    const auto p0 = momentum();
    for (int k = 0; k < 300; ++k) e.step();
    const auto p1 = momentum();
    MESSAGE("momentum before (" << p0[0] << ", " << p0[1] << "), after 300 steps (" << p1[0] << ", "
                                << p1[1] << ") kg m/s per m; sum m|v| " << p1[2]);
    REQUIRE(p0[0] > 0);
    CHECK(std::abs(p1[0] - p0[0]) < 1e-10 * p1[2]);
    CHECK(std::abs(p1[1] - p0[1]) < 1e-10 * p1[2]);
    // not trivially at rest: the pulse has spread through the block
    CHECK(p1[2] > 0.5 * p0[2]);
}

namespace {
// An engine on a jittered free block at rest, ready for one step of 1e-9 s with no stress, no
// viscosity and no gravity: the step leaves a prescribed velocity field as it was (to ~1e-7),
// and velgrad then holds the operator's gradient of it.
std::unique_ptr<Engine> probe_block(Registry& reg, const std::string& discretisation,
                                    const char* max, const char* jitter = "0.1") {
    const std::string text =
        "[case]\nname = \"probe\"\n"
        "[discretisation]\nspacing = 0.005\njitter = " +
        std::string(jitter) + "\nh_factor = 1.3\n" + discretisation +
        "[physics]\ngravity = [0.0, 0.0]\nartificial_viscosity = { alpha = 0.0 }\n[time]\ndt = "
        "1e-9\n"
        "[materials.block]\nmodel = \"linear_elastic\"\ndensity = 1000.0\nyoung_modulus = 2.0e6\n"
        "poisson_ratio = 0.3\n"
        "[bodies.block]\nmaterial = \"block\"\nmin = [0.0, 0.0]\nmax = " +
        std::string(max) +
        "\n"
        "[[stages]]\nduration = 1.0\n";
    auto e = std::make_unique<Engine>(parse_case(text, "probe.toml", {}, reg), reg);
    e->begin_stage(0);
    return e;
}
}  // namespace

// The corrected velocity gradient (gradient_correction, the default) is exact for a linear
// velocity field at every particle of a jittered block, free surfaces and corners included; the
// plain SPH sum is not (its kernel sum is cut at a surface). For a quadratic field the first-order
// correction is off by the Hessian times the stencil's off-centre moment, about 0.3 dx at a
// surface row: the operator error behind the plate's stiffness deficit (test_plate_spectrum.cpp).
// second_order_correction subtracts that term, the Hessian taken from the neighbours' L.
TEST_CASE(
    "corrected velocity gradient: exact for linear fields at free surfaces, the plain sum is not") {
    Registry reg;
    test::use_build_plugins(reg);
    struct Field {
        double a[2][2], q;  // v = a x + q (3 x^2 - 2 x y + y^2, -x^2 + 4 x y + 2 y^2)
    };
    double faces = 0;  // the top and bottom faces' rows, away from the corners
    auto worst = [&](bool corrected, const Field& f, double& interior, const char* more = "") {
        auto e = probe_block(
            reg,
            std::string("gradient_correction = ") + (corrected ? "true" : "false") + "\n" + more,
            "[0.1, 0.05]");
        ParticleStore& ps = e->particles();
        const FieldId fx = ps.find(field::pos), fv = ps.find(field::vel),
                      fl = ps.find(field::velgrad);
        std::vector<std::array<double, 4>> exact(ps.size());
        for (std::size_t i = 0; i < ps.size(); ++i) {
            const double x = ps.data(fx, 0)[i], y = ps.data(fx, 1)[i];
            ps.data(fv, 0)[i] =
                f.a[0][0] * x + f.a[0][1] * y + f.q * (3 * x * x - 2 * x * y + y * y);
            ps.data(fv, 1)[i] =
                f.a[1][0] * x + f.a[1][1] * y + f.q * (-x * x + 4 * x * y + 2 * y * y);
            exact[i] = {f.a[0][0] + f.q * (6 * x - 2 * y), f.a[0][1] + f.q * (-2 * x + 2 * y),
                        f.a[1][0] + f.q * (-2 * x + 4 * y), f.a[1][1] + f.q * (4 * x + 4 * y)};
        }
        std::vector<std::array<double, 2>> x0(ps.size());
        for (std::size_t i = 0; i < ps.size(); ++i) x0[i] = {ps.data(fx, 0)[i], ps.data(fx, 1)[i]};
        e->step();
        double out = 0;
        interior = faces = 0;
        for (std::size_t i = 0; i < ps.size(); ++i) {
            double err = 0;
            for (int k = 0; k < 4; ++k)
                err = std::max(err, std::abs(ps.data(fl, k)[i] - exact[i][k]));
            out = std::max(out, err);
            if (x0[i][0] > 0.02 && x0[i][0] < 0.08 && x0[i][1] > 0.02 && x0[i][1] < 0.03)
                interior = std::max(interior, err);
            if (x0[i][0] > 0.02 && x0[i][0] < 0.08) faces = std::max(faces, err);
        }
        return out;
    };
    const Field linear{{{0.3, -0.2}, {0.5, 0.1}}, 0.0}, quadratic{{{0, 0}, {0, 0}}, 1.0};
    double in_c = 0, in_p = 0, in_q = 0;
    const double lin_c = worst(true, linear, in_c), lin_p = worst(false, linear, in_p);
    const double quad_c = worst(true, quadratic, in_q), faces_c = faces;
    // second_order_correction subtracts T : grad L / 2, the Hessian from the neighbours' L
    const char* so = "momentum_correction = true\nsecond_order_correction = true\n";
    double in_q2 = 0, in_l2 = 0;
    const double quad_2 = worst(true, quadratic, in_q2, so), faces_2 = faces;
    const double lin_2 = worst(true, linear, in_l2, so);
    MESSAGE("linear field (|grad| 0.5 1/s): largest error corrected "
            << lin_c << " 1/s, plain " << lin_p << " (interior " << in_p << "), second order "
            << lin_2);
    MESSAGE("quadratic field (Hessian 2-6 1/(m s)): corrected, largest error "
            << quad_c << " 1/s, interior " << in_q << ", faces " << faces_c << "; second order "
            << quad_2 << ", interior " << in_q2 << ", faces " << faces_2);
    CHECK(lin_c < 1e-9);  // round-off: C is summed with the same cached kernel factors
    CHECK(lin_p > 0.05);  // the cut kernel sum at a surface: tens of percent of the gradient
    // A linear field has a zero Hessian: nothing is subtracted (but L~ is summed with the cached
    // single-precision kernel factors and C^-1 in double, so L is constant only to about 1e-7).
    CHECK(lin_2 < 1e-6);
    // Measured: interior 7.8e-4 -> 4.6e-6 (the jitter's off-centre moments), faces 0.0142 ->
    // 0.0072. Only half at the faces, in one pass: the neighbours' L, from which the Hessian is
    // taken, carry the first-order bias themselves, and it changes from row to row there.
    CHECK(in_q2 < 0.1 * in_q);
    CHECK(faces_2 < 0.6 * faces_c);
    CHECK(quad_2 < 0.6 * quad_c);
}

// The corrected momentum term (momentum_correction) is the adjoint of the corrected velocity
// gradient, so the stress power sum_i V_i sigma_i : L_i equals minus the power of the stress
// forces, sum_i m_i a_i . v_i: what the pair terms take out of the kinetic energy goes into the
// strain energy. So is the paper's plain form with the plain gradient. The default (corrected
// gradient, plain momentum sum) is not: there the two differ. Random stresses and velocities on a
// jittered free block, one step of 1e-9 s.
TEST_CASE(
    "momentum and velocity-gradient operators are adjoint with momentum_correction, and in plain "
    "SPH") {
    Registry reg;
    test::use_build_plugins(reg);
    auto mismatch = [&](const std::string& discretisation) {
        auto e = probe_block(reg, discretisation, "[0.06, 0.04]");
        ParticleStore& ps = e->particles();
        const FieldId fv = ps.find(field::vel), fl = ps.find(field::velgrad),
                      fs = ps.find(field::stress), fa = ps.find(field::acc),
                      fm = ps.find(field::mass), fr = ps.find(field::rho);
        std::uint64_t seed = 12345;
        auto rnd = [&seed] {  // uniform in [-1, 1)
            seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
            return static_cast<double>(seed >> 11) / 4503599627370496.0 - 1.0;
        };
        std::vector<double> v0(2 * ps.size()), s0(3 * ps.size());
        for (std::size_t i = 0; i < ps.size(); ++i) {
            for (int d = 0; d < 2; ++d) ps.data(fv, d)[i] = v0[2 * i + d] = rnd();
            for (int c = 0; c < 3; ++c) s0[3 * i + c] = 1000.0 * rnd();
            ps.data(fs, 0)[i] = s0[3 * i], ps.data(fs, 1)[i] = s0[3 * i + 1],
                        ps.data(fs, 3)[i] = s0[3 * i + 2];
        }
        e->step();
        double force_power = 0, stress_power = 0, scale = 0;
        for (std::size_t i = 0; i < ps.size(); ++i) {
            const double m = ps.data(fm)[i], V = m / ps.data(fr)[i];
            force_power += m * (ps.data(fa, 0)[i] * v0[2 * i] + ps.data(fa, 1)[i] * v0[2 * i + 1]);
            const double sl = s0[3 * i] * ps.data(fl, 0)[i] +
                              s0[3 * i + 2] * (ps.data(fl, 1)[i] + ps.data(fl, 2)[i]) +
                              s0[3 * i + 1] * ps.data(fl, 3)[i];
            stress_power += V * sl;
            scale += std::abs(V * sl);
        }
        MESSAGE(discretisation.substr(0, discretisation.size() - 1)
                << ": sum m a.v = " << force_power << " W/m, sum V sigma:L = " << stress_power
                << " W/m (sum |V sigma:L| = " << scale << ")");
        return std::abs(force_power + stress_power) / scale;
    };
    CHECK(mismatch("momentum_correction = true\n") < 1e-6);
    // second_order_correction: the momentum term with S = sigma - R / V is the adjoint of
    // L - T : grad L / 2 (engine.cpp, second_order_stress)
    CHECK(mismatch("momentum_correction = true\nsecond_order_correction = true\n") < 1e-6);
    CHECK(mismatch("gradient_correction = false\n") < 1e-6);
    CHECK(mismatch("gradient_correction = true\n") > 1e-3);
}

// Gray's artificial stress sum_j m_j f^n (R_i + R_j) grad W_ij, R = -eps sigma / rho^2 in
// tension, is not only a pair repulsion: for a smooth stress field it is kappa times the SPH
// divergence of R, kappa = sum x^2 F f^n / sum x^2 F over the lattice (0.41 for the cubic spline
// at h = 1.3 dx, n = 4), so a tensile body is softened by eps kappa (12 %): the oscillating plate
// ran 3 % long from this. A linear tension sigma_xx = s0 + g x on a regular block: in the bulk the
// artificial force must be -eps kappa times the stress force with artificial_stress_form = "gray",
// and nothing with "consistent" (f^n - kappa). kappa comes from artificial_stress_kappa(), which
// the "gray" path does not use, so the first check tests it against the engine's own pair sums.
TEST_CASE(
    "artificial stress: Gray's form softens a linear tension by eps kappa, the consistent form not "
    "at all") {
    Registry reg;
    test::use_build_plugins(reg);
    const double s0 = 1000.0, g = 5000.0, eps = 0.3, n = 4.0;  // Pa, Pa/m
    // the x-accelerations of the bulk particles (more than a support away from every face)
    auto bulk_ax = [&](const std::string& stabilisation) {
        auto e = probe_block(reg, "[stabilisation]\n" + stabilisation, "[0.1, 0.05]", "0.0");
        ParticleStore& ps = e->particles();
        const FieldId fx = ps.find(field::pos), fs = ps.find(field::stress),
                      fa = ps.find(field::acc);
        std::vector<std::array<double, 2>> x0(ps.size());
        for (std::size_t i = 0; i < ps.size(); ++i) {
            x0[i] = {ps.data(fx, 0)[i], ps.data(fx, 1)[i]};
            ps.data(fs, 0)[i] = s0 + g * x0[i][0];
        }
        e->step();
        std::vector<double> out;
        for (std::size_t i = 0; i < ps.size(); ++i)
            if (x0[i][0] > 0.015 && x0[i][0] < 0.085 && x0[i][1] > 0.015 && x0[i][1] < 0.035)
                out.push_back(ps.data(fa, 0)[i]);
        return out;
    };
    const std::string as =
        "artificial_stress = \"on\"\nartificial_stress_epsilon = 0.3\nartificial_stress_n = 4.0\n";
    const auto plain = bulk_ax("artificial_stress = \"off\"\n");
    const auto gray = bulk_ax(as + "artificial_stress_form = \"gray\"\n");
    const auto consistent = bulk_ax(as + "artificial_stress_form = \"consistent\"\n");
    const double kappa =
        artificial_stress_kappa(Kernel(KernelType::cubic_spline, 1.3 * 0.005), 0.005, n);
    REQUIRE(plain.size() > 20);
    REQUIRE(gray.size() == plain.size());
    REQUIRE(consistent.size() == plain.size());
    double worst_gray = 0, worst_consistent = 0, ratio = 0;
    for (std::size_t k = 0; k < plain.size(); ++k) {
        const double r_gray = (gray[k] - plain[k]) / plain[k],
                     r_cons = (consistent[k] - plain[k]) / plain[k];
        worst_gray = std::max(worst_gray, std::abs(r_gray + eps * kappa));
        worst_consistent = std::max(worst_consistent, std::abs(r_cons));
        ratio += r_gray / static_cast<double>(plain.size());
    }
    MESSAGE("stress force in the bulk "
            << plain.front() << " m/s^2 (g / rho = " << g / 1000.0 << "); kappa = " << kappa
            << ": Gray's artificial force / stress force = " << ratio
            << " (-eps kappa = " << -eps * kappa << ", worst deviation " << worst_gray
            << "), consistent form: worst " << worst_consistent);
    CHECK(kappa > 0.3);
    CHECK(kappa < 0.6);
    // the engine interpolates f^n from a table (relative error below 1e-6)
    CHECK(worst_gray < 1e-6);
    CHECK(worst_consistent < 1e-6);
}
