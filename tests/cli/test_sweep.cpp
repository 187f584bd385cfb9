// seisph sweep: the quick slope study end to end (structure and physics, not the paper's
// numbers), resuming, a failed case in the table, and bad study files.
#include <doctest/doctest.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "../test_util.hpp"
#include "seisph/convergence.hpp"
#include "seisph/intensity.hpp"
#include "seisph/json.hpp"
#include "seisph/post.hpp"
#include "seisph/sweep.hpp"

namespace fs = std::filesystem;
using namespace seisph;

namespace {
using Result = test::CliResult;

Result sweep_cli(const std::string& args) {
    return test::seisph_cli(std::string("sweep ").append(args));
}

using Table = std::vector<std::map<std::string, std::string>>;

Table read_csv(const fs::path& f) {
    std::ifstream in(f);
    REQUIRE(in.good());
    auto split = [](const std::string& line) {
        std::vector<std::string> v;
        std::stringstream ss(line);
        std::string cell;
        while (std::getline(ss, cell, ',')) v.push_back(cell);
        if (!line.empty() && line.back() == ',') v.emplace_back();
        return v;
    };
    std::string line;
    std::getline(in, line);
    const auto header = split(line);
    Table t;
    while (std::getline(in, line)) {
        const auto cells = split(line);
        REQUIRE_MESSAGE(cells.size() == header.size(), "row: " << line);
        std::map<std::string, std::string> row;
        for (std::size_t i = 0; i < header.size(); ++i) row[header[i]] = cells[i];
        t.push_back(row);
    }
    return t;
}

double num(const std::map<std::string, std::string>& row, const std::string& key) {
    auto it = row.find(key);
    REQUIRE_MESSAGE(it != row.end(), "no column " << key);
    REQUIRE_MESSAGE(!it->second.empty(), "empty " << key << " in case " << row.at("case"));
    return std::stod(it->second);
}

fs::path write(const fs::path& f, const std::string& text) {
    std::ofstream(f) << text;
    return f;
}
}  // namespace

TEST_CASE(
    "sweep --quick: the slope study table, plots and report - influence range grows with angle - "
    "resume") {
    const fs::path out = test::temp_dir("sweep") / "study";
    const std::string args = (test::source_dir() / "configs/studies/slope_angles.toml").string() +
                             " --quick --jobs 2 --quiet --out " + out.string();
    const Result r = sweep_cli(args);
    INFO(r.output);
    REQUIRE(r.code == 0);
    const Table t = read_csv(out / "study.csv");
    REQUIRE(t.size() == 8);
    const std::vector<std::string> thresholds = {"0.1", "0.2", "0.3", "0.4"};
    for (const char* col : {"case", "angle_deg", "shaking", "status", "wall_s", "steps",
                            "max_displacement_m", "influence_range_m", "bishop_fs"})
        CHECK_MESSAGE(t[0].count(col) == 1, "column " << col);
    std::map<double, double> influence;  // shaken: angle -> influence range
    for (const auto& row : t) {
        INFO("case " << row.at("case"));
        CHECK(row.at("status") == "ok");
        CHECK(num(row, "steps") > 0);
        // Bishop FS > 1 for every slope of the main study (the documented cohesion change).
        CHECK(num(row, "bishop_fs") > 1.0);
        const double H = num(row, "slope_height_m");
        if (row.at("shaking") == "false") {
            // stable without shaking: below 1 % of the slope height
            CHECK(num(row, "max_displacement_m") < 0.01 * H);
            continue;
        }
        REQUIRE(row.at("shaking") == "true");
        CHECK(num(row, "max_displacement_m") > 0.01 * H);  // fails under shaking
        influence[num(row, "angle_deg")] = num(row, "influence_range_m");
        // Sliding volumes: positive at the smallest threshold and at every threshold for the
        // steepest slope; falling as the threshold rises while they are positive. (The 30 deg
        // slope, k_y = 0.37 against a 0.25 g input, moves about 0.2-0.3 m: nothing passes the
        // 0.3 and 0.4 m thresholds there, so zero volumes are right for it.)
        double previous = INFINITY;
        for (const auto& th : thresholds) {
            const double v = num(row, "sliding_volume_m3_" + th);
            INFO("sliding volume at " << th << " m, angle " << num(row, "angle_deg"));
            if (th == thresholds.front() || num(row, "angle_deg") == 60.0) CHECK(v > 0);
            if (previous > 0)
                CHECK(v < previous);
            else
                CHECK(v == 0);
            previous = v;
        }
    }
    REQUIRE(influence.size() == 4);
    for (auto it = std::next(influence.begin()); it != influence.end(); ++it)
        CHECK_MESSAGE(it->second > std::prev(it)->second,
                      "influence range at " << it->first << " deg");
    const std::string report = test::read_file(out / "report.md");
    CHECK(report.find("9.5 kPa") != std::string::npos);  // the documented change
    CHECK(report.find("**3)**") != std::string::npos);
    CHECK(report.find("**4)**") != std::string::npos);
    for (const char* png : {"sliding_volume_vs_angle_deg.png", "influence_range_vs_angle_deg.png"})
        CHECK_MESSAGE(fs::file_size(out / png) > 1000, png);

    // Resume: nothing reruns; then a case whose result is gone runs again, alone.
    const auto stamp = fs::last_write_time(out / "cases/30deg_shaken/summary.json");
    const Result again =
        sweep_cli(args.substr(0, args.find(" --quiet")) + " --out " + out.string());
    INFO(again.output);
    CHECK(again.code == 0);
    CHECK(again.output.find("(0 to run, 8 finished before)") != std::string::npos);
    CHECK(fs::last_write_time(out / "cases/30deg_shaken/summary.json") == stamp);
    CHECK(read_csv(out / "study.csv").size() == 8);
    fs::remove(out / "cases/60deg_static/summary.json");
    const Result third =
        sweep_cli(args.substr(0, args.find(" --quiet")) + " --out " + out.string());
    INFO(third.output);
    CHECK(third.code == 0);
    CHECK(third.output.find("(1 to run, 7 finished before)") != std::string::npos);
    CHECK(third.output.find("60deg_static: exit 0") != std::string::npos);
    CHECK(fs::last_write_time(out / "cases/30deg_shaken/summary.json") == stamp);
}

