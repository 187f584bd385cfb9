// `seisph bench` machinery on tiny slices: the files and columns it writes, that the error of
// a verification case falls with resolution, the Drucker-Prager throughput run has its
// artificial stress on, and bad options are refused.
#include <doctest/doctest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "../test_util.hpp"
#include "seisph/bench.hpp"
#include "seisph/convergence.hpp"
#include "seisph/json.hpp"

namespace fs = std::filesystem;
using namespace seisph;

namespace {
using Result = test::CliResult;

Result bench_cli(const std::string& args) {
    return test::seisph_cli(std::string("bench ").append(args));
}

using Table = std::vector<std::vector<std::string>>;

Table read_csv(const fs::path& f) {
    Table t;
    std::istringstream in(test::read_file(f));
    std::string line;
    while (std::getline(in, line)) {
        std::vector<std::string> cells;
        std::string cell;
        std::istringstream ls(line);
        while (std::getline(ls, cell, ',')) cells.push_back(cell);
        if (!line.empty() && line.back() == ',') cells.emplace_back();
        t.push_back(cells);
    }
    return t;
}

std::size_t column(const Table& t, const std::string& name) {
    REQUIRE(!t.empty());
    for (std::size_t k = 0; k < t[0].size(); ++k)
        if (t[0][k] == name) return k;
    FAIL("bench.csv has no column " << name);
    return 0;
}

bool is_png(const fs::path& f) {
    const std::string s = test::read_file(f);
    return s.size() > 100 && s.compare(1, 3, "PNG") == 0;
}
}  // namespace

TEST_CASE(
    "bench convergence_order: slopes of log error against log spacing between successive points "
    "and by least squares") {
    // e = 4 dx^2 exactly: order 2 everywhere.
    const ConvergenceOrder o = convergence_order({0.1, 0.05, 0.025}, {4e-2, 1e-2, 2.5e-3});
    REQUIRE(o.successive.size() == 2);
    CHECK(o.successive[0] == doctest::Approx(2.0));
    CHECK(o.successive[1] == doctest::Approx(2.0));
    CHECK(o.fit == doctest::Approx(2.0));
    // An error that grows with resolution has a negative order; a NaN point is left out.
    const ConvergenceOrder g = convergence_order({0.1, 0.05, 0.025}, {1e-2, NAN, 4e-2});
    CHECK(std::isnan(g.successive[0]));
    CHECK(std::isnan(g.successive[1]));
    CHECK(g.fit == doctest::Approx(-1.0));
    CHECK(std::isnan(convergence_order({0.1}, {1e-2}).fit));
}

TEST_CASE(
    "bench: the geostatic accuracy slice writes bench.csv and bench.json and plots and its error "
    "falls with dx") {
    const fs::path out = test::temp_dir("bench-acc");
    // Half the shipped settling time (the column is at rest within about 0.5 s): ~7 s of CPU.
    const Result r = bench_cli(
        "--only accuracy:geostatic --spacings 0.125 0.1 --set 'stages[0].duration=0.5' --out " +
        out.string() + " --configs " + (test::source_dir() / "configs").string());
    INFO(r.output);
    REQUIRE(r.code == 0);
    for (const char* f : {"bench.csv", "bench.json", "accuracy_geostatic.png", "accuracy.png"})
        CHECK_MESSAGE(fs::exists(out / f), f);
    CHECK(is_png(out / "accuracy_geostatic.png"));
    const Table t = read_csv(out / "bench.csv");
    REQUIRE(t.size() == 3);  // header + two resolutions
    const std::size_t sec = column(t, "section"), dx = column(t, "spacing_m"),
                      err = column(t, "error"), wall = column(t, "wall_s"),
                      steps = column(t, "steps"), st = column(t, "status");
    for (const char* c :
         {"particles", "threads", "reference", "value", "interactions_s", "neighbour_search_s"})
        column(t, c);
    for (std::size_t k = 1; k < t.size(); ++k) {
        REQUIRE(t[k].size() == t[0].size());
        CHECK(t[k][sec] == "accuracy");
        CHECK(t[k][st] == "ok");
        CHECK(std::stod(t[k][wall]) > 0);
        CHECK(std::stod(t[k][steps]) > 100);
    }
    CHECK(std::stod(t[1][dx]) == doctest::Approx(0.125));
    CHECK(std::stod(t[1][column(t, "sim_time_s")]) == doctest::Approx(0.5));
    const double e1 = std::stod(t[1][err]), e2 = std::stod(t[2][err]);
    MESSAGE("geostatic L2 error " << e1 << " at dx = 0.125 m, " << e2 << " at dx = 0.1 m");
    CHECK(e1 > 0);
    CHECK(e1 < 0.05);
    CHECK(e2 < e1);
    // the stated tolerance (VERIFICATION.md A.1: 2 %) and the verdict beside each error
    const std::size_t tol = column(t, "tolerance"), within = column(t, "within_tolerance");
    for (std::size_t k = 1; k < t.size(); ++k) {
        CHECK(std::stod(t[k][tol]) == doctest::Approx(0.02));
        CHECK(t[k][within] == (std::stod(t[k][err]) <= 0.02 ? "yes" : "no"));
    }
    const std::string json = test::read_file(out / "bench.json");
    CHECK(json.find("\"order_fit\"") != std::string::npos);
    CHECK(json.find("\"error_measure\"") != std::string::npos);
    CHECK(r.output.find("observed order") != std::string::npos);
}

