// The record readers (PEER .AT2 in both header styles, K-NET, CSV) and their error messages,
// the baseline-correction steps alone, the real Loma Prieta record, `record` through the
// loader, and the full correction of a synthetic record with an offset and long-period noise.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>

#include "../../../tests/test_util.hpp"
#include "seisph/errors.hpp"
#include "seisph/motion.hpp"
#include "seisph/registry.hpp"

using namespace seisph;
namespace m = seisph::motion;

namespace {
const double g = m::kStandardGravity;

std::filesystem::path write(const std::filesystem::path& dir, const std::string& name,
                            const std::string& text) {
    const auto p = dir / name;
    std::ofstream(p) << text;
    return p;
}

std::string error_of(auto&& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

ParamValues defaults(Registry& r, const std::string& name) {
    r.load(name);
    ParamValues p;
    for (const auto& s : r.describe(name).params)
        if (s.fallback) p.set(s.name, *s.fallback);
    return p;
}

const char* kAt2Data =
    "   .1000000E+00  -.2000000E+00   .3000000E-01   .0000000E+00   .5000000E+00\n"
    "  -.1000000E+00   .2500000E+00\n";

std::string at2(const std::string& npts_line, const std::string& data = kAt2Data) {
    return "PEER NGA STRONG MOTION DATABASE RECORD\nTest, 1/1/2000, Nowhere, 0\n"
           "ACCELERATION TIME SERIES IN UNITS OF G\n" +
           npts_line + "\n" + data;
}

std::string knet(const std::string& scale, const std::string& data) {
    const char* rows[17][2] = {{"Origin Time", "2011/03/11 14:46:00"},
                               {"Lat.", "38.103"},
                               {"Long.", "142.860"},
                               {"Depth. (km)", "24"},
                               {"Mag.", "9.0"},
                               {"Station Code", "MYG004"},
                               {"Station Lat.", "38.7287"},
                               {"Station Long.", "141.0218"},
                               {"Station Height(m)", "230"},
                               {"Record Time", "2011/03/11 14:46:35"},
                               {"Sampling Freq(Hz)", "100Hz"},
                               {"Duration Time(s)", "300"},
                               {"Dir.", "N-S"},
                               {"Scale Factor", scale.c_str()},
                               {"Max. Acc. (gal)", "2699.995"},
                               {"Last Correction", "2011/03/11 14:46:20"},
                               {"Memo.", ""}};
    std::string s;
    for (auto& r : rows)
        s += (std::string(r[0]) + std::string(18, ' ')).substr(0, 18) + r[1] + "\n";
    return s + data;
}
}  // namespace

TEST_CASE("PEER .AT2: legacy and NGA-West2 headers give the same series, in m/s^2") {
    const auto dir = test::temp_dir("at2");
    const auto legacy = write(dir, "legacy.AT2", at2("NPTS=      7, DT=   .0100 SEC,"));
    const auto west2 = write(dir, "west2.AT2", at2("     7    0.0100    NPTS, DT"));
    for (const auto& f : {legacy, west2}) {
        CHECK(m::detect_format(f) == m::Format::peer_at2);
        const m::Series s = m::read_record(f, m::Format::automatic, m::Units::g);
        REQUIRE(s.size() == 7);
        CHECK(s.dt == doctest::Approx(0.01));
        CHECK(s.x[1] == doctest::Approx(-0.2 * g));
        CHECK(s.x[4] == doctest::Approx(0.5 * g));
        CHECK(s.x[6] == doctest::Approx(0.25 * g));
    }
}

TEST_CASE("PEER .AT2: errors name the file, the line and what is wrong") {
    const auto dir = test::temp_dir("at2-bad");
    const auto mismatch = write(dir, "n.AT2", at2("NPTS=      8, DT=   .0100 SEC,"));
    std::string e = error_of([&] { m::read_peer_at2(mismatch); });
    CHECK(e.find(mismatch.string()) != std::string::npos);
    CHECK(e.find("line 6: NPTS mismatch: line 4 declares 8 points, the file holds 7") !=
          std::string::npos);
    const auto text = write(
        dir, "t.AT2", at2("NPTS=      7, DT=   .0100 SEC,", "  .1E+00  .2E+00\n  .3E+00 abc\n"));
    CHECK(error_of([&] { m::read_peer_at2(text); }).find("line 6: non-numeric value 'abc'") !=
          std::string::npos);
    const auto header = write(dir, "h.AT2", at2("NPTS=      7, DT=  -.0100 SEC,"));
    CHECK(error_of([&] { m::read_peer_at2(header); }).find("line 4: DT must be positive") !=
          std::string::npos);
    const auto empty = write(dir, "e.AT2", "");
    CHECK(error_of([&] { m::read_peer_at2(empty); }) == empty.string() + ": empty file (no data)");
    CHECK(error_of([&] { m::read_peer_at2(dir / "missing.AT2"); }).find("cannot open") !=
          std::string::npos);
}

TEST_CASE("PEER .AT2: the older header variants real files use are read, in m/s^2") {
    const auto dir = test::temp_dir("at2-variants");
    const std::string title =
        "PEER STRONG MOTION DATABASE RECORD. PROCESSING BY PACIFIC ENGINEERING.\n";
    const std::string event = "IMPERIAL VALLEY 10/15/79 2316, EL CENTRO ARRAY #6, 230\n";
    struct Variant {
        const char* name;
        std::string header;
        double unit;  // m/s^2 per value
    };
    const std::vector<Variant> variants = {
        // The classic teaching copies: units without the quantity, legacy NPTS line.
        {"units_are_g", title + event + "The units are (g)\nNPTS=      7, DT=   .0100 SEC\n", g},
        // PEER's pre-NGA-West2 files: TIME HISTORY, numbers before their keys.
        {"time_history",
         title + event + "ACCELERATION TIME HISTORY IN UNITS OF G\n  7    0.01000    NPTS, DT\n",
         g},
        // An extra header line before the NPTS line (line 5), and keys with spaces and lower case.
        {"extra_line",
         title + event +
             "ACCELERATION TIME SERIES IN UNITS OF G\nCOMPONENT: 230 DEG\n"
             "npts = 7 , dt = 0.01 sec\n",
         g},
        // DT before NPTS, cm/s^2 in gal.
        {"dt_first", title + event + "ACCELERATION IN GAL\nDT= .0100 SEC, NPTS= 7\n", 0.01},
        {"cm_s2", title + event + "Acceleration (cm/s2)\n 7  0.01  NPTS, DT\n", 0.01},
        // Numbers before their keys, DT's key first.
        {"m_s2_dt_npts", title + event + "UNITS: M/S/S\n0.01 7 DT, NPTS\n", 1.0},
    };
    for (const auto& v : variants) {
        INFO(v.name);
        const auto f = write(dir, std::string(v.name) + ".AT2", v.header + kAt2Data);
        CHECK(m::detect_format(f) == m::Format::peer_at2);
        m::Series s;
        CHECK_NOTHROW(s = m::read_record(f, m::Format::automatic, m::Units::g));
        REQUIRE(s.size() == 7);
        CHECK(s.dt == doctest::Approx(0.01));
        CHECK(s.x[1] == doctest::Approx(-0.2 * v.unit));
        CHECK(s.x[6] == doctest::Approx(0.25 * v.unit));
    }
    // The fuzz target's seeds stay records (the regression seed stays refused).
    for (const auto& seed : std::filesystem::directory_iterator(
             test::source_dir() / "tests/fuzz/corpus/fuzz_read_at2")) {
        INFO(seed.path().string());
        if (seed.path().filename().string().rfind("regression-", 0) == 0)
            CHECK(!error_of([&] { m::read_peer_at2(seed.path()); }).empty());
        else
            CHECK(m::read_peer_at2(seed.path()).size() > 0);
    }
    // The NPTS mismatch names the line the header really declared it on.
    const auto extra = write(dir, "extra_mismatch.AT2",
                             title + event + "ACCELERATION TIME SERIES IN UNITS OF G\nCOMPONENT\n" +
                                 "NPTS= 8, DT= .01 SEC\n" + kAt2Data);
    CHECK(error_of([&] {
              m::read_peer_at2(extra);
          }).find("line 7: NPTS mismatch: line 5 declares 8 points, the file holds 7") !=
          std::string::npos);
}

TEST_CASE("PEER .AT2: files that are not acceleration records are still refused") {
    const auto dir = test::temp_dir("at2-refused");
    const std::string head = "PEER NGA STRONG MOTION DATABASE RECORD\nTest, 1/1/2000, Nowhere, 0\n";
    struct Bad {
        const char* name;
        std::string text, fragment;
    };
    const std::vector<Bad> bad = {
        {"velocity.VT2", head + "VELOCITY TIME SERIES IN UNITS OF CM/S\nNPTS= 7, DT= .01 SEC\n",
         "line 3: not an acceleration record: 'VELOCITY TIME SERIES IN UNITS OF CM/S'"},
        {"displacement.DT2", head + "DISPLACEMENT TIME SERIES IN UNITS OF CM\n 7 0.01 NPTS, DT\n",
         "line 3: not an acceleration record: 'DISPLACEMENT TIME SERIES IN UNITS OF CM'"},
        {"velocity_units.AT2", head + "The units are (cm/s)\nNPTS= 7, DT= .01 SEC\n",
         "line 3: not an acceleration record: 'The units are (cm/s)' gives units of velocity"},
        {"no_quantity.AT2", head + "Component 230\nNPTS= 7, DT= .01 SEC\n",
         "line 4: not an acceleration record: no header line before NPTS/DT names the quantity"},
        {"unknown_unit.AT2",
         head + "ACCELERATION TIME SERIES IN UNITS OF FURLONGS\nNPTS= 7, DT= .01\n",
         "line 3: unknown unit in 'ACCELERATION TIME SERIES IN UNITS OF FURLONGS'"},
        {"text.AT2",
         "Dear user,\nthis is a letter,\nnot a record.\nIt has lines.\nMany.\nSix.\nSeven\n",
         "line 6: not a PEER .AT2 record: none of the first 6 lines holds NPTS and DT"},
        {"npts_without_dt.AT2", head + "ACCELERATION IN G\nNPTS= 7, DT\n",
         "line 4: NPTS= without DT="},
    };
    for (const auto& b : bad) {
        INFO(b.name);
        const auto f = write(dir, b.name, b.text + kAt2Data);
        const std::string e = error_of([&] { m::read_peer_at2(f); });
        INFO(e);
        CHECK(e.find(f.string()) != std::string::npos);
        CHECK(e.find(b.fragment) != std::string::npos);
    }
}

// A directory read as a record said "empty file", /dev/zero was read until memory ran out.
TEST_CASE("a record that is a directory, a device or far too large is refused before reading") {
    const auto dir = test::temp_dir("rec-nonregular");
    std::filesystem::create_directory(dir / "quake.AT2");
    CHECK(error_of([&] { m::read_record(dir / "quake.AT2", m::Format::automatic, m::Units::g); }) ==
          (dir / "quake.AT2").string() + ": is a directory, not a ground-motion record");
    CHECK(error_of([&] { m::read_peer_at2("/dev/zero"); }).find("/dev/zero: not a regular file") !=
          std::string::npos);
    const auto big = dir / "big.csv";
    std::ofstream(big) << "0,0\n";
    std::filesystem::resize_file(big, std::uintmax_t(600) << 20);  // sparse: no disk used
    const std::string e = error_of([&] { m::read_csv(big, m::Units::g); });
    CHECK(e.find("600 MiB, more than a ground-motion record holds (at most 512 MiB") !=
          std::string::npos);
    std::filesystem::remove(big);
}

TEST_CASE("K-NET ASCII: scale factor to gal, mean removed, 8 counts a line") {
    const auto dir = test::temp_dir("knet");
    const auto f = write(dir, "MYG0041103111446.NS",
                         knet("3920(gal)/6182761",
                              "  1000  2000  3000  4000  5000  6000  7000  8000\n"
                              " -1000 -2000 -3000 -4000 -5000 -6000 -7000 -8000\n"));
    CHECK(m::detect_format(f) == m::Format::knet);
    const m::Series s = m::read_record(f, m::Format::automatic, m::Units::g);
    REQUIRE(s.size() == 16);
    CHECK(s.dt == doctest::Approx(0.01));
    const double per_count = 0.01 * 3920.0 / 6182761.0;  // m/s^2 per count
    double mean = 0;
    for (double v : s.x) mean += v / 16;
    CHECK(mean == doctest::Approx(0.0).epsilon(1e-12));
    CHECK(s.x[7] - s.x[0] == doctest::Approx(7000 * per_count));
    CHECK(s.x[8] == doctest::Approx(-1000 * per_count));  // the counts' mean is zero here

    const auto bad = write(dir, "bad.NS", knet("3920/6182761", "1 2 3\n"));
    CHECK(error_of([&] { m::read_knet(bad); }).find("line 14: scale factor '3920/6182761'") !=
          std::string::npos);
    const auto frac = write(dir, "frac.NS", knet("3920(gal)/6182761", "1 2 3\n4 5.5\n"));
    CHECK(error_of([&] { m::read_knet(frac); }).find("line 19: count '5.5' is not an integer") !=
          std::string::npos);
}

TEST_CASE("CSV: each unit, separators, header and the uniform-step check") {
    const auto dir = test::temp_dir("csv");
    const auto f =
        write(dir, "a.csv", "# a test record\ntime_s,acc\n0.00,0.1\n0.01,0.2\n0.02,-0.1\n");
    CHECK(m::detect_format(f) == m::Format::csv);
    for (auto [u, k] : {std::pair{m::Units::g, g}, {m::Units::m_s2, 1.0}, {m::Units::gal, 0.01}}) {
        const m::Series s = m::read_csv(f, u);
        REQUIRE(s.size() == 3);
        CHECK(s.dt == doctest::Approx(0.01));
        CHECK(s.x[1] == doctest::Approx(0.2 * k));
    }
    CHECK(m::read_csv(write(dir, "b.txt", "0 1\n0.5 2\n1.0 3\n"), m::Units::m_s2).x[2] ==
          doctest::Approx(3.0));
    CHECK(m::read_csv(write(dir, "c.csv", "0;1\n0.5;2\n"), m::Units::m_s2).dt ==
          doctest::Approx(0.5));

    const auto gap = write(dir, "gap.csv", "t,a\n0,0\n0.01,1\n0.02,2\n0.04,3\n0.05,4\n");
    CHECK(error_of([&] { m::read_csv(gap, m::Units::g); }).find("line 5: non-uniform dt") !=
          std::string::npos);
    const auto word = write(dir, "word.csv", "0,0\n0.01,x\n");
    CHECK(error_of([&] {
              m::read_csv(word, m::Units::g);
          }).find("line 2: non-numeric acceleration 'x'") != std::string::npos);
    const auto three = write(dir, "three.csv", "0,0,1\n");
    CHECK(error_of([&] { m::read_csv(three, m::Units::g); }).find("line 1: expected 2 columns") !=
          std::string::npos);
    CHECK(error_of([&] {
              m::read_csv(write(dir, "e.csv", "# nothing\n"), m::Units::g);
          }).find("empty file") != std::string::npos);
}

// "processing: integration, taper, zero-phase high-pass, polynomial detrend" (motion:: alone)
// moved to tests/unit/test_motion.cpp.

TEST_CASE(
    "the Loma Prieta record (RSN753, Corralitos 000): PGA, and at rest after the full correction") {
    const auto file = test::source_dir() / "../shared/reference/motions/RSN753_LOMAP_CLS000.AT2";
    if (!std::filesystem::exists(file)) {
        MESSAGE("skipped: " << file.string() << " is absent (test data outside a user's clone)");
        return;
    }
    const m::Series raw = m::read_record(file, m::Format::automatic, m::Units::g);
    CHECK(raw.size() == 7995);
    CHECK(raw.dt == doctest::Approx(0.005));
    const double pga = m::peak_abs(raw.x);
    CHECK(pga / g == doctest::Approx(0.645).epsilon(0.01));
    const m::Kinematics plain = m::integrate(raw);

    m::Series s = raw;
    m::correct(s.x, s.dt, {m::Baseline::full, 0.0, 0.05, 4});
    const m::Kinematics k = m::integrate(s);
    const double pgv = m::peak_abs(k.v), pgd = m::peak_abs(k.u);
    MESSAGE("PGA " << m::peak_abs(s.x) / g << " g, PGV " << pgv << " m/s, PGD " << pgd
                   << " m, v_end " << k.v.back() << " m/s, u_end " << k.u.back() << " m");
    CHECK(std::abs(k.v.back()) < 0.01 * pgv);
    CHECK(std::abs(k.u.back()) < 0.01 * pgd);
    // VERIFICATION C.13 acceptance, read as DR = |u_end| / PGD and AR = PGA corrected / PGA raw.
    CHECK(std::abs(k.u.back()) / pgd < 0.05);
    CHECK(std::abs(m::peak_abs(s.x) / pga - 1) < 0.05);
    // Bounded: the correction changes this processed record's PGV and PGD only a little.
    CHECK(pgv == doctest::Approx(m::peak_abs(plain.v)).epsilon(0.02));
    CHECK(pgd == doctest::Approx(m::peak_abs(plain.u)).epsilon(0.10));

    Registry r;
    test::use_build_plugins(r);
    ParamValues p = defaults(r, "record");
    p.set("file", file.string());
    p.set("start_time", 2.0);
    p.set("scale_to_pga", 2.5);
    auto motion = r.make_ground_motion("record", p);
    CHECK(motion->at(1.9).acc[0] == 0.0);
    double peak = 0;
    for (double t = 2; t < 45; t += 0.005) peak = std::max(peak, std::abs(motion->at(t).acc[0]));
    CHECK(peak == doctest::Approx(2.5).epsilon(1e-3));
    const BaseMotion end = motion->at(50);
    CHECK(end.vel[0] == 0.0);
    CHECK(std::abs(end.disp[0]) < 1e-6);
    CHECK(end.acc[1] == 0.0);
}

TEST_CASE(
    "record through the loader: a csv drives the vertical axis, and bad parameters are refused") {
    Registry r;
    test::use_build_plugins(r);
    const auto dir = test::temp_dir("record");
    const auto f = write(dir, "step.csv", "0,0\n0.1,100\n0.2,100\n0.3,0\n");
    ParamValues p = defaults(r, "record");
    p.set("file", f.string());
    p.set("units", std::string("gal"));
    p.set("component", std::string("vertical"));
    p.set("baseline", std::string("none"));
    auto motion = r.make_ground_motion("record", p);
    const BaseMotion b = motion->at(0.15);
    CHECK(b.acc[0] == 0.0);
    CHECK(b.acc[kDim - 1] == doctest::Approx(1.0));
    CHECK(motion->at(0.4).vel[kDim - 1] == 0.0);
    CHECK(motion->at(0.4).disp[kDim - 1] ==
          doctest::Approx(0.1 * 0.1 * (1 + 2 + 2)));  // u after 1, 1 kicks

    p.set("file", (dir / "nope.csv").string());
    CHECK(error_of([&] { r.make_ground_motion("record", p); }).find("nope.csv\": no such record") !=
          std::string::npos);
    p.set("file", f.string());
    p.set("baseline", std::string("highpass"));
    p.set("highpass_hz", 20.0);  // above the 5 Hz Nyquist of dt = 0.1 s
    CHECK(error_of([&] { r.make_ground_motion("record", p); }).find("below the Nyquist") !=
          std::string::npos);
    const auto& spec = r.describe("record").params;
    const auto fmt =
        std::find_if(spec.begin(), spec.end(), [](auto& s) { return s.name == "format"; });
    CHECK(!check_param(*fmt, std::string("sac")).empty());
}

namespace {
// A synthetic record as the baseline-correction issue describes it, 20 s at dt = 0.01 s:
// a band-limited "earthquake" (four sines between 1.3 and 4.7 Hz under a sin^2 envelope from
// 1 s to 17 s, peak 2 m/s^2; quiet before and after, so the true motion ends at rest) plus
// what an instrument adds: a constant offset of 2 % of the peak, a 0.02 Hz sine of 5 % (a
// period of 50 s, less than half a cycle in the record: a trend, not an oscillation) and a
// slow random walk. Each of these integrates to a base velocity that grows through the record
// and a displacement that drifts away (metres, against the earthquake's centimetres).
struct Synthetic {
    static constexpr double dt = 0.01, pga = 2.0;
    static constexpr std::size_t n = 2000;
    std::vector<double> clean, noisy;
};

Synthetic synthetic_record() {
    Synthetic r;
    const double dt = Synthetic::dt, pga = Synthetic::pga;
    const std::size_t n = Synthetic::n;
    r.clean.assign(n, 0.0);
    const double f[4] = {1.3, 2.1, 3.4, 4.7}, c[4] = {1.0, 0.8, 0.6, 0.4},
                 ph[4] = {0.3, 1.7, 2.9, 4.4};
    for (std::size_t k = 0; k < n; ++k) {
        const double t = double(k) * dt;
        const double e = t > 1 && t < 17 ? std::pow(std::sin(M_PI * (t - 1) / 16), 2) : 0.0;
        for (int i = 0; i < 4; ++i) r.clean[k] += e * c[i] * std::sin(2 * M_PI * f[i] * t + ph[i]);
    }
    m::scale_to_peak(r.clean, pga);
    // The walk's steps come from the raw mt19937 stream (its output is fixed by the standard,
    // the distributions' are not), uniform in +-0.001 pga; low-passed at 0.02 Hz so that it is
    // slow, as a drifting instrument baseline is. Unfiltered, its 1/f^2 spectrum reaches into
    // 0.1 - 1 Hz, where it is indistinguishable from ground motion and no baseline correction
    // could (or should) remove it. Here it ends at 0.032 pga.
    std::mt19937 rng(20240601u);
    std::vector<double> walk(n);
    double w = 0;
    for (std::size_t k = 0; k < n; ++k)
        walk[k] = w += 0.002 * pga * (double(rng()) / 4294967296.0 - 0.5);
    m::lowpass_zero_phase(walk, dt, 0.02, 4);
    r.noisy.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        const double t = double(k) * dt;
        r.noisy[k] = r.clean[k] + 0.02 * pga + 0.05 * pga * std::sin(2 * M_PI * 0.02 * t) + walk[k];
    }
    return r;
}

std::filesystem::path write_csv_record(const std::filesystem::path& dir,
                                       const std::vector<double>& acc, double dt) {
    std::string text = "time_s,acc_m_s2\n";
    char line[64];
    for (std::size_t k = 0; k < acc.size(); ++k) {
        std::snprintf(line, sizeof line, "%.2f,%.10g\n", double(k) * dt, acc[k]);
        text += line;
    }
    return write(dir, "synthetic.csv", text);
}

// Base velocity and displacement of `record` loaded through the Registry from `file`, on the
// record's own grid t_k = k dt, k = 0..n, as the engine's base sees them.
struct Sampled {
    std::vector<double> t, v, u;
    double pgv() const { return m::peak_abs(v); }
    double pgd() const { return m::peak_abs(u); }
};
Sampled through_loader(const std::filesystem::path& file, const std::string& baseline,
                       std::size_t n, double dt) {
    Registry r;
    test::use_build_plugins(r);
    ParamValues p = defaults(r, "record");
    p.set("file", file.string());
    p.set("units", std::string("m/s2"));
    p.set("baseline", baseline);
    auto motion = r.make_ground_motion("record", p);
    Sampled s;
    for (std::size_t k = 0; k <= n; ++k) {
        // At and after the record's end the base is reported at rest (v = 0) whatever the
        // record left it with, which would make an end-velocity check vacuous: take the last
        // point a hair before the end instead, where the interpolation gives v_n itself.
        const double t = k < n ? double(k) * dt : double(n) * dt * (1 - 1e-12);
        const BaseMotion b = motion->at(t);
        s.t.push_back(t);
        s.v.push_back(b.vel[0]);
        s.u.push_back(b.disp[0]);
    }
    return s;
}

// Least-squares slope of u(t) over the last 20 % of the samples.
double tail_slope(const Sampled& s) {
    const std::size_t first = s.t.size() - s.t.size() / 5;
    const double m = double(s.t.size() - first);
    double mt = 0, mu = 0;
    for (std::size_t k = first; k < s.t.size(); ++k) mt += s.t[k] / m, mu += s.u[k] / m;
    double stt = 0, stu = 0;
    for (std::size_t k = first; k < s.t.size(); ++k)
        stt += (s.t[k] - mt) * (s.t[k] - mt), stu += (s.t[k] - mt) * (s.u[k] - mu);
    return stu / stt;
}
}  // namespace