TEST_CASE(
    "sweep: a case that fails numerically is in the table with its status and the study goes on") {
    const fs::path dir = test::temp_dir("sweep-fail");
    const fs::path study =
        write(dir / "s.toml",
              "[study]\nbase = \"" + (test::source_dir() / "tests/data/tiny.toml").string() +
                  "\"\n[study.set]\n\"stages[0].damping\" = 0.0\n"
                  "\"bodies.block.velocity\" = [0.0, 10.0]\n"
                  "\"post.front_thickness\" = [0.25]\n\"post.front_bin\" = 0.2\n"
                  "[[axes]]\nname = \"top\"\nkey = \"domain.max\"\n"
                  "values = [[1.5, 2.0], [1.5, 0.5]]\nlabels = [\"roomy\", \"tight\"]\n");
    // "tight": the block's top (y = 0.5 m) on the domain's edge, so the block thrown upwards
    // leaves it (a domain below the block's top is an input error, exit 2, since issue 20).
    const Result r =
        sweep_cli(study.string() + " --jobs 2 --quiet --out " + (dir / "out").string());
    INFO(r.output);
    CHECK(r.code == 3);
    const Table t = read_csv(dir / "out/study.csv");
    REQUIRE(t.size() == 2);
    CHECK(t[0].at("case") == "roomy");
    CHECK(t[0].at("status") == "ok");
    CHECK(t[1].at("status") == "left_domain");  // thrown out at 10 m/s, not a blow-up
    CHECK(t[1].at("exit_code") == "3");
    // the block (x in [0, 1] m, 0.5 m thick) thins below 0.25 m at its edge, x = 1 m
    CHECK(std::stod(t[0].at("front_at_thickness_m_0.25")) == doctest::Approx(1.0).epsilon(0.02));
    CHECK(fs::exists(dir / "out/report.md"));
}

TEST_CASE("sweep: bad study files exit 2 naming the key, before any case runs") {
    const fs::path dir = test::temp_dir("sweep-bad");
    const std::string base = (test::source_dir() / "tests/data/tiny.toml").string();
    struct Bad {
        std::string text, expect;
    };
    const std::vector<Bad> bad = {
        {"[study]\nbse = \"x.toml\"\n[[axes]]\nname = \"a\"\nkey = \"k\"\nvalues = [1]\n",
         "study.bse: unknown key (did you mean 'base'?)"},
        {"[study]\nbase = \"" + base +
             "\"\n[[axes]]\nname = \"d\"\nkey = \"discretisation.spacing\"\n"
             "values = [0.1]\nlables = [\"a\"]\n",
         "axes[0].lables: unknown key (did you mean 'labels'?)"},
        {"[study]\nbase = \"" + base +
             "\"\n[[axes]]\nname = \"d\"\nkey = \"discretisation.spacng\"\nvalues = [0.1]\n",
         "spacng"},
        {"[study]\nbase = \"" + base +
             "\"\n[[axes]]\nname = \"s\"\nlevels = [{ name = \"x\", set = { "
             "\"materials.soil.young_modulus\" = -1.0 } }]\n",
         "young_modulus"},
        {"[study]\nbase = \"" + base +
             "\"\n[[axes]]\nname = \"d\"\nkey = \"discretisation.spacing\"\nvalues = [0.1]\n",
         "--quick given but the study has no [quick] table"},
        {"[study]\nbase = \"nowhere.toml\"\n[[axes]]\nname = \"d\"\nkey = \"k\"\nvalues = [0.1]\n",
         "no such file"},
    };
    int i = 0;
    for (const auto& b : bad) {
        const fs::path f = write(dir / ("bad" + std::to_string(i++) + ".toml"), b.text);
        const fs::path out = dir / ("out" + std::to_string(i));
        const bool quick = b.expect.find("--quick") != std::string::npos;
        const Result r =
            sweep_cli(f.string() + (quick ? " --quick" : "") + " --out " + out.string());
        INFO(b.text);
        INFO(r.output);
        CHECK(r.code == 2);
        CHECK(r.output.find(b.expect) != std::string::npos);
        CHECK_FALSE(fs::exists(out));  // nothing written
    }
}

TEST_CASE("configs/slope: the eight Table 3 cases validate with Table 4 soil and dx = 0.2 m") {
    int n = 0;
    for (const auto& e : fs::directory_iterator(test::source_dir() / "configs/slope")) {
        const std::string name = e.path().filename().string();
        if (name.rfind("case_", 0) != 0) continue;
        ++n;
        const test::CliResult r = test::seisph_cli("check " + e.path().string());
        const std::string& out = r.output;
        INFO(name << ": " << out);
        CHECK(r.code == 0);
        CHECK(out.find("cohesion = 500.0") != std::string::npos);
        CHECK(out.find("spacing = 0.2\n") != std::string::npos);
        const bool shaken = name.find("-2.toml") != std::string::npos;
        CHECK((out.find("ground_motion = 'kobe'") != std::string::npos) == shaken);
    }
    CHECK(n == 8);
}

// ---- record suites (issue 17, sections 2 and 6) -------------------------------------------

