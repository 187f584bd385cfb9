// Post-processing from a finished run (seisph post), slip surfaces, limit equilibrium next to
// SPH (seisph check on Griffiths & Lane 1999 example 1), Newmark next to SPH.
#include <doctest/doctest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "../test_util.hpp"
#include "seisph/case.hpp"
#include "seisph/post.hpp"
#include "seisph/verify.hpp"

namespace fs = std::filesystem;
using namespace seisph;

namespace {
using Result = test::CliResult;

Result run_cli(const std::string& args) {
    return test::seisph_cli(args);
}

// The number after `key` in a text ("key": 1.25 or key = 1.25).
double number_after(const std::string& text, const std::string& key) {
    const auto at = text.find(key);
    REQUIRE_MESSAGE(at != std::string::npos, key);
    std::size_t i = at + key.size();
    while (i < text.size() &&
           (text[i] == '"' || text[i] == ':' || text[i] == '=' || text[i] == ' '))
        ++i;
    return std::strtod(text.c_str() + i, nullptr);
}

// One shaken slope run shared by the tests below (a few seconds).
const fs::path& slope_run() {
    static const fs::path dir = [] {
        const fs::path d = test::temp_dir("post-run") / "run";
        const Result r =
            run_cli("run " + (test::source_dir() / "tests/data/post_slope.toml").string() +
                    " --quiet --threads 1 --out " + d.string());
        INFO(r.output);
        REQUIRE(r.code == 0);
        return d;
    }();
    return dir;
}
}  // namespace

TEST_CASE("seisph post on a finished run reproduces the metrics the run wrote, byte for byte") {
    const fs::path run = slope_run();
    const std::string summary = test::read_file(run / "summary.json");
    const std::string csv = test::read_file(run / "particles/final.csv");
    for (const char* f :
         {"slip_surface.csv", "report.md", "final_displacement.png", "slip_surfaces.png",
          "monitors.png", "final_displacement.pdf", "slip_surfaces.pdf", "monitors.pdf"})
        CHECK_MESSAGE(fs::exists(run / f), f);
    char sm[64];
    std::snprintf(sm, sizeof sm, "sliding_mass_%gm.png",
                  number_after(summary, "\"displacement_threshold_m\""));
    CHECK_MESSAGE(fs::exists(run / sm), sm);
    CHECK(csv.rfind("id,kind,material,x,y,x0,y0,ux,uy,vx,vy,density,sxx,syy,szz,sxy,eps_p,shear_"
                    "strain,sheared,moved\n",
                    0) == 0);
    for (const char* key :
         {"\"slip_surface\"", "\"limit_equilibrium\"", "\"fs_static\"", "\"k_y\"", "\"circle\"",
          "\"newmark_displacement_m\"", "\"sliding_volume_m3\"", "\"pga_input_m_s2\""})
        CHECK_MESSAGE(summary.find(key) != std::string::npos, key);

    // Changed [post] keys change the metrics (post really recomputes) ...
    const Result changed = run_cli("post " + run.string() +
                                   " --set post.slip_threshold=0.05 --set post.thresholds=[0.05]");
    INFO(changed.output);
    REQUIRE(changed.code == 0);
    const std::string s2 = test::read_file(run / "summary.json");
    CHECK(s2 != summary);
    CHECK(number_after(s2, "\"displacement_threshold_m\"") == doctest::Approx(0.05));
    CHECK(s2.find("\"0.05\":") != std::string::npos);
    CHECK(fs::exists(run / "sliding_mass_0.05m.png"));
    // ... and the run's own keys give back exactly what the run wrote, from the files alone.
    const Result again = run_cli("post " + run.string());
    INFO(again.output);
    REQUIRE(again.code == 0);
    CHECK(test::read_file(run / "summary.json") == summary);
    CHECK(test::read_file(run / "particles/final.csv") == csv);
}

TEST_CASE("seisph post: a bad RUN_DIR exits 2 with a clear message") {
    const fs::path empty = test::temp_dir("post-bad");
    struct Bad {
        std::string args, fragment;
    };
    const std::vector<Bad> bad = {
        {"post /nonexistent/run", "no such directory"},
        {"post " + empty.string(), "not a finished run directory"},
        {"post " + slope_run().string() + " --set discretisation.spacing=0.1", "[post] keys only"},
        {"post " + slope_run().string() + " --set post.slip_threshold=-1", "post.slip_threshold"},
        {"post", "run-dir"},
    };
    for (const auto& b : bad) {
        const Result r = run_cli(b.args);
        INFO(b.args << " -> " << r.output);
        CHECK(r.code == 2);
        CHECK(r.output.find(b.fragment) != std::string::npos);
    }
    // A truncated particles file names the file and the line.
    const fs::path broken = test::temp_dir("post-broken") / "run";
    fs::copy(slope_run(), broken, fs::copy_options::recursive);
    {
        const std::string csv = test::read_file(broken / "particles/final.csv");
        std::ofstream(broken / "particles/final.csv")
            << csv.substr(0, csv.find('\n', csv.find('\n') + 1)) << "\n0,soil,soil,1.5\n";
    }
    const Result r = run_cli("post " + broken.string());
    INFO(r.output);
    CHECK(r.code == 2);
    CHECK(r.output.find("final.csv:3") != std::string::npos);
    // A header that names a column twice (found by fuzz_read_run_csv: rows were checked
    // against the number of distinct names and read past their end).
    {
        const std::string csv = test::read_file(slope_run() / "particles/final.csv");
        const std::size_t eol = csv.find('\n');
        std::ofstream(broken / "particles/final.csv")
            << csv.substr(0, eol) << ",kind" << csv.substr(eol);
    }
    const Result twice = run_cli("post " + broken.string());
    INFO(twice.output);
    CHECK(twice.code == 2);
    CHECK(twice.output.find("final.csv:1: the header has column 'kind' twice") !=
          std::string::npos);
}