TEST_CASE(
    "baseline correction of a synthetic record: offset and long-period noise removed, the "
    "base ends at rest") {
    const Synthetic rec = synthetic_record();
    const auto file = write_csv_record(test::temp_dir("baseline"), rec.noisy, rec.dt);
    // The truth, for scale: the clean signal integrated as the engine does.
    const m::Kinematics truth = m::integrate({rec.dt, rec.clean});
    const double pgv_true = m::peak_abs(truth.v), pgd_true = m::peak_abs(truth.u);

    const Sampled s = through_loader(file, "full", rec.n, rec.dt);
    const double pgv = s.pgv(), pgd = s.pgd(), v_end = s.v.back(), u_end = s.u.back();
    MESSAGE("full: PGV " << pgv << " m/s (clean " << pgv_true << "), PGD " << pgd << " m (clean "
                         << pgd_true << "), v_end " << v_end << " m/s = " << std::abs(v_end) / pgv
                         << " PGV, u_end " << u_end << " m = " << std::abs(u_end) / pgd << " PGD");
    CHECK(std::abs(v_end) <= 0.01 * pgv);
    CHECK(std::abs(u_end) <= 0.01 * pgd);
    // The correction removes the noise, not the earthquake: the peaks stay near the clean ones.
    CHECK(std::abs(pgv / pgv_true - 1) < 0.05);
    CHECK(std::abs(pgd / pgd_true - 1) < 0.10);

    // Uncorrected, the same record leaves the base moving at the end: the correction matters.
    const Sampled raw = through_loader(file, "none", rec.n, rec.dt);
    MESSAGE("none: PGV " << raw.pgv() << " m/s, v_end " << raw.v.back()
                         << " m/s = " << std::abs(raw.v.back()) / raw.pgv() << " PGV, PGD "
                         << raw.pgd() << " m, u_end " << raw.u.back() << " m");
    CHECK(std::abs(raw.v.back()) > 0.01 * raw.pgv());
}