namespace {
/// EN 1998-1 eqs. 3.2-3.5 with eta = 1, written out here independently of intensity.cpp.
double ec8(double T, double ag, double S, double TB, double TC, double TD) {
    if (T <= TB) return ag * S * (1 + T / TB * 1.5);
    if (T <= TC) return ag * S * 2.5;
    if (T <= TD) return ag * S * 2.5 * TC / T;
    return ag * S * 2.5 * TC * TD / (T * T);
}
}  // namespace

TEST_CASE(
    "sweep: a record suite scaled to an EC8 spectrum - the runs' own inputs carry the factors, "
    "their mean spectrum is >= 90 % of the target, suite.csv's medians") {
    const fs::path dir = test::temp_dir("sweep-suite");
    const fs::path lomap =
        test::source_dir() / "../shared/reference/motions/RSN753_LOMAP_CLS000.AT2";
    const bool real = fs::exists(lomap);
    if (!real) MESSAGE("the shared Loma Prieta record is absent: the suite is synthetic only");
    const std::string kt = ", duration = 3.0, t1 = 0.5, t2 = 2.0, start_time = 1.0 }";
    std::string records =
        "  { label = \"kt1\", type = \"synthetic\", seed = 1, omega_g = 9.0" + kt +
        ",\n  { label = \"kt2\", type = \"synthetic\", seed = 2, omega_g = 14.0" + kt + ",\n";
    if (real)
        records += "  { label = \"lomap\", type = \"record\", file = \"" + lomap.string() +
                   "\", start_time = 1.0 },\n";  // its first 3 s (the peak is later)
    const fs::path study = write(
        dir / "suite.toml",
        "[study]\nname = \"tiny_suite\"\nbase = \"" +
            (test::source_dir() / "configs/slope/case_1-2.toml").string() +
            "\"\n[study.set]\n\"materials.soil.cohesion\" = 9500.0\n"
            "\"discretisation.spacing\" = 0.5\n\"stages[1].duration\" = 3.0\n"
            "\"stages[2].duration\" = 0.5\n\"output.snapshot_interval\" = 0.0\n"
            "[[axes]]\nname = \"record\"\nmotion = \"kobe\"\nrecords = [\n" +
            records +
            "]\nscale = { target = \"spectrum\", ec8 = { ag = 2.0, S = 1.2, TB = 0.15, TC = 0.5, "
            "TD = 2.0 }, periods = [0.1, 1.0], n_periods = 12 }\n"
            "[[axes]]\nname = \"shaking\"\nlevels = [ { name = \"false\", label = \"static\", set "
            "= { \"stages[1].ground_motion\" = \"\" } }, { name = \"true\", label = \"shaken\", "
            "set = {} } ]\n");
    const Result r =
        sweep_cli(study.string() + " --jobs 2 --quiet --out " + (dir / "out").string());
    INFO(r.output);
    REQUIRE(r.code == 0);
    const std::size_t n = real ? 3 : 2;
    const Table t = read_csv(dir / "out/study.csv");
    REQUIRE(t.size() == 2 * n);
    const Table rec = read_csv(dir / "out/suite_records.csv");
    REQUIRE(rec.size() == n);
    std::map<std::string, double> factor, pga;
    for (const auto& row : rec)
        factor[row.at("record")] = num(row, "scale_factor"),
        pga[row.at("record")] = num(row, "pga_m_s2");
    // Each shaken run's own input (its summary, from the applied base acceleration) has the
    // PGA the sweep meant it to have; a static case has no input.
    std::vector<double> mean;
    std::vector<double> periods;
    std::vector<double> dmax;
    for (const auto& row : t) {
        INFO(row.at("case"));
        CHECK(row.at("status") == "ok");
        CHECK(row.at("record_label") == row.at("record"));
        CHECK(num(row, "record_scale_factor") == doctest::Approx(factor.at(row.at("record"))));
        if (row.at("shaking") == "false") {
            CHECK(row.at("input_pga_m_s2").empty());
            continue;
        }
        CHECK(num(row, "input_pga_m_s2") ==
              doctest::Approx(pga.at(row.at("record"))).epsilon(1e-5));
        CHECK(num(row, "input_pgv_m_s") > 0);
        CHECK(num(row, "input_arias_intensity_m_s") > 0);
        dmax.push_back(num(row, "max_displacement_m"));
        const Json sum = parse_json_text(
            test::read_file(dir / "out/cases" / row.at("case") / "summary.json"), "summary.json");
        const Json* sp = sum.at("metrics.input_motion.spectrum");
        REQUIRE(sp != nullptr);
        const auto* T = sp->get("periods_s")->array();
        const auto* sa = sp->get("sa_m_s2")->array();
        REQUIRE(T != nullptr);
        if (periods.empty()) periods.resize(T->size()), mean.assign(T->size(), 0.0);
        for (std::size_t k = 0; k < T->size(); ++k)
            periods[k] = (*T)[k].number(), mean[k] += (*sa)[k].number() / double(n);
    }
    REQUIRE(dmax.size() == n);
    // The suite mean of the runs' own 5 % spectra against the target written out above, at the
    // 12 periods the sweep fits (log-spaced over 0.1-1 s): each spectrum computed here from the
    // run's own input_motion.csv (the applied base acceleration). The sweep lifts the mean to
    // 90 % of the target at those periods (ASCE 7-16 16.2.3.2).
    std::vector<double> fit;
    for (int i = 0; i < 12; ++i) fit.push_back(0.1 * std::pow(10.0, i / 11.0));
    std::vector<double> fit_mean(fit.size(), 0.0);
    for (const auto& row : t) {
        if (row.at("shaking") != "true") continue;
        const auto in =
            read_input_motion_csv(dir / "out/cases" / row.at("case") / "input_motion.csv");
        const auto sa = motion::response_spectrum(in.ax, in.dt, fit);
        for (std::size_t k = 0; k < fit.size(); ++k) fit_mean[k] += sa[k] / double(n);
    }
    double worst = INFINITY;
    for (std::size_t k = 0; k < fit.size(); ++k) {
        const double target = ec8(fit[k], 2.0, 1.2, 0.15, 0.5, 2.0);
        INFO("T = " << fit[k] << " s: mean " << fit_mean[k] << ", target " << target);
        CHECK(fit_mean[k] >= 0.9 * target * (1 - 1e-6));
        worst = std::min(worst, fit_mean[k] / target);
    }
    MESSAGE("suite mean / target, lowest over the 12 fit periods: " << worst);
    // Between the fit periods (the runs' 41 spectrum periods) the mean is reported, not held to
    // the rule.
    int inside = 0;
    for (std::size_t k = 0; k < periods.size(); ++k)
        if (periods[k] >= 0.1 && periods[k] <= 1.0) {
            ++inside;
            MESSAGE("T = " << periods[k] << " s: mean / target "
                           << mean[k] / ec8(periods[k], 2.0, 1.2, 0.15, 0.5, 2.0));
        }
    CHECK(inside >= 5);
    // suite.csv: per shaking level, the median across the records computed here
    const Table st = read_csv(dir / "out/suite.csv");
    REQUIRE(st.size() == 2);
    for (const auto& row : st) {
        CHECK(num(row, "records") == n);
        if (row.at("shaking") != "true") continue;
        std::sort(dmax.begin(), dmax.end());
        const double median = n % 2 ? dmax[n / 2] : 0.5 * (dmax[n / 2 - 1] + dmax[n / 2]);
        CHECK(num(row, "max_displacement_m_median") == doctest::Approx(median).epsilon(1e-5));
        const double p = num(row, "max_displacement_p_over_5cm_at_median_pga");
        CHECK(p >= 0);
        CHECK(p <= 1);
    }
    CHECK(fs::exists(dir / "out/suite_spectra.png"));
    CHECK(fs::exists(dir / "out/fragility_shaken.png"));
    const std::string md = test::read_file(dir / "out/report.md");
    CHECK(md.find("## Record suite `record`") != std::string::npos);
    CHECK(md.find("**meets** the 90 % rule") != std::string::npos);
    CHECK(md.find("## Probabilities across the suite") != std::string::npos);
}

