// synthetic through the loader: reproducible from the seed, PGA equal to the target, spectral
// peak where the Kanai-Tajimi x Clough-Penzien spectrum has it, at rest at the end.
#include <doctest/doctest.h>

#include <cmath>
#include <complex>
#include <sstream>
#include <vector>

#include "../../../tests/test_util.hpp"
#include "seisph/errors.hpp"
#include "seisph/registry.hpp"

using namespace seisph;

namespace {
ParamValues synthetic(Registry& r, long long seed) {
    r.load("synthetic");
    ParamValues p;
    for (const auto& s : r.describe("synthetic").params)
        if (s.fallback) p.set(s.name, *s.fallback);
    p.set("target_pga", 2.5), p.set("seed", seed);
    return p;
}

// The motion on its own grid (30 s at 0.01 s by default), where at() returns the samples.
std::vector<double> samples(const GroundMotion& m, double dt = 0.01, double D = 30.0) {
    std::vector<double> a;
    for (int i = 0; i <= int(std::lround(D / dt)); ++i) a.push_back(m.at(i * dt).acc[0]);
    return a;
}
}  // namespace

TEST_CASE(
    "synthetic: the same seed gives the same series, another seed another, PGA is the target") {
    Registry r;
    test::use_build_plugins(r);
    const auto a1 = samples(*r.make_ground_motion("synthetic", synthetic(r, 7)));
    const auto a2 = samples(*r.make_ground_motion("synthetic", synthetic(r, 7)));
    const auto b = samples(*r.make_ground_motion("synthetic", synthetic(r, 8)));
    CHECK(a1 == a2);
    double diff = 0, peak = 0;
    for (std::size_t i = 0; i < a1.size(); ++i) {
        diff = std::max(diff, std::abs(a1[i] - b[i]));
        peak = std::max(peak, std::abs(a1[i]));
    }
    CHECK(diff > 1.0);
    CHECK(peak == doctest::Approx(2.5).epsilon(1e-9));

    auto m = r.make_ground_motion("synthetic", synthetic(r, 7));
    double pgv = 0, pgd = 0;
    for (double t = 0; t < 30; t += 0.01) {
        pgv = std::max(pgv, std::abs(m->at(t).vel[0]));
        pgd = std::max(pgd, std::abs(m->at(t).disp[0]));
    }
    const BaseMotion end =
        m->at(30.01 - 1e-9);  // the last step: grid of 3001 samples and a closing zero
    MESSAGE("seed 7: PGV " << pgv << " m/s, PGD " << pgd << " m, v_end " << end.vel[0] << ", u_end "
                           << end.disp[0]);
    CHECK(std::abs(end.vel[0]) < 1e-3 * pgv);
    CHECK(std::abs(end.disp[0]) < 1e-3 * pgd);
}

TEST_CASE(
    "synthetic: the spectral peak lies where Kanai-Tajimi x Clough-Penzien peaks, near omega_g") {
    Registry r;
    test::use_build_plugins(r);
    // For omega_g = 9, zeta_g = 0.4, omega_f = 1.5, zeta_f = 0.6 the product peaks at 8.0 rad/s.
    const double dt = 0.01, w_lo = 1.0, dw = 0.25;
    std::vector<double> power(int((30.0 - w_lo) / dw), 0.0);
    for (long long seed = 1; seed <= 8; ++seed) {
        const auto a = samples(*r.make_ground_motion("synthetic", synthetic(r, seed)));
        for (std::size_t k = 0; k < power.size(); ++k) {
            const double w = w_lo + dw * double(k);
            std::complex<double> X = 0, rot = std::polar(1.0, -w * dt), z = 1;
            for (double x : a) X += x * z, z *= rot;
            power[k] += std::norm(X);
        }
    }
    // Smooth over +-2 rad/s: a periodogram of one series scatters like chi^2 with 2 degrees.
    std::size_t best = 0;
    double best_p = 0;
    for (std::size_t k = 8; k + 8 < power.size(); ++k) {
        double s = 0;
        for (std::size_t j = k - 8; j <= k + 8; ++j) s += power[j];
        if (s > best_p) best_p = s, best = k;
    }
    const double w_peak = w_lo + dw * double(best);
    MESSAGE("smoothed spectral peak at " << w_peak << " rad/s");
    CHECK(w_peak == doctest::Approx(8.0).epsilon(0.15));
    CHECK(w_peak == doctest::Approx(9.0).epsilon(0.25));
}

TEST_CASE(
    "share/motions/kobe_like.toml is a valid synthetic table: PGA 2.5 m/s2 for 30 s from t = 5 s") {
    Registry r;
    test::use_build_plugins(r);
    r.load("synthetic");
    // The file is flat key = value lines; read them by the declared types.
    std::istringstream in(test::read_file(test::source_dir() / "share/motions/kobe_like.toml"));
    ParamValues p;
    std::string type;
    for (std::string line; std::getline(in, line);) {
        line = line.substr(0, line.find('#'));
        const auto eq = line.find('=');
        if (eq == std::string::npos) continue;
        auto trim = [](const std::string& x) {
            const auto a = x.find_first_not_of(' ');
            return x.substr(a, x.find_last_not_of(' ') + 1 - a);
        };
        const std::string key = trim(line.substr(0, eq));
        std::string value = trim(line.substr(eq + 1));
        if (value.front() == '"') value = value.substr(1, value.size() - 2);
        if (key == "type") {
            type = value;
            continue;
        }
        for (const auto& spec : r.describe("synthetic").params)
            if (spec.name == key) {
                if (spec.type == ParamType::real)
                    p.set(key, std::stod(value));
                else if (spec.type == ParamType::integer)
                    p.set(key, std::stoll(value));
                else
                    p.set(key, value);
                CHECK_MESSAGE(check_param(spec, p.all().at(key)).empty(), key);
            }
    }
    CHECK(type == "synthetic");
    REQUIRE(p.all().size() == r.describe("synthetic").params.size());
    auto m = r.make_ground_motion("synthetic", p);
    double peak = 0;
    for (int i = 0; i <= 3000; ++i) peak = std::max(peak, std::abs(m->at(5.0 + i * 0.01).acc[0]));
    CHECK(peak == doctest::Approx(2.5).epsilon(1e-9));
    CHECK(m->at(4.99).acc[0] == 0.0);
    CHECK(m->at(36.0).vel[0] == 0.0);
    CHECK(std::abs(m->at(36.0).disp[0]) < 1e-9);
}

TEST_CASE("synthetic refuses an envelope whose strong phase ends before it starts") {
    Registry r;
    test::use_build_plugins(r);
    ParamValues p = synthetic(r, 1);
    p.set("t1", 5.0), p.set("t2", 3.0);
    try {
        r.make_ground_motion("synthetic", p);
        FAIL("no error");
    } catch (const InputError& e) {
        CHECK(std::string(e.what()).find("t2 = 3") != std::string::npos);
    }
}