TEST_CASE("bench: the roofline part measures the ceilings and places each slice under them") {
    const fs::path out = test::temp_dir("bench-roofline");
    const Result r = bench_cli("--only roofline --sizes 1000 --threads 1 --repeats 1 --window 0.2 "
                               "--window-steps 20 --out " +
                               out.string());
    INFO(r.output);
    REQUIRE(r.code == 0);
    const Table t = read_csv(out / "bench.csv");
    const std::size_t sec = column(t, "section"), model = column(t, "model"),
                      pairs = column(t, "pairs_per_particle"),
                      fps = column(t, "flops_per_particle_step"),
                      bps = column(t, "bytes_per_particle_step"), gf = column(t, "gflop_s"),
                      ff = column(t, "fraction_of_peak_flops");
    int rows = 0;
    double f_el = 0, f_dp = 0;
    for (std::size_t k = 1; k < t.size(); ++k) {
        if (t[k][sec] != "roofline") continue;
        ++rows;
        // a 2D lattice at h = 1.2 dx lists the 20 points within 2.52 dx; a particle next to a
        // wall lists the wall's layers instead of the missing soil
        CHECK(std::stod(t[k][pairs]) > 15);
        CHECK(std::stod(t[k][pairs]) < 25);
        CHECK(std::stod(t[k][bps]) > 0);
        CHECK(std::stod(t[k][gf]) > 0);
        CHECK(std::stod(t[k][ff]) > 0);
        (t[k][model] == "drucker_prager" ? f_dp : f_el) = std::stod(t[k][fps]);
    }
    CHECK(rows == 2);  // linear elastic and Drucker-Prager, 1 thread
    // Drucker-Prager with the artificial stress does more per particle-step than elasticity
    CHECK(f_dp > f_el);
    CHECK(f_el > 0);
    const Json doc = parse_json_text(test::read_file(out / "bench.json"), "bench.json");
    CHECK(doc.number_at("roofline.peak_flop_s_per_core") > 1e8);
    CHECK(doc.number_at("roofline.peak_flop_s_per_core_scalar") > 1e8);
    CHECK(doc.number_at("roofline.triad_byte_s_1_thread") > 1e8);
    REQUIRE(doc.at("roofline.hand_count"));
}