TEST_CASE("sweep: bad record-suite axes exit 2 naming the key path") {
    const fs::path dir = test::temp_dir("sweep-suite-bad");
    fs::create_directories(dir / "empty");
    const std::string head = "[study]\nbase = \"" +
                             (test::source_dir() / "configs/slope/case_1-2.toml").string() +
                             "\"\n[[axes]]\nname = \"record\"\nmotion = \"kobe\"\n";
    const std::string kt = "records = [ { type = \"synthetic\", seed = 1 } ]\n";
    struct Bad {
        std::string text, expect;
    };
    const std::vector<Bad> bad = {
        {head + kt +
             "scale = { target = \"spectrum\", ec8 = { ag = 2.0 }, periods = [0.1, 1.0], "
             "perods = 3 }\n",
         "axes[0].scale.perods: unknown key (did you mean 'periods'?)"},
        {head + kt + "scale = { target = \"sd\", value = 1.0 }\n",
         "axes[0].scale.target: \"sd\": expected \"pga\", \"sa\" or \"spectrum\""},
        {head + kt + "scale = { target = \"pga\", value = -1.0 }\n",
         "axes[0].scale.value: -1: must be > 0"},
        {head + kt + "scale = { target = \"spectrum\", ec8 = { ag = 2.0, TX = 1.0 }, t1 = 0.5 }\n",
         "axes[0].scale.ec8.TX: unknown key"},
        {head + kt +
             "scale = { target = \"spectrum\", ec8 = { ag = 2.0 }, t1 = 0.5, periods = "
             "[0.1, 1.0] }\n",
         "give either periods"},
        {head + "records = [ { type = \"harmonic\" } ]\n", "axes[0].records[0].type: \"harmonic\""},
        {head + "records = [ { type = \"record\", file = \"nowhere.AT2\" } ]\n",
         "axes[0].records[0].file: \"nowhere.AT2\": no such file"},
        {head + "records = [ { type = \"record\", file = \"nowhere.AT2\", optional = true } ]\n",
         "axes[0]: no records"},
        {head + "records = [ { type = \"synthetic\", seed = 1, omega_gg = 3.0 } ]\n" +
             "scale = { target = \"pga\", value = 2.0 }\n",
         "omega_gg"},
        {head + kt + "fragility_im = \"pgd\"\n", "axes[0].fragility_im: \"pgd\""},
        {head + "folder = \"no_such_dir\"\n", "axes[0].folder: \"no_such_dir\": no such folder"},
        {head + kt +
             "scale = { target = \"spectrum\", table = [[0.1, 4.0], [0.05, 3.0]], periods = "
             "[0.1, 1.0] }\n",
         "axes[0].scale.table[1]: periods must increase"},
        {head + kt +
             "scale = { target = \"spectrum\", table = [[0.1, 4.0], [0.5, 3.0]], periods = "
             "[0.1, 1.0] }\n",
         "not the fit range"},
        {head + kt +
             "scale = { target = \"spectrum\", table = [[0.1, 4.0], [1.0, 3.0]], ec8 = { ag = "
             "2.0 }, periods = [0.1, 1.0] }\n",
         "give ec8 or table, not both"},
        {head + "folder = \"empty\"\n", "no *.AT2 or *.csv record in it"},
        {head + "records = [ { label = \"a\", type = \"synthetic\" }, { label = \"a\", type = "
                "\"synthetic\" } ]\n",
         "record label \"a\" appears twice"},
        {"[study]\nbase = \"" + (test::source_dir() / "configs/slope/case_1-2.toml").string() +
             "\"\n[[axes]]\nname = \"record\"\nmotion = \"quake\"\n" + kt +
             "scale = { target = \"pga\", value = 2.0 }\n",
         "axes[0].motion: \"quake\": the base case has no [ground_motions.quake]"},
    };
    int i = 0;
    for (const auto& b : bad) {
        const fs::path f = write(dir / ("bad" + std::to_string(i++) + ".toml"), b.text);
        const fs::path out = dir / ("out" + std::to_string(i));
        const Result r = sweep_cli(f.string() + " --out " + out.string());
        INFO(b.text);
        INFO(r.output);
        CHECK(r.code == 2);
        CHECK(r.output.find(b.expect) != std::string::npos);
        CHECK_FALSE(fs::exists(out));
    }
}

