// Numerical stability stress tests (issue 7 item 6), bounded and cheap: shaking at PGA 1 g,
// the smallest valid case, and the memory of a 10^6-particle engine.
#include <doctest/doctest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "../test_util.hpp"
#include "seisph/engine.hpp"
#include "seisph/output.hpp"

namespace fs = std::filesystem;
using namespace seisph;

namespace {
using Result = test::CliResult;

Result cli(const std::string& args) {
    return test::seisph_cli(args);
}

// Tokens a non-finite number prints as (printf %g: nan, -nan, inf, -inf).
int nonfinite_tokens(const std::string& text) {
    int bad = 0;
    std::string tok;
    auto flush = [&] {
        for (auto& ch : tok) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
        if (tok == "nan" || tok == "-nan" || tok == "inf" || tok == "-inf" || tok == "infinity")
            ++bad;
        tok.clear();
    };
    for (char ch : text) {
        if (ch == ',' || ch == ':' || ch == '"' || ch == '[' || ch == ']' ||
            std::isspace(static_cast<unsigned char>(ch)))
            flush();
        else
            tok += ch;
    }
    flush();
    return bad;
}

// Non-finite values in the Float64 arrays of a VTU file (binary inline, UInt32 header).
int nonfinite_in_vtu(const fs::path& f) {
    const std::string text = test::read_file(f);
    int bad = 0, arrays = 0;
    for (std::size_t at = text.find("type=\"Float64\""); at != std::string::npos;
         at = text.find("type=\"Float64\"", at + 1)) {
        const auto start = text.find('\n', at) + 1, end = text.find("</DataArray>", start);
        const auto raw = test::base64_decode(text.substr(start, end - start));
        REQUIRE(raw.size() >= 4);
        for (std::size_t k = 4; k + 8 <= raw.size(); k += 8) {
            double d;
            std::memcpy(&d, raw.data() + k, 8);
            bad += std::isfinite(d) ? 0 : 1;
        }
        ++arrays;
    }
    CHECK(arrays >= 5);
    return bad;
}
}  // namespace

TEST_CASE(
    "shaking at PGA 1 g: the slope run completes or exits 3 with a diagnosis, never a NaN in a "
    "file") {
    const fs::path out = test::temp_dir("pga1g") / "run";
    const Result r =
        cli("run " + (test::source_dir() / "tests/data/stress_slope_1g.toml").string() +
            " --quiet --threads 1 --out " + out.string());
    INFO(r.output);
    REQUIRE((r.code == 0 || r.code == 3));
    const std::string summary = test::read_file(out / "summary.json");
    if (r.code == 0) {
        CHECK(summary.find("\"status\": \"ok\"") != std::string::npos);
    } else {
        CHECK(summary.find("\"status\": \"unstable\"") != std::string::npos);
        CHECK(summary.find("\"diagnosis\"") != std::string::npos);
        CHECK(r.output.find("numerical failure") != std::string::npos);
    }
    for (const char* f : {"summary.json", "monitors.csv", "particles/final.csv"}) {
        INFO(f);
        const std::string text = test::read_file(out / f);
        CHECK(!text.empty());
        CHECK(nonfinite_tokens(text) == 0);
    }
    CHECK(nonfinite_in_vtu(out / "vtk" / "final.vtu") == 0);
    // The shaking did something: the crest moved (the slope at 1 g is not expected to stand still).
    CHECK(summary.find("\"max_displacement_m\": 0,") == std::string::npos);
    // Nothing leaves through the free-field sides: every soil particle ends between the
    // innermost side layers (at 1 g, before the free field contained the soil, particles were
    // pushed through the layers of the full-resolution study slopes).
    std::istringstream csv(test::read_file(out / "particles/final.csv"));
    std::string line;
    std::getline(csv, line);  // header: id,kind,material,x,...
    double ff_left_inner = -1e300, ff_right_inner = 1e300, soil_min = 1e300, soil_max = -1e300;
    std::vector<std::pair<std::string, double>> rows;
    while (std::getline(csv, line)) {
        std::stringstream ls(line);
        std::string id, kind, material, x;
        std::getline(ls, id, ','), std::getline(ls, kind, ','), std::getline(ls, material, ','),
            std::getline(ls, x, ',');
        rows.emplace_back(kind, std::stod(x));
    }
    double ff_min = 1e300, ff_max = -1e300;
    for (const auto& [kind, x] : rows)
        if (kind == "free_field") ff_min = std::min(ff_min, x), ff_max = std::max(ff_max, x);
    const double mid = 0.5 * (ff_min + ff_max);
    for (const auto& [kind, x] : rows) {
        if (kind == "free_field") {
            if (x < mid)
                ff_left_inner = std::max(ff_left_inner, x);
            else
                ff_right_inner = std::min(ff_right_inner, x);
        } else if (kind == "soil") {
            soil_min = std::min(soil_min, x), soil_max = std::max(soil_max, x);
        }
    }
    INFO("soil x in [" << soil_min << ", " << soil_max << "], free-field inner layers at "
                       << ff_left_inner << " and " << ff_right_inner);
    CHECK(soil_min > ff_left_inner);
    CHECK(soil_max < ff_right_inner);
}