// The end checks above pass by construction (the polynomial fit is constrained to
// u_end = v_end = 0), so drift shows only as a ramp into that pinned end: its slope over the
// last 20 % is the test. With high-pass before the only polynomial fit it was 2.8 % of PGD per
// second; motion::correct now fits the polynomial before the filter too.
TEST_CASE("baseline correction of a synthetic record: the corrected displacement does not drift") {
    const Synthetic rec = synthetic_record();
    const auto file = write_csv_record(test::temp_dir("baseline-drift"), rec.noisy, rec.dt);
    const Sampled s = through_loader(file, "full", rec.n, rec.dt);
    const double slope = tail_slope(s);
    MESSAGE("full: least-squares slope of u over 16 .. 20 s "
            << slope << " m/s = " << std::abs(slope) / s.pgd() << " PGD/s");
    CHECK(std::abs(slope) <= 0.01 * s.pgd());
}

TEST_CASE("the input a run applied: the record's own samples, so its PGA is the file's peak") {
    // issue 18, section 5: one input PGA, the peak of the applied base motion itself. Read at
    // the record's samples, the uncorrected Loma Prieta record gives exactly the file's peak
    // (0.645 g, motions/README.md); read at the 0.01 s monitor samples, as summary.json did
    // before, it misses the peak sample.
    const auto file = test::source_dir() / "../shared/reference/motions/RSN753_LOMAP_CLS000.AT2";
    if (!std::filesystem::exists(file)) {
        MESSAGE("skipped: " << file.string() << " is absent (test data outside a user's clone)");
        return;
    }
    const m::Series raw = m::read_record(file, m::Format::automatic, m::Units::g);
    Registry r;
    test::use_build_plugins(r);
    ParamValues p = defaults(r, "record");
    p.set("file", file.string());
    p.set("start_time", 2.0);
    p.set("baseline", std::string("none"));
    auto motion = r.make_ground_motion("record", p);
    const m::AppliedMotion stage{motion.get(), 1.0, 50.0};
    const m::InputMotion in = m::sample_input({&stage, 1});
    CHECK(in.dt == 0.005);
    CHECK(in.t0 == doctest::Approx(2.0));
    CHECK(in.ax.size() >= raw.size());
    const double file_peak = m::peak_abs(raw.x);
    MESSAGE("input PGA " << in.pga_horizontal() / g << " g, the file's peak " << file_peak / g
                         << " g");
    CHECK(in.pga_horizontal() == doctest::Approx(file_peak).epsilon(1e-12));
    CHECK(in.pga_horizontal() / g == doctest::Approx(0.645).epsilon(0.005));
    CHECK(in.pga_vertical() == 0.0);
    double sampled = 0;  // every 0.01 s from a time off the record's grid
    for (double t = 2.0025; t < 45; t += 0.01)
        sampled = std::max(sampled, std::abs(motion->at(t).acc[0]));
    MESSAGE("read at 0.01 s samples off the record's grid: " << sampled / g << " g");
    CHECK(sampled < file_peak);  // measured 0.640971 g: 0.6 % low

    // With the full baseline correction the applied motion is the corrected record: its peak
    // is the corrected series' peak, computed here from the readers and the correction alone.
    p.set("baseline", std::string("full"));
    auto corrected = r.make_ground_motion("record", p);
    const m::AppliedMotion stage2{corrected.get(), 0.0, 50.0};
    m::Series s = raw;
    m::correct(s.x, s.dt, {m::Baseline::full, 0.0, 0.05, 4});
    CHECK(m::sample_input({&stage2, 1}).pga_horizontal() ==
          doctest::Approx(m::peak_abs(s.x)).epsilon(1e-12));

    // A stage window that cuts the record: only the samples inside it.
    const m::AppliedMotion part{motion.get(), 2.0, 4.0};
    const m::InputMotion cut = m::sample_input({&part, 1});
    CHECK(cut.ax.size() == 401);
}