TEST_CASE("sweep: a suite scaled to a PGA and to Sa(0.5 s): each run's own input has the target") {
    const fs::path dir = test::temp_dir("sweep-suite-pga");
    for (const std::string target : {"pga", "sa"}) {
        const std::string scale = target == "pga"
                                      ? "{ target = \"pga\", value = 2.0 }"
                                      : "{ target = \"sa\", period = 0.5, value = 4.0 }";
        const std::string kt = ", duration = 2.0, t1 = 0.5, t2 = 1.5, start_time = 1.0 }";
        const fs::path study = write(
            dir / (target + ".toml"),
            "[study]\nbase = \"" + (test::source_dir() / "configs/slope/case_1-2.toml").string() +
                "\"\n[study.set]\n\"materials.soil.cohesion\" = 9500.0\n"
                "\"discretisation.spacing\" = 0.5\n\"stages[1].duration\" = 2.0\n"
                "\"stages[2].duration\" = 0.2\n\"output.snapshot_interval\" = 0.0\n"
                "[[axes]]\nname = \"record\"\nmotion = \"kobe\"\nrecords = [\n"
                "  { type = \"synthetic\", seed = 7, omega_g = 10.0" +
                kt + ",\n  { type = \"synthetic\", seed = 8, omega_g = 20.0, target_pga = 3.0" +
                kt + " ]\nscale = " + scale + "\n");
        const fs::path out = dir / ("out_" + target);
        const Result r = sweep_cli(study.string() + " --jobs 2 --quiet --out " + out.string());
        INFO(target << ": " << r.output);
        REQUIRE(r.code == 0);
        const Table t = read_csv(out / "study.csv");
        REQUIRE(t.size() == 2);
        CHECK(t[0].at("record") == "synthetic1");
        for (const auto& row : t) {
            INFO(row.at("case"));
            if (target == "pga") {
                CHECK(num(row, "input_pga_m_s2") == doctest::Approx(2.0).epsilon(1e-6));
                continue;
            }
            // Sa(0.5 s) of the run's own input, interpolated log-log between the summary's
            // spectrum periods (the sweep evaluates it at 0.5 s exactly): within 3 %.
            const Json sum = parse_json_text(
                test::read_file(out / "cases" / row.at("case") / "summary.json"), "summary.json");
            const Json* sp = sum.at("metrics.input_motion.spectrum");
            REQUIRE(sp != nullptr);
            const auto& T = *sp->get("periods_s")->array();
            const auto& sa = *sp->get("sa_m_s2")->array();
            double v = NAN;
            for (std::size_t k = 0; k + 1 < T.size(); ++k)
                if (T[k].number() <= 0.5 && T[k + 1].number() >= 0.5) {
                    const double w =
                        std::log(0.5 / T[k].number()) / std::log(T[k + 1].number() / T[k].number());
                    v = std::exp((1 - w) * std::log(sa[k].number()) +
                                 w * std::log(sa[k + 1].number()));
                    break;
                }
            CHECK(v == doctest::Approx(4.0).epsilon(0.03));
        }
    }
}

TEST_CASE("sweep: a suite scaled to a target spectrum given as a table: the 90 % rule holds") {
    // A flat target, Sa = 4 m/s^2 from 0.1 to 1 s, as points [[T, Sa], ...]; the fit range
    // 0.2-0.8 s on 6 log-spaced periods. The suite mean of the runs' own spectra (computed here
    // from their input_motion.csv) is at least 90 % of 4 m/s^2 at each of them.
    const fs::path dir = test::temp_dir("sweep-suite-table");
    const std::string kt = ", duration = 2.0, t1 = 0.5, t2 = 1.5, start_time = 1.0 }";
    const fs::path study = write(
        dir / "table.toml",
        "[study]\nbase = \"" + (test::source_dir() / "configs/slope/case_1-2.toml").string() +
            "\"\n[study.set]\n\"materials.soil.cohesion\" = 9500.0\n"
            "\"discretisation.spacing\" = 0.5\n\"stages[1].duration\" = 2.0\n"
            "\"stages[2].duration\" = 0.2\n\"output.snapshot_interval\" = 0.0\n"
            "[[axes]]\nname = \"record\"\nmotion = \"kobe\"\nrecords = [\n"
            "  { type = \"synthetic\", seed = 7, omega_g = 10.0" +
            kt + ",\n  { type = \"synthetic\", seed = 8, omega_g = 20.0" + kt +
            " ]\nscale = { target = \"spectrum\", table = [[0.1, 4.0], [1.0, 4.0]], periods = "
            "[0.2, 0.8], n_periods = 6 }\n");
    const fs::path out = dir / "out";
    const Result r = sweep_cli(study.string() + " --jobs 2 --quiet --out " + out.string());
    INFO(r.output);
    REQUIRE(r.code == 0);
    const Table t = read_csv(out / "study.csv");
    REQUIRE(t.size() == 2);
    std::vector<double> fit, mean(6, 0.0);
    for (int i = 0; i < 6; ++i) fit.push_back(0.2 * std::pow(4.0, i / 5.0));
    for (const auto& row : t) {
        const auto in = read_input_motion_csv(out / "cases" / row.at("case") / "input_motion.csv");
        const auto sa = motion::response_spectrum(in.ax, in.dt, fit);
        for (std::size_t k = 0; k < fit.size(); ++k) mean[k] += sa[k] / 2.0;
    }
    for (std::size_t k = 0; k < fit.size(); ++k) {
        INFO("T = " << fit[k] << " s: mean " << mean[k]);
        CHECK(mean[k] >= 0.9 * 4.0 * (1 - 1e-6));
    }
    CHECK(test::read_file(out / "report.md").find("spectrum table") != std::string::npos);
}