// Issue 20 item 3: after a blow-up the files and metrics must not come from the exploded
// state. The 1 g slope shaken at 5000 m/s^2 fails within 0.15 s (a particle at 875 m/s, beyond
// 10 c_p = 865 m/s); the run writes the last state that passed the health checks, 200-400 steps
// earlier, and says its time. Before, final.csv held the failing step (|v| up to 875 m/s here;
// 4e6 m/s and a 336.8 m "displacement" in the probe).
TEST_CASE("after a blow-up the files hold the last good state, labelled with its time") {
    const fs::path out = test::temp_dir("blowup-good-state") / "run";
    const Result r =
        cli("run " + (test::source_dir() / "tests/data/stress_slope_1g.toml").string() +
            " --quiet --threads 1 --out " + out.string() +
            " --set ground_motions.one_g.amplitude=5000.0");
    INFO(r.output);
    REQUIRE(r.code == 3);
    CHECK(r.output.find("the last good state (t = ") != std::string::npos);
    const Json s = parse_json_text(test::read_file(out / "summary.json"), "summary.json");
    REQUIRE(s.find("status") != nullptr);
    CHECK(*s.find("status")->string() == "unstable");
    REQUIRE(s.find("failure_time_s") != nullptr);
    REQUIRE(s.find("state_time_s") != nullptr);
    const double t_fail = s.find("failure_time_s")->number(),
                 t_state = s.find("state_time_s")->number();
    MESSAGE("failure at t = " << t_fail << " s, state written from t = " << t_state << " s");
    CHECK(t_state < t_fail);
    CHECK(s.find("sim_time_s")->number() == doctest::Approx(t_state));
    CHECK(s.find("diagnosis")->string()->find("last state that passed the health checks") !=
          std::string::npos);
    // The written particles are a state before the blow-up: every soil speed below the P-wave
    // speed c_p = sqrt(E (1 - nu) / ((1 + nu)(1 - 2 nu)) / rho) = 86.5 m/s (the failing step
    // had 875 m/s), every particle finite.
    const double cp = std::sqrt(1.0e7 * 0.7 / (1.3 * 0.4) / 1800.0);
    std::istringstream csv(test::read_file(out / "particles/final.csv"));
    std::string line;
    std::getline(csv, line);  // id,kind,material,x,y,x0,y0,ux,uy,vx,vy,...
    double vmax = 0;
    int soil = 0;
    while (std::getline(csv, line)) {
        std::vector<std::string> f;
        std::stringstream ls(line);
        for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
        REQUIRE(f.size() > 10);
        if (f[1] != "soil") continue;
        ++soil;
        vmax = std::max(vmax, std::hypot(std::stod(f[9]), std::stod(f[10])));
    }
    MESSAGE(soil << " soil particles, fastest " << vmax << " m/s (c_p " << cp << " m/s)");
    CHECK(soil > 100);
    CHECK(vmax < cp);
    CHECK(nonfinite_tokens(test::read_file(out / "summary.json")) == 0);
    CHECK(nonfinite_tokens(test::read_file(out / "monitors.csv")) == 0);
    // The monitors end at the state's time, not at the failure.
    std::istringstream mon(test::read_file(out / "monitors.csv"));
    std::string last;
    for (std::string l; std::getline(mon, l);)
        if (!l.empty()) last = l;
    CHECK(std::stod(last.substr(0, last.find(','))) <= t_state + 1e-9);
}

TEST_CASE("the smallest valid case (six soil particles in a box) runs and writes finite results") {
    const fs::path out = test::temp_dir("smallest") / "run";
    const Result r = cli("run " + (test::source_dir() / "tests/data/tiny.toml").string() +
                         " --quiet --threads 1 --out " + out.string() +
                         " --set bodies.block.max=[0.3,0.2] --set monitors.top.position=[0.15,0.15]"
                         " --set stages[0].duration=0.05");
    INFO(r.output);
    REQUIRE(r.code == 0);
    const std::string summary = test::read_file(out / "summary.json");
    CHECK(summary.find("\"soil\": 6,") != std::string::npos);
    const std::string csv = test::read_file(out / "particles" / "final.csv");
    CHECK(nonfinite_tokens(csv) == 0);
    CHECK(nonfinite_tokens(test::read_file(out / "monitors.csv")) == 0);
    CHECK(nonfinite_in_vtu(out / "vtk" / "final.vtu") == 0);
}