TEST_CASE("seisph check: Bishop FS of Griffiths & Lane (1999) example 1 within 3 % of 1.38-1.40") {
    // VERIFICATION.md E.17: FS 1.4 (FE strength reduction), 1.38 (Bishop & Morgenstern charts);
    // 3 % around [1.38, 1.40] is [1.339, 1.442].
    const Result r = run_cli(
        "check " + (test::source_dir() / "configs/verification/griffiths_lane_ex1.toml").string());
    INFO(r.output);
    REQUIRE(r.code == 0);
    const double fs = number_after(r.output, "FS static =");
    CHECK(fs >= 1.339);
    CHECK(fs <= 1.442);
    CHECK(r.output.find("critical circle: centre") != std::string::npos);
    // k_y: where FS reaches 1, so 0 < k_y and the pseudo-static FS at k_y is 1 (checked below).
    const double ky = number_after(r.output, "k_y (FS = 1) =");
    CHECK(ky > 0);
    CHECK(ky < 0.5);
    const Result at_ky = run_cli(
        "check " + (test::source_dir() / "configs/verification/griffiths_lane_ex1.toml").string() +
        " --set post.seismic_coefficient=" + std::to_string(ky));
    REQUIRE(at_ky.code == 0);
    CHECK(number_after(at_ky.output, "FS pseudo-static (k_h =") > 0);
    const auto at = at_ky.output.find(") = ", at_ky.output.find("FS pseudo-static"));
    REQUIRE(at != std::string::npos);
    CHECK(std::strtod(at_ky.output.c_str() + at + 4, nullptr) ==
          doctest::Approx(1.0).epsilon(0.002));
    // Not a slope: said so, still valid.
    const Result tiny = run_cli("check " + (test::source_dir() / "tests/data/tiny.toml").string());
    CHECK(tiny.code == 0);
    CHECK(tiny.output.find("limit equilibrium") != std::string::npos);
    CHECK(tiny.output.find("not applicable") != std::string::npos);
}

TEST_CASE("Newmark next to SPH: a displacement where PGA/g > k_y, n/a where FS_static < 1") {
    const fs::path run = slope_run();
    const std::string s = test::read_file(run / "summary.json");
    const double fs = number_after(s, "\"fs_static\""), ky = number_after(s, "\"k_y\""),
                 pga_g = number_after(s, "\"pga_input_g\"");
    REQUIRE(fs > 1);
    // The harmonic input has amplitude 4 m/s^2.
    CHECK(pga_g == doctest::Approx(4.0 / 9.81).epsilon(0.01));
    REQUIRE(pga_g > ky);
    CHECK(number_after(s, "\"newmark_displacement_m\"") > 0);
    CHECK(number_after(s, "\"sliding_mass_max_displacement_m\"") ==
          number_after(s, "\"max_displacement_m\""));
    CHECK(test::read_file(run / "report.md").find("Newmark") != std::string::npos);

    // Weaker soil in the same files: Bishop FS < 1, so Newmark is n/a.
    const fs::path weak = test::temp_dir("post-weak") / "run";
    fs::copy(run, weak, fs::copy_options::recursive);
    std::string toml = test::read_file(weak / "resolved.toml");
    const auto at = toml.find("cohesion = ", toml.find("[materials."));
    REQUIRE(at != std::string::npos);
    toml.replace(at, toml.find('\n', at) - at, "cohesion = 300.0");
    std::ofstream(weak / "resolved.toml") << toml;
    const Result r = run_cli("post " + weak.string());
    INFO(r.output);
    REQUIRE(r.code == 0);
    const std::string w = test::read_file(weak / "summary.json");
    CHECK(number_after(w, "\"fs_static\"") < 1);
    CHECK(w.find("\"newmark_displacement_m\": null") != std::string::npos);
    CHECK(test::read_file(weak / "report.md").find("fails under gravity alone") !=
          std::string::npos);
}

// The post_process / run_metrics / primary_slip_metrics / timoshenko_cantilever_period cases
// (core functions on hand-made particle sets) moved to tests/unit/test_post.cpp.