TEST_CASE(
    "sweep [convergence]: every case at three spacings, study.csv, convergence.csv and the "
    "report carry the estimates computed from the runs' own summary.json, --no-run") {
    const fs::path dir = test::temp_dir("sweep-convergence");
    // Two slopes, each at dx = 1.0, 0.7, 0.5 m (a varying ratio: 1.43 then 1.4), 0.6 s of a
    // short motion: cheap (about 1,000 particles at the finest), and the sliding volumes and
    // displacements are nonzero.
    const fs::path study = write(
        dir / "conv.toml",
        "[study]\nname = \"conv\"\nbase = \"" +
            (test::source_dir() / "configs/slope/case_1-2.toml").string() +
            "\"\n[study.set]\n\"materials.soil.cohesion\" = 2000.0\n"
            "\"ground_motions.kobe.duration\" = 0.6\n\"ground_motions.kobe.t1\" = 0.1\n"
            "\"ground_motions.kobe.t2\" = 0.4\n\"stages[1].duration\" = 0.6\n"
            "\"stages[2].duration\" = 0.1\n\"output.snapshot_interval\" = 0.0\n"
            "[[axes]]\nname = \"angle_deg\"\nkey = \"bodies.slope.angle\"\nvalues = [40.0, 60.0]\n"
            "labels = [\"40deg\", \"60deg\"]\n"
            "[convergence]\nkey = \"discretisation.spacing\"\nvalues = [1.0, 0.7, 0.5]\n");
    const fs::path out = dir / "out";
    const Result r = sweep_cli(study.string() + " --jobs 2 --quiet --out " + out.string());
    INFO(r.output);
    REQUIRE(r.code == 0);
    const std::vector<std::string> cases = {"40deg", "60deg"};
    const std::vector<std::string> labels = {"dx1", "dx0.7", "dx0.5"};
    const std::vector<double> h = {1.0, 0.7, 0.5};
    // every level ran in its own folder, at its own spacing
    std::map<std::string, std::vector<Json>> sums;
    for (const auto& c : cases)
        for (std::size_t j = 0; j < 3; ++j) {
            const fs::path f = out / "cases" / (c + "_" + labels[j]) / "summary.json";
            REQUIRE_MESSAGE(fs::exists(f), f);
            sums[c].push_back(parse_json_text(test::read_file(f), f.string()));
            CHECK(*sums[c].back().get("status")->string() == "ok");
        }
    // more particles at each finer level, about (h_1 / h_2)^2 times
    for (const auto& c : cases)
        for (std::size_t j = 1; j < 3; ++j) {
            const double ratio =
                sums[c][j].number_at("particles.soil") / sums[c][j - 1].number_at("particles.soil");
            CHECK(ratio == doctest::Approx(std::pow(h[j - 1] / h[j], 2)).epsilon(0.25));
        }
    // study.csv: one row per case, the finest level's values, and the estimates
    const Table t = read_csv(out / "study.csv");
    REQUIRE(t.size() == 2);
    const Table cv = read_csv(out / "convergence.csv");
    const std::vector<std::pair<std::string, std::string>> metrics = {
        {"max_displacement_m", "metrics.max_displacement_m"},
        {"influence_range_m", "metrics.influence_range_m"},
        {"sliding_volume_m3_0.1", "metrics.sliding_volume_m3.0.1"},
        {"sliding_volume_m3_0.4", "metrics.sliding_volume_m3.0.4"}};
    int checked = 0;
    for (std::size_t k = 0; k < cases.size(); ++k) {
        const auto& c = cases[k];
        CHECK(t[k].at("case") == c);
        CHECK(num(t[k], "convergence_h") == 0.5);
        CHECK(num(t[k], "particles") == sums[c][2].number_at("particles.total"));
        for (const auto& [m, key] : metrics) {
            CAPTURE(c);
            CAPTURE(m);
            std::vector<double> f;
            for (const auto& sj : sums[c]) {
                const Json* v = sj.at("metrics.sliding_volume_m3");
                if (key.rfind("metrics.sliding_volume_m3.", 0) == 0) {
                    REQUIRE(v);
                    f.push_back(v->get(key.substr(26))->number());
                } else
                    f.push_back(sj.number_at(key));
            }
            const ConvergenceEstimate e = estimate_convergence(h, f);
            CHECK(num(t[k], m) == doctest::Approx(f[2]).epsilon(1e-5));  // the headline
            CHECK(t[k].at(m + "_convergence") == e.status);
            if (std::isfinite(e.error))
                CHECK(num(t[k], m + "_err") == doctest::Approx(e.error).epsilon(1e-5));
            if (std::isfinite(e.order))
                CHECK(num(t[k], m + "_order") == doctest::Approx(e.order).epsilon(1e-5));
            if (std::isfinite(e.extrapolated))
                CHECK(num(t[k], m + "_extrapolated") ==
                      doctest::Approx(e.extrapolated).epsilon(1e-5));
            // convergence.csv: the three levels' values
            const auto row = std::find_if(cv.begin(), cv.end(), [&](const auto& x) {
                return x.at("case") == c && x.at("metric") == m;
            });
            REQUIRE(row != cv.end());
            for (std::size_t j = 0; j < 3; ++j)
                CHECK(num(*row, labels[j]) == doctest::Approx(f[j]).epsilon(1e-5));
            CHECK(row->at("status") == e.status);
            ++checked;
        }
    }
    CHECK(checked == 8);
    const Table cost = read_csv(out / "convergence_cost.csv");
    REQUIRE(cost.size() == 6);
    for (const auto& row : cost) {
        const std::string c = row.at("case");
        const auto j = static_cast<std::size_t>(
            std::find(labels.begin(), labels.end(), row.at("level")) - labels.begin());
        REQUIRE(j < 3);
        CHECK(num(row, "wall_s") == doctest::Approx(sums[c][j].number_at("wall_s")).epsilon(1e-5));
        CHECK(num(row, "steps") == sums[c][j].number_at("steps"));
    }
    std::ifstream md(out / "report.md");
    const std::string report((std::istreambuf_iterator<char>(md)), {});
    CHECK(report.find("## Grid convergence (`discretisation.spacing` = 1, 0.7, 0.5)") !=
          std::string::npos);
    CHECK(report.find("| dx0.5 | 0.5 | 2 of 2 |") != std::string::npos);
    for (const char* png :
         {"convergence.png", "sliding_volume_vs_angle_deg.png", "influence_range_vs_angle_deg.png"})
        CHECK(fs::file_size(out / png) > 1000);
    // --no-run rewrites the same tables from the finished runs, running nothing
    const std::string before = test::read_file(out / "convergence.csv");
    fs::remove(out / "convergence.csv");
    const Result again = sweep_cli(study.string() + " --no-run --out " + out.string());
    INFO(again.output);
    CHECK(again.code == 0);
    CHECK(again.output.find("0 to run, 6 finished before") != std::string::npos);
    CHECK(test::read_file(out / "convergence.csv") == before);
}