TEST_CASE(
    "10^6 particles: the engine builds and steps, and the bytes per particle of seisph bench "
    "account for its memory") {
    // The geostatic column of `seisph bench` at its 10^6 size: 10 m x 10 m at dx = 1 cm, elastic.
    const auto t0 = std::chrono::steady_clock::now();
    const double rss0 = static_cast<double>(peak_rss_bytes());
    Registry reg;
    test::use_build_plugins(reg);
    const std::string text =
        "[case]\nname = \"million\"\n[discretisation]\nspacing = 0.01\n[materials.soil]\nmodel = "
        "\"linear_elastic\"\n"
        "density = 2000.0\nyoung_modulus = 1.0e8\npoisson_ratio = 0.3\n[bodies.column]\nmaterial = "
        "\"soil\"\n"
        "min = [0.0, 0.0]\nmax = [10.0, 10.0]\n[boundaries.box]\ntype = \"rigid_wall\"\nslip = "
        "\"free_slip\"\n"
        "[initial]\nstress = \"k0\"\n[[stages]]\nduration = 1.0\ndamping = \"critical\"\n";
    const Case c = parse_case(text, "million.toml", {}, reg);
    Engine e(c, reg);
    REQUIRE(e.count(Kind::soil) == 1000000);
    e.begin_stage(0);
    e.step();
    e.step();
    const double n = static_cast<double>(e.particles().size());
    const double per_particle = static_cast<double>(e.bytes()) / n;
    const double rss_per_particle = (static_cast<double>(peak_rss_bytes()) - rss0) / n;
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    MESSAGE("10^6 particles: Engine::bytes() " << per_particle << " B/particle, peak RSS growth "
                                               << rss_per_particle
                                               << " B/particle, setup + 2 steps " << wall << " s");
    // What bench reports (Engine::bytes) is what the process holds, to within the transient
    // set-up structures (lattice bookkeeping while the bodies are filled): 15 %.
#if !defined(__SANITIZE_ADDRESS__)  // ASan's shadow memory and redzones are not the engine's
    CHECK(per_particle <= rss_per_particle);
    CHECK(rss_per_particle <= 1.15 * per_particle);
#endif
    // The state is sane after the steps: at rest under K0, nothing moved far.
    double vmax = 0;
    const FieldId fv = e.particles().require(field::vel);
    for (std::size_t i = 0; i < e.particles().size(); ++i)
        vmax =
            std::max(vmax, std::hypot(e.particles().data(fv, 0)[i], e.particles().data(fv, 1)[i]));
    CHECK(std::isfinite(vmax));
    CHECK(vmax < 0.1);
}

// The budget is 400 B/particle at 10^6 particles, 2D Drucker-Prager (issue 6); the heaviest
// configuration is checked: Drucker-Prager with artificial stress. It holds 29 field doubles
// (pos, pos0, vel, acc: 8; rho, drho, mass, eps_p: 4; stress: 4 in plane strain; velgrad: 4;
// wall normal: 2; artificial stress: 3) and 8 B of attributes, 20 neighbours x (4 B index +
// 4 B kernel factor), the positions at the last rebuild (16 B), cells and index lists.
// (425 B before the 2D stress dropped its two zero shears, the wall's free-slip flag became
// a per-side setting and the id -> index table and the reorder permutation were released.)
TEST_CASE("10^6 particles within 400 bytes per particle (issue 6 budget)") {
    Registry reg;
    test::use_build_plugins(reg);
    const std::string text =
        "[case]\nname = \"million\"\n[discretisation]\nspacing = 0.01\n[materials.soil]\nmodel = "
        "\"drucker_prager\"\n"
        "density = 2000.0\nyoung_modulus = 1.0e8\npoisson_ratio = 0.3\nfriction_angle = "
        "30.0\ncohesion = "
        "1000.0\n[bodies.column]\nmaterial = \"soil\"\n"
        "min = [0.0, 0.0]\nmax = [10.0, 10.0]\n[boundaries.box]\ntype = \"rigid_wall\"\nslip = "
        "\"free_slip\"\n[stabilisation]\nartificial_stress = \"on\"\n"
        "[initial]\nstress = \"k0\"\n[[stages]]\nduration = 1.0\ndamping = \"critical\"\n";
    Engine e(parse_case(text, "million.toml", {}, reg), reg);
    e.begin_stage(0);
    e.step();
    const double per_particle =
        static_cast<double>(e.bytes()) / static_cast<double>(e.particles().size());
    MESSAGE("Engine::bytes() " << per_particle << " B/particle");
    REQUIRE(e.particles().has("artificial_stress"));  // the heavy configuration really is on
    REQUIRE(e.particles().has(field::eps_p));
    CHECK(per_particle <= 400);
}
