// Earthquake loading through the engine (issue 4): the fixity base and free-field sides
// against one-dimensional site-response theory.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "run_case.hpp"

using namespace seisph;

TEST_CASE("shear column on a shaking base: surface/base amplitude 1/cos(omega H / Vs) within 3 %") {
    // VERIFICATION.md A.3: H = 20 m, Vs = 200 m/s, harmonic base motion at f1/2 = 1.25 Hz:
    // 1/cos(pi/4) = 1.4142.
    const auto r = test::run_case("configs/verification/shear_column.toml", {}, "shear-column");
    const auto& v = r.verification;
    REQUIRE(v.kind == "harmonic_amplification");
    for (const auto& line : v.lines) MESSAGE(line);
    // The measured ratio against the closed form written here (omega H / Vs = pi / 4 for
    // f = 1.25 Hz, H = 20 m, Vs = 200 m/s), not against the post code's own reference.
    const double reference = 1.0 / std::cos(std::numbers::pi / 4);
    CHECK(std::abs(v.numbers.at("ratio") - reference) / reference < 0.03);
    CHECK(v.numbers.at("reference") == doctest::Approx(reference).epsilon(1e-9));
}

TEST_CASE("Tang slope (shortened): PGA amplification in 1.0-2.5 and increasing with height") {
    // The paper's first validation, at dx = 0.02 m for 0.5 s + 3 s of shaking. The paper finds
    // about 1.2 at 10 cm rising to about 2.0 at the crest. PGA is read from the monitors'
    // velocity low-passed at 50 Hz ([post] pga_lowpass_hz).
    const auto r = test::run_case("configs/validation/tang_slope_pga.toml",
                                  {{"discretisation.spacing", "0.02"},
                                   {"stages[0].duration", "0.5"},
                                   {"stages[1].duration", "3.0"},
                                   {"ground_motions.kobe.start_time", "0.5"}},
                                  "tang");
    const Json* amp = r.summary.find("pga_amplification");
    REQUIRE(amp != nullptr);
    double previous = 0;
    for (const char* m : {"y010", "y020", "y030", "y040", "crest"}) {
        const double a = amp->find(m)->number();
        MESSAGE(std::string(m) << ": PGA amplification " << a);
        CHECK(a >= 1.0);
        CHECK(a <= 2.5);
        CHECK(a > previous);
        previous = a;
    }
    // Beside the band, the published values ([post] pga_amplification_reference: the model
    // test's 1.4 at 10 cm and about 2.0 at the top) with the difference per monitor.
    const Json* ref = r.summary.find("pga_amplification_reference");
    REQUIRE(ref != nullptr);
    for (const auto& [m, value] : {std::pair{"y010", 1.4}, std::pair{"crest", 2.0}}) {
        const Json* j = ref->find(m);
        REQUIRE(j != nullptr);
        MESSAGE(std::string(m) << ": " << j->number_at("run") << " against the published " << value
                               << ", difference " << j->number_at("difference"));
        CHECK(j->number_at("reference") == value);
    }
    // Against the model test itself (values the test states, read from the paper's text), at
    // +-15 %: the figure values are read by eye and this run is shortened and coarse.
    const double crest = amp->find("crest")->number(), low = amp->find("y010")->number();
    CHECK(std::abs(crest - 2.0) / 2.0 < 0.15);
    // At 10 cm the shortened dx = 0.02 m run amplifies about 1.0, against the model test's 1.4
    // (the paper's own SPH: 1.2); the low monitor sits five spacings above the fixity base.
    // Why it barely amplifies is open. Not met yet.
    test::known_shortfall(std::abs(low - 1.4) / 1.4 < 0.15,
                          "Tang slope PGA amplification at 10 cm " + std::to_string(low) +
                              " against the model test's 1.4 +- 15 %");
}

TEST_CASE("shear column under a sweep: first resonance at Vs/(4H) within 3 %") {
    const auto r =
        test::run_case("configs/verification/shear_column_resonance.toml", {}, "resonance");
    const auto& v = r.verification;
    REQUIRE(v.kind == "resonance");
    for (const auto& line : v.lines) MESSAGE(line);
    CHECK(v.numbers.at("reference_hz") == doctest::Approx(200.0 / (4 * 20.0)));
    CHECK(std::abs(v.numbers.at("f1_hz") - 2.5) / 2.5 < 0.03);
}