TEST_CASE("sweep [convergence]: bad tables exit 2 naming the key path, nothing written") {
    const fs::path dir = test::temp_dir("sweep-convergence-bad");
    const std::string head = "[study]\nbase = \"" +
                             (test::source_dir() / "tests/data/tiny.toml").string() +
                             "\"\n[[axes]]\nname = \"a\"\nkey = \"stages[0].damping\"\n"
                             "values = [0.0]\n";
    struct Bad {
        std::string text, expect;
    };
    const std::vector<Bad> bad = {
        {"[convergence]\nkey = \"discretisation.spacing\"\nvalues = [0.4, 0.2]\n",
         "convergence.values: 2 value(s): the observed order needs at least 3 levels"},
        {"[convergence]\nkey = \"discretisation.spacing\"\nvalues = [0.4, -0.2, 0.1]\n",
         "convergence.values[1]: -0.20000000000000001: must be a positive, finite number"},
        {"[convergence]\nkey = \"discretisation.spacing\"\nvalues = [0.1, 0.2, 0.4]\n",
         "convergence.values[1]: 0.20000000000000001: the values run from coarse to fine"},
        {"[convergence]\nkey = \"discretisation.spacing\"\nvalues = [0.4, \"0.2\", 0.1]\n",
         "convergence.values[1]: expected a number"},
        {"[convergence]\nkey = \"discretisation.spacing\"\nvals = [0.4, 0.2, 0.1]\n",
         "convergence.vals: unknown key (did you mean 'values'?)"},
        {"[convergence]\nvalues = [0.4, 0.2, 0.1]\n", "convergence.key: required"},
        {"[convergence]\nkey = \"stages[0].damping\"\nvalues = [0.4, 0.2, 0.1]\n",
         "convergence.key: \"stages[0].damping\" is also set by an axis"},
        {"[convergence]\nkey = \"discretisation.spacing\"\nvalues = [0.4, 0.2, 0.1]\n"
         "safety_factor = 0.5\n",
         "convergence.safety_factor: 0.5: must be >= 1"},
        {"[convergence]\nkey = \"discretisation.spacng\"\nvalues = [0.4, 0.2, 0.1]\n", "spacng"},
    };
    int i = 0;
    for (const auto& b : bad) {
        const fs::path f = write(dir / ("bad" + std::to_string(i++) + ".toml"), head + b.text);
        const fs::path out = dir / ("out" + std::to_string(i));
        const Result r = sweep_cli(f.string() + " --out " + out.string());
        INFO(b.text);
        INFO(r.output);
        CHECK(r.code == 2);
        CHECK(r.output.find(b.expect) != std::string::npos);
        CHECK_FALSE(fs::exists(out));
    }
    // --set of the refined key would make the levels identical
    const fs::path f =
        write(dir / "set.toml", head +
                                    "[convergence]\nkey = \"discretisation.spacing\"\n"
                                    "values = [0.4, 0.2, 0.1]\n");
    const Result r = sweep_cli(f.string() + " --set discretisation.spacing=0.3 --out " +
                               (dir / "out_set").string());
    INFO(r.output);
    CHECK(r.code == 2);
    CHECK(r.output.find("is also given with --set") != std::string::npos);
}