TEST_CASE(
    "bench: a tiny Drucker-Prager throughput slice runs with artificial stress and per-phase "
    "timers") {
    const fs::path out = test::temp_dir("bench-tput");
    const Result r =
        bench_cli("--quick --only throughput:drucker_prager --sizes 1000 2000 --threads 1 "
                  "--repeats 2 --window 0.3 --window-steps 50 --out " +
                  out.string());
    INFO(r.output);
    REQUIRE(r.code == 0);
    for (const char* f : {"bench.csv", "bench.json", "throughput.png", "scaling_particles.png"})
        CHECK_MESSAGE(fs::exists(out / f), f);
    const Table t = read_csv(out / "bench.csv");
    REQUIRE(t.size() == 3);
    const std::size_t model = column(t, "model"), as = column(t, "artificial_stress"),
                      bpp = column(t, "bytes_per_particle"), pss = column(t, "per_core"),
                      inter = column(t, "interactions_s"), cons = column(t, "constitutive_s");
    for (std::size_t k = 1; k < t.size(); ++k) {
        CHECK(t[k][model] == "drucker_prager");
        CHECK(t[k][as] == "on");
        CHECK(std::stod(t[k][bpp]) > 0);
        CHECK(std::stod(t[k][pss]) > 0);
        CHECK(std::stod(t[k][inter]) > 0);
        CHECK(std::stod(t[k][cons]) > 0);
    }
    CHECK(test::read_file(out / "bench.json").find("\"cost_ratio_largest_to_smallest\"") !=
          std::string::npos);
    // issue 22 section 2: each slice is the median of its windows, each window at least
    // --window s long and --window-steps steps, min <= median <= max
    const std::size_t reps = column(t, "repeats"), lo = column(t, "particle_steps_per_s_min"),
                      hi = column(t, "particle_steps_per_s_max"),
                      med = column(t, "particle_steps_per_s"), steps = column(t, "steps"),
                      wall = column(t, "wall_s");
    for (std::size_t k = 1; k < t.size(); ++k) {
        CHECK(t[k][reps] == "2");
        CHECK(std::stod(t[k][lo]) <= std::stod(t[k][med]));
        CHECK(std::stod(t[k][med]) <= std::stod(t[k][hi]));
        CHECK(std::stoi(t[k][steps]) >= 2 * 50);
        CHECK(std::stod(t[k][wall]) >= 2 * 0.3);
    }
    const Json doc = parse_json_text(test::read_file(out / "bench.json"), "bench.json");
    REQUIRE(doc.at("throughput_window.repeats"));
    CHECK(doc.number_at("throughput_window.repeats") == 2);
    const Json* rows = doc.get("throughput");
    REQUIRE(rows);
    REQUIRE(rows->array());
    for (const Json& row : *rows->array()) {
        const Json* ws = row.get("windows");
        REQUIRE(ws);
        REQUIRE(ws->array());
        REQUIRE(ws->array()->size() == 2);
        for (const Json& w : *ws->array()) CHECK(w.number_at("steps") >= 50);
        const double a = (*ws->array())[0].number_at("particle_steps_per_s"),
                     b = (*ws->array())[1].number_at("particle_steps_per_s");
        CHECK(row.number_at("particle_steps_per_s") == doctest::Approx(0.5 * (a + b)));
    }
}

TEST_CASE(
    "bench: the collapse throughput slice runs Bui's column with Drucker-Prager, artificial "
    "stress on, plastic from the start") {
    // The issue 3 benchmark at a tiny size: --sizes sets the soil particle count (default 1e5).
    const fs::path out = test::temp_dir("bench-collapse");
    const Result r = bench_cli(
        "--quick --only throughput:collapse --sizes 2000 --threads 1 --repeats 1 --window 0.2 "
        "--window-steps 20 --out " +
        out.string());
    INFO(r.output);
    REQUIRE(r.code == 0);
    const Table t = read_csv(out / "bench.csv");
    REQUIRE(t.size() == 2);
    CHECK(t[1][column(t, "case")] == "bui2008_collapse");
    CHECK(t[1][column(t, "model")] == "drucker_prager");
    CHECK(t[1][column(t, "artificial_stress")] == "on");
    // 0.2 m x 0.1 m at dx = sqrt(0.02 / 2000) = 3.16 mm: about 2000 soil particles plus the tank
    CHECK(std::stod(t[1][column(t, "spacing_m")]) == doctest::Approx(std::sqrt(0.02 / 2000)));
    CHECK(std::stod(t[1][column(t, "particles")]) > 2000);
    CHECK(std::stod(t[1][column(t, "per_core")]) > 0);
    const Json doc = parse_json_text(test::read_file(out / "bench.json"), "bench.json");
    const Json* rows = doc.get("throughput_collapse");
    REQUIRE(rows != nullptr);
    const Json* plastic = rows->find("plastic_fraction");
    REQUIRE(plastic != nullptr);
    // the K0 state of nu = 0.3 lies beyond the phi = 19.8 deg cone (VERIFICATION.md A.1)
    MESSAGE("plastic fraction of the soil in the timed window: " << plastic->number());
    CHECK(plastic->number() > 0.5);
}