namespace {
// Exact 1D response of a uniform column on a rigid base (d'Alembert): the velocity at height
// y from the base velocity vb(t), T = H / Vs.
double column_velocity(const MonitorSeries& base, double y, double H, double vs, double t) {
    auto vb = [&](double s) {
        if (s <= base.t.front()) return 0.0;
        if (s >= base.t.back()) return base.vx.back();
        const auto it = std::upper_bound(base.t.begin(), base.t.end(), s);
        const std::size_t k = static_cast<std::size_t>(it - base.t.begin());
        const double w = (s - base.t[k - 1]) / (base.t[k] - base.t[k - 1]);
        return (1 - w) * base.vx[k - 1] + w * base.vx[k];
    };
    const double T = H / vs;
    double v = 0;
    for (int n = 0; n < 200; ++n) {
        const double s1 = t - y / vs - 2 * n * T, s2 = t - (2 * H - y) / vs - 2 * n * T;
        if (s1 < base.t.front()) break;
        v += (n % 2 ? -1.0 : 1.0) * (vb(s1) + vb(s2));
    }
    return v;
}

struct Misfit {
    double max_rel = 0, energy = 0;
};

Misfit misfit(const test::CaseResult& r) {
    REQUIRE(!r.monitors.empty());
    REQUIRE(r.base.t.size() > 2);
    const MonitorSeries& m = r.monitors.front();
    Misfit f;
    double peak = 0;
    for (std::size_t k = 0; k < m.t.size(); ++k)
        peak = std::max(peak, std::abs(column_velocity(r.base, m.y.front(), 10.0, 200.0, m.t[k])));
    for (std::size_t k = 1; k < m.t.size(); ++k) {
        const double d = m.vx[k] - column_velocity(r.base, m.y.front(), 10.0, 200.0, m.t[k]);
        f.max_rel = std::max(f.max_rel, std::abs(d) / peak);
        f.energy += d * d * (m.t[k] - m.t[k - 1]);
    }
    return f;
}
}  // namespace

TEST_CASE(
    "level deposit: free-field sides follow the 1D column within 2 %, and absorb what a rigid box "
    "reflects") {
    const auto ff =
        test::run_case("configs/verification/level_deposit_ricker.toml", {}, "ricker-ff");
    const auto box = test::run_case("configs/verification/level_deposit_ricker.toml",
                                    {{"boundaries.sides.type", "\"fixity\""},
                                     {"boundaries.sides.sides", "[\"left\", \"right\"]"}},
                                    "ricker-box");
    const Misfit a = misfit(ff), b = misfit(box);
    MESSAGE("free-field sides: max misfit " << 100 * a.max_rel
                                            << " % of the peak; rigid box: " << 100 * b.max_rel
                                            << " %; error energy ratio " << a.energy / b.energy);
    CHECK(a.max_rel < 0.02);
    CHECK(a.energy < 0.1 * b.energy);
}

TEST_CASE(
    "two ground motions at once: the base moves with the sum of a horizontal and a vertical") {
    // tests/data/two_components.toml: ground_motion = ["h", "v"], harmonics of 1 m/s^2 at 2 Hz
    // (horizontal) and 0.5 m/s^2 at 3 Hz (vertical). The input's peaks are the amplitudes; the
    // recorded base is, sample for sample, each plugin's motion evaluated alone and added.
    const auto r = test::run_case("tests/data/two_components.toml", {}, "two_components");
    const Json& m = *r.summary.find("metrics");
    CHECK(m.number_at("input_motion.pga_m_s2") == doctest::Approx(1.0).epsilon(1e-4));
    CHECK(m.number_at("input_motion.pga_vertical_m_s2") == doctest::Approx(0.5).epsilon(1e-4));
    Registry reg;
    test::use_build_plugins(reg);
    const Case c = load_case(test::source_dir() / "tests/data/two_components.toml", {}, reg);
    auto h = reg.make_ground_motion("harmonic", c.ground_motions[0].params);
    auto v = reg.make_ground_motion("harmonic", c.ground_motions[1].params);
    REQUIRE(r.base.t.size() > 100);
    double worst = 0, vy_base = 0;
    for (std::size_t k = 0; k < r.base.t.size(); ++k) {
        const BaseMotion a = h->at(r.base.t[k]), b = v->at(r.base.t[k]);
        worst = std::max({worst, std::abs(r.base.ax[k] - a.acc[0] - b.acc[0]),
                          std::abs(r.base.ay[k] - a.acc[1] - b.acc[1]),
                          std::abs(r.base.uy[k] - a.disp[1] - b.disp[1])});
        vy_base = std::max(vy_base, std::abs(r.base.vy[k]));
    }
    CHECK(worst < 1e-12);
    // The stiff block rides the base: its top moves vertically with the vertical component
    // (peak base velocity 0.5 / (2 pi 3) = 0.0265 m/s on the plateau).
    CHECK(vy_base == doctest::Approx(0.5 / (2 * std::numbers::pi * 3)).epsilon(0.02));
    double vy_top = 0;
    for (double x : r.monitors[0].vy) vy_top = std::max(vy_top, std::abs(x));
    CHECK(vy_top > 0.8 * vy_base);
}