TEST_CASE("the input of an analytic motion: every 0.5 ms over its stage, zero outside it") {
    Registry r;
    test::use_build_plugins(r);
    ParamValues p = defaults(r, "harmonic");
    p.set("amplitude", 2.0);
    p.set("frequency", 5.0);
    p.set("duration", 2.0);
    p.set("ramp", 0.5);
    p.set("start_time", 1.0);
    auto motion = r.make_ground_motion("harmonic", p);
    const m::AppliedMotion stage{motion.get(), 0.5, 3.5};
    const m::InputMotion in = m::sample_input({&stage, 1});
    CHECK(in.dt == m::kAnalyticInputDt);
    CHECK(in.t0 == 0.5);
    CHECK(in.ax.size() == 6001);
    // The plateau's peaks (A = 2) fall on the grid to within (omega dt / 2)^2 / 2 = 3e-5.
    CHECK(in.pga_horizontal() == doctest::Approx(2.0).epsilon(1e-4));
    CHECK(in.ax.front() == 0.0);
}

TEST_CASE("record: a component pair from one csv file, each its own entry by column") {
    // issue 17, section 1: time, horizontal, vertical in one file; two [ground_motions]
    // entries read columns 2 and 3 and drive the two axes.
    Registry r;
    test::use_build_plugins(r);
    const auto dir = test::temp_dir("record_pair");
    const auto f = write(dir, "pair.csv",
                         "time_s,h_m_s2,v_m_s2\n0,0,0\n0.1,1.5,-0.5\n0.2,-2.0,0.25\n0.3,0,0\n");
    ParamValues p = defaults(r, "record");
    p.set("file", f.string());
    p.set("units", std::string("m/s2"));
    p.set("baseline", std::string("none"));
    p.set("column", 2LL);
    auto h = r.make_ground_motion("record", p);
    p.set("column", 3LL);
    p.set("component", std::string("vertical"));
    auto v = r.make_ground_motion("record", p);
    CHECK(h->at(0.1).acc[0] == doctest::Approx(1.5));
    CHECK(h->at(0.2).acc[0] == doctest::Approx(-2.0));
    CHECK(h->at(0.1).acc[kDim - 1] == 0.0);
    CHECK(v->at(0.1).acc[kDim - 1] == doctest::Approx(-0.5));
    CHECK(v->at(0.2).acc[kDim - 1] == doctest::Approx(0.25));
    CHECK(v->at(0.2).acc[0] == 0.0);
    // Without column the file is refused as before; a column past the rows, or column 1 (the
    // time), or a column on a one-component format is bad input.
    p.set("column", 0LL);
    CHECK(error_of([&] { r.make_ground_motion("record", p); }).find("expected 2 columns") !=
          std::string::npos);
    p.set("column", 4LL);
    CHECK(error_of([&] { r.make_ground_motion("record", p); }).find("column = 4") !=
          std::string::npos);
    p.set("column", 1LL);
    CHECK(error_of([&] { r.make_ground_motion("record", p); }).find("column = 1 is the time") !=
          std::string::npos);
    const auto one = write(dir, "one.AT2", at2("NPTS=    7, DT=   .0100 SEC"));
    p.set("file", one.string());
    p.set("column", 2LL);
    CHECK(error_of([&] { r.make_ground_motion("record", p); }).find("only a csv record") !=
          std::string::npos);
}