TEST_CASE(
    "bench: an unknown part or a bad spacing or thread count is bad input (exit 2) naming the "
    "option") {
    const fs::path out = test::temp_dir("bench-bad");
    Result r = bench_cli("--only bogus --out " + out.string());
    CHECK(r.code == 2);
    CHECK(r.output.find("--only bogus") != std::string::npos);
    CHECK(r.output.find("accuracy:geostatic") != std::string::npos);  // lists what is valid
    r = bench_cli("--only accuracy:geostatic --spacings 0 --out " + out.string());
    CHECK(r.code == 2);
    CHECK(r.output.find("--spacings") != std::string::npos);
    r = bench_cli("--only throughput --repeats 0 --out " + out.string());
    CHECK(r.code == 2);
    CHECK(r.output.find("--repeats 0") != std::string::npos);
    r = bench_cli("--only throughput --window 0 --out " + out.string());
    CHECK(r.code == 2);
    CHECK(r.output.find("--window 0") != std::string::npos);
    r = bench_cli("--only throughput --threads 0 --out " + out.string());
    CHECK(r.code == 2);
    CHECK(r.output.find("--threads 0") != std::string::npos);
    CHECK(!fs::exists(out / "bench.csv"));
}

TEST_CASE(
    "bench slope_convergence: one slope case at three spacings, its cost rows and estimates equal "
    "those from the runs' own summary.json, not in the default set, bad spacings refused") {
    const fs::path out = test::temp_dir("bench-slope-conv");
    // dx = 1.0, 0.7, 0.5 m and a 1 s motion (the study's 10 s shortened by --set): seconds.
    const Result r = bench_cli(
        "--only slope_convergence --slope-spacings 1.0 0.7 0.5 --slope-case 60deg_shaken "
        "--set ground_motions.kobe.duration=1.0 --set ground_motions.kobe.t1=0.2 "
        "--set ground_motions.kobe.t2=0.6 --set stages[1].duration=1.0 --out " +
        out.string());
    INFO(r.output);
    REQUIRE(r.code == 0);
    const Json doc = parse_json_text(test::read_file(out / "bench.json"), "bench.json");
    const Json* sc = doc.get("slope_convergence");
    REQUIRE(sc);
    CHECK(*sc->get("case")->string() == "60deg_shaken");
    const std::vector<double> h = {1.0, 0.7, 0.5};
    std::vector<Json> sums;
    for (const char* d :
         {"slope_60deg_shaken_dx1", "slope_60deg_shaken_dx0.7", "slope_60deg_shaken_dx0.5"}) {
        const fs::path f = out / "runs" / d / "summary.json";
        REQUIRE_MESSAGE(fs::exists(f), f);
        sums.push_back(parse_json_text(test::read_file(f), f.string()));
        CHECK(sums.back().number_at("sim_time_s") == doctest::Approx(3.0).epsilon(0.01));
    }
    for (const char* m : {"max_displacement_m", "influence_range_m"}) {
        std::vector<double> f;
        for (const auto& s : sums) f.push_back(s.number_at(std::string("metrics.") + m));
        const ConvergenceEstimate e = estimate_convergence(h, f);
        const Json* je = sc->at(std::string("estimates.") + m);
        REQUIRE(je);
        CHECK(*je->get("status")->string() == e.status);
        for (std::size_t k = 0; k < 3; ++k)
            CHECK(je->get("values")->array()->at(k).number() == doctest::Approx(f[k]));
        if (std::isfinite(e.error)) CHECK(je->number_at("error") == doctest::Approx(e.error));
    }
    const Table t = read_csv(out / "bench.csv");
    const std::size_t sec = column(t, "section"), dx = column(t, "spacing_m");
    int levels = 0, estimates = 0;
    for (std::size_t i = 1; i < t.size(); ++i) {
        levels += t[i][sec] == "slope_convergence";
        estimates += t[i][sec] == "slope_convergence_estimate";
        if (t[i][sec] == "slope_convergence_estimate") CHECK(t[i][dx] == "0.5");
    }
    CHECK(levels == 3);
    CHECK(estimates >= 4);
    // not part of the default set (it is about 1.5 h), and two spacings are too few
    CHECK(std::find(bench_parts().begin(), bench_parts().end(), "slope_convergence") !=
          bench_parts().end());
    const Result bad = bench_cli("--only slope_convergence --slope-spacings 0.4 0.2 --out " +
                                 (out / "bad").string());
    CHECK(bad.code == 2);
    CHECK(bad.output.find("--slope-spacings: 2 given") != std::string::npos);
    const Result up = bench_cli("--only slope_convergence --slope-spacings 0.1 0.2 0.4 --out " +
                                (out / "bad2").string());
    CHECK(up.code == 2);
    CHECK(up.output.find("decrease") != std::string::npos);
    const Result nocase =
        bench_cli("--only slope_convergence --slope-case 45deg --out " + (out / "bad3").string());
    CHECK(nocase.code == 2);
    CHECK(nocase.output.find("valid: 30deg_static") != std::string::npos);
}