TEST_CASE(
    "configs/studies/slope_angles_convergence.toml: 8 cases x 3 spacings, every level parses") {
    const fs::path file = test::source_dir() / "configs/studies/slope_angles_convergence.toml";
    const Study s = load_study(file, true, {});
    REQUIRE(s.convergence);
    CHECK(s.convergence->key == "discretisation.spacing");
    REQUIRE(s.convergence->values == std::vector<double>{0.4, 0.2, 0.1});
    REQUIRE(s.cases.size() == 24);
    for (std::size_t i = 0; i < s.cases.size(); ++i) {
        const StudyCase& c = s.cases[i];
        CAPTURE(c.name);
        CHECK(c.level == static_cast<int>(i % 3));
        CHECK(c.name == c.base_name + "_" + s.convergence->labels[i % 3]);
        // the level's spacing comes after [quick]'s 0.4, so it is the one the run uses
        std::string last;
        for (const auto& o : c.overrides)
            if (o.key == "discretisation.spacing") last = o.value;
        CHECK(std::stod(last) == s.convergence->values[i % 3]);
    }
    // --no-run: every case parsed (with the registry), nothing run, one row per case
    const fs::path out = test::temp_dir("sweep-conv-shipped") / "out";
    const Result r = sweep_cli(file.string() + " --quick --no-run --out " + out.string());
    INFO(r.output);
    CHECK(r.code == 0);
    CHECK(r.output.find("--no-run: 24 not run") != std::string::npos);
    const Table t = read_csv(out / "study.csv");
    REQUIRE(t.size() == 8);
    for (const auto& row : t) CHECK(row.at("status") == "not_run");
    CHECK(t[0].count("max_displacement_m_err") == 1);
    CHECK(t[0].count("sliding_volume_m3_0.1_err") == 0);  // no run: no thresholds known yet
}

// Issue 20 item 5: SIGTERM (what timeout and batch schedulers send) orphaned the running cases
// and Ctrl-C exited silently; a rerun started interrupted cases from zero. The sweep forwards
// the signal, waits for the cases' checkpoints, writes study.csv and exits 143 with a message;
// the rerun resumes the interrupted cases from their checkpoints.
TEST_CASE("sweep: SIGTERM stops the running cases with checkpoints, the rerun resumes them") {
    const fs::path dir = test::temp_dir("sweep-signal");
    const fs::path study =
        write(dir / "s.toml",
              "[study]\nbase = \"" + (test::source_dir() / "tests/data/tiny.toml").string() +
                  "\"\n[study.set]\n\"stages[0].duration\" = 20.0\n"
                  "\"output.checkpoint_wall_s\" = 0.2\n\"output.snapshot_interval\" = 5.0\n"
                  "[[axes]]\nname = \"e\"\nkey = \"materials.soil.young_modulus\"\n"
                  "values = [1.0e7, 2.0e7, 3.0e7]\nlabels = [\"a\", \"b\", \"c\"]\n");
    const fs::path out = dir / "out", log = dir / "sweep.log";
    const pid_t pid = fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
        const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        dup2(fd, STDOUT_FILENO);
        dup2(fd, STDERR_FILENO);
        execl(SEISPH_EXE, "seisph", "sweep", study.c_str(), "--jobs", "2", "--threads", "1",
              "--out", out.c_str(), static_cast<char*>(nullptr));
        _exit(127);
    }
    // Both running cases have written a checkpoint: stop the sweep as a scheduler would.
    for (int k = 0; k < 1200; ++k) {
        if (fs::exists(out / "cases/a/checkpoint.bin") &&
            fs::exists(out / "cases/b/checkpoint.bin"))
            break;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    REQUIRE(fs::exists(out / "cases/a/checkpoint.bin"));
    REQUIRE(fs::exists(out / "cases/b/checkpoint.bin"));
    kill(pid, SIGTERM);
    int status = 0;
    REQUIRE(waitpid(pid, &status, 0) == pid);
    const std::string text = test::read_file(log);
    INFO(text);
    REQUIRE(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 143);
    CHECK(text.find("seisph sweep: SIGTERM: stopping 2 running case(s)") != std::string::npos);
    CHECK(text.find("interrupted by SIGTERM: 2 case(s) stopped with a checkpoint, 1 not started") !=
          std::string::npos);
    const Table t = read_csv(out / "study.csv");
    REQUIRE(t.size() == 3);
    CHECK(t[0].at("status") == "interrupted");
    CHECK(t[0].at("exit_code") == "143");
    CHECK(t[1].at("status") == "interrupted");
    CHECK(t[2].at("status") == "not_run");
    // No case runs on unsupervised: each one's lock on its directory is free.
    for (const char* c : {"a", "b"}) {
        const int fd = open((out / "cases" / c / ".seisph.lock").c_str(), O_RDWR);
        REQUIRE(fd >= 0);
        CHECK(flock(fd, LOCK_EX | LOCK_NB) == 0);
        close(fd);
        CHECK(test::read_file(out / "cases" / (std::string(c) + ".log"))
                  .find("interrupted: SIGTERM at t = ") != std::string::npos);
    }
    // The rerun resumes a and b from their checkpoints (their logs go on) and runs c.
    const Result again = sweep_cli(study.string() + " --jobs 2 --threads 1 --out " + out.string());
    INFO(again.output);
    CHECK(again.code == 0);
    CHECK(again.output.find("(3 to run, 0 finished before, 2 resumed from their checkpoints)") !=
          std::string::npos);
    CHECK(again.output.find("a: resuming from its checkpoint at t = ") != std::string::npos);
    const Table t2 = read_csv(out / "study.csv");
    REQUIRE(t2.size() == 3);
    for (const auto& row : t2) CHECK(row.at("status") == "ok");
    const std::string alog = test::read_file(out / "cases/a.log");
    const auto stop = alog.find("interrupted: SIGTERM at t = ");
    CHECK(stop != std::string::npos);
    CHECK(alog.find(" done: ", stop) != std::string::npos);
}