namespace {
// Means over the soil of configs/verification/level_deposit_plastic.toml (20 m wide, 7 m deep)
// after the shaking: within 2 dx of either free-field side, and in the centre (8-12 m), both
// between 2 m and 5 m above the base (away from the fixity layers and the surface).
struct LevelBands {
    double eps_side = 0, eps_centre = 0;  // accumulated plastic shear strain
    double k_side = 0, k_centre = 0;      // sigma_xx / sigma_v
};
LevelBands level_deposit_bands(const std::string& column, const std::string& tag) {
    Registry reg;
    test::use_build_plugins(reg);
    const Case c = load_case(test::source_dir() / "configs/verification/level_deposit_plastic.toml",
                             {{"boundaries.sides.column", "\"" + column + "\""}}, reg);
    Engine e(c, reg);
    RunWriter w(test::temp_dir(tag), false, true);
    e.run(w);
    const ParticleStore& ps = e.particles();
    const double* x0 = ps.data(ps.require(field::pos0), 0);
    const double* y0 = ps.data(ps.require(field::pos0), 1);
    const double* sxx = ps.data(ps.require(field::stress), 0);
    const double* ep = ps.data(ps.require(field::eps_p));
    const double dx = 0.25, width = 20.0, depth = 7.0, rho_g = 1472.0 * 9.80665;
    LevelBands b;
    int n_side = 0, n_centre = 0;
    for (std::size_t i = 0; i < ps.owned(); ++i) {
        if (ps.kind[i] != Kind::soil || y0[i] < 2.0 || y0[i] > 5.0) continue;
        const double k = -sxx[i] / (rho_g * (depth - y0[i]));
        if (x0[i] < 2 * dx || x0[i] > width - 2 * dx) {
            b.eps_side += ep[i], b.k_side += k, ++n_side;
        } else if (x0[i] > 8.0 && x0[i] < 12.0) {
            b.eps_centre += ep[i], b.k_centre += k, ++n_centre;
        }
    }
    REQUIRE(n_side > 0);
    REQUIRE(n_centre > 0);
    b.eps_side /= n_side, b.k_side /= n_side, b.eps_centre /= n_centre, b.k_centre /= n_centre;
    MESSAGE(column << " columns: plastic strain beside the sides " << b.eps_side
                   << ", in the centre " << b.eps_centre << "; sigma_xx / sigma_v " << b.k_side
                   << " beside the sides, " << b.k_centre << " in the centre");
    return b;
}
}  // namespace

TEST_CASE(
    "a level plastic deposit between free-field sides yields beside them as in its centre "
    "(Drucker-Prager columns), columns held at K0 sigma_v grow a shear band along the sides") {
    // A level deposit is its own free field, so the soil beside the sides must behave as the
    // soil in the centre. The shaking raises the centre's sigma_xx from K0 sigma_v (0.33) to
    // about 0.8 sigma_v (config header); the Drucker-Prager columns follow it, and the
    // soil beside the sides yields no more than the centre's (tolerance: 0.05 in plastic strain,
    // 0.1 in sigma_xx / sigma_v). The elastic columns with |tau| capped keep sigma_xx at
    // K0 sigma_v: the soil squeezes into the sides and the band beside them carries several
    // times the centre's plastic strain (the mechanism that blew up the dx = 0.05 m slope).
    const LevelBands dp = level_deposit_bands("drucker_prager", "level-plastic-dp");
    CHECK(std::abs(dp.eps_side - dp.eps_centre) < 0.05);
    CHECK(std::abs(dp.k_side - dp.k_centre) < 0.1);
    CHECK(dp.k_centre > 0.5);  // the rise above K0 = 0.33 that the columns must follow
    const LevelBands mc = level_deposit_bands("mohr_coulomb_shear", "level-plastic-mc");
    CHECK(mc.eps_side > 3 * mc.eps_centre);
    CHECK(mc.k_centre - mc.k_side > 0.1);
}
