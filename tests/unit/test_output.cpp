// output.cpp: the writers' files read back. write_file_atomic, input_motion.csv (exact
// doubles), and a RunWriter on a tiny run: particles/final.csv (columns, exact positions,
// 7-digit stresses), vtk/final.vtu (its base64 blocks decoded here), monitors.csv,
// summary.json, case.pvd, and no .tmp left anywhere.
#include <doctest/doctest.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "../test_util.hpp"
#include "seisph/engine.hpp"
#include "seisph/json.hpp"
#include "seisph/output.hpp"
#include "seisph/post.hpp"
#include "seisph/registry.hpp"

namespace fs = std::filesystem;
using namespace seisph;

namespace {

std::vector<std::string> split(const std::string& line, char sep = ',') {
    std::vector<std::string> out;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, sep)) out.push_back(cell);
    return out;
}
std::vector<std::string> lines_of(const std::string& text) {
    return split(text, '\n');
}
double num(const std::string& s) {
    double v = NAN;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    REQUIRE_MESSAGE(r.ptr == s.data() + s.size(), s);
    return v;
}

// The values of DataArray `name` of a VTU written with header_type UInt32: the block is
// base64 of (u32 byte count, raw data).
template <class T>
std::vector<T> vtu_array(const std::string& vtu, const std::string& name) {
    const auto at = vtu.find("Name=\"" + name + "\"");
    REQUIRE_MESSAGE(at != std::string::npos, name);
    const auto begin = vtu.find('>', at) + 1, end = vtu.find("</DataArray>", begin);
    const std::vector<unsigned char> raw = test::base64_decode(vtu.substr(begin, end - begin));
    REQUIRE(raw.size() >= 4);
    std::uint32_t bytes = 0;
    std::memcpy(&bytes, raw.data(), 4);
    REQUIRE(bytes == raw.size() - 4);
    std::vector<T> v(bytes / sizeof(T));
    std::memcpy(v.data(), raw.data() + 4, bytes);
    return v;
}

// No file under dir whose name ends in .tmp.
bool no_tmp_under(const fs::path& dir) {
    for (const auto& f : fs::recursive_directory_iterator(dir))
        if (f.path().extension() == ".tmp") {
            MESSAGE("left behind: " << f.path().string());
            return false;
        }
    return true;
}

}  // namespace

TEST_CASE("output: write_file_atomic writes the whole content, replaces, and leaves no .tmp") {
    const fs::path dir = test::temp_dir("unit-atomic");
    const fs::path f = dir / "a.txt";
    write_file_atomic(f, "first\n");
    CHECK(test::read_file(f) == "first\n");
    const std::string big(1 << 20, 'x');  // more than one write() may take
    write_file_atomic(f, big);
    CHECK(test::read_file(f) == big);
    write_file_atomic(f, "");
    CHECK(fs::file_size(f) == 0);
    CHECK(no_tmp_under(dir));
    // A directory that does not exist: an error naming the file, nothing created.
    try {
        write_file_atomic(dir / "missing" / "b.txt", "x");
        FAIL("no error");
    } catch (const std::runtime_error& e) {
        CHECK(std::string(e.what()).find("cannot write " + (dir / "missing" / "b.txt").string()) ==
              0);
    }
    CHECK(!fs::exists(dir / "missing"));
}

TEST_CASE("output: input_motion.csv holds every sample as the exact double, and reads back") {
    motion::InputMotion in;
    in.t0 = 0.5, in.dt = 0.1;
    in.ax = {0.1 + 0.2, 1.0 / 3.0, -2.5e-300, 0.0};
    in.ay = {std::nextafter(1.0, 2.0), -1.0 / 7.0, 4.0, 1e300};
    in.grid = "the motion's own samples (dt = 0.1 s)";
    const fs::path f = test::temp_dir("unit-input") / "input_motion.csv";
    write_input_motion_csv(f, in);
    const auto lines = lines_of(test::read_file(f));
    REQUIRE(lines.size() == 2 + 4);
    CHECK(lines[0] == "# applied base acceleration, sampled " + in.grid);
    CHECK(lines[1] == "time_s,ax_m_s2,ay_m_s2");
    for (std::size_t k = 0; k < 4; ++k) {
        const auto c = split(lines[2 + k]);
        REQUIRE(c.size() == 3);
        CHECK(num(c[0]) == in.t0 + double(k) * in.dt);  // bit for bit
        CHECK(num(c[1]) == in.ax[k]);
        CHECK(num(c[2]) == in.ay[k]);
    }
    const motion::InputMotion back = read_input_motion_csv(f);
    CHECK(back.ax == in.ax);
    CHECK(back.ay == in.ay);
    CHECK(back.t0 == in.t0);
    CHECK(back.dt == doctest::Approx(in.dt).epsilon(1e-12));
}

TEST_CASE("output: a run's files read back: final.csv, final.vtu, monitors.csv, summary.json") {
    // tests/data/tiny.toml: a 1 m x 0.5 m elastic block in a rigid box settling for 0.02 s,
    // snapshots every 0.01 s, the monitor sampled every step (monitor_interval = 0).
    Registry reg;
    test::use_build_plugins(reg);
    const Case c = load_case(test::source_dir() / "tests/data/tiny.toml",
                             {{"output.monitor_interval", "0.0"}}, reg);
    Engine e(c, reg);
    const fs::path dir = test::temp_dir("unit-writer") / "run";
    RunWriter w(dir, false, true);
    REQUIRE(e.run(w) == RunEnd::finished);
    const Json summary = w.finish(e, "ok", "");
    const ParticleStore& ps = e.particles();
    const std::size_t n = ps.size();
    CHECK(no_tmp_under(dir));

    // particles/final.csv: a header of 20 columns, one row per particle in original-id order.
    const auto csv = lines_of(test::read_file(dir / "particles/final.csv"));
    REQUIRE(csv.size() == n + 1);
    const auto head = split(csv[0]);
    REQUIRE(head.size() == 20);
    CHECK(csv[0] ==
          "id,kind,material,x,y,x0,y0,ux,uy,vx,vy,density,sxx,syy,szz,sxy,eps_p,shear_strain,"
          "sheared,moved");
    const FieldId fp = ps.require(field::pos), f0 = ps.require(field::pos0),
                  fv = ps.require(field::vel), fs = ps.require(field::stress),
                  frho = ps.require(field::rho), fr = e.displacement_reference();
    // to 7 significant digits (%.7g): within half a unit of the 7th digit
    auto seven = [](double got, double want) {
        return std::abs(got - want) <= 5e-7 * std::abs(want) + 1e-300;
    };
    std::size_t soil_rows = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint32_t id = ps.id[i];
        const auto row = split(csv[1 + id]);
        REQUIRE(row.size() == 20);
        CAPTURE(id);
        CHECK(row[0] == std::to_string(id));
        CHECK(row[1] == kind_name(ps.kind[i]));
        soil_rows += row[1] == "soil";
        if (ps.kind[i] == Kind::soil) CHECK(row[2] == "soil");  // the material's name
        // positions, displacements and velocities: the shortest text of the exact double
        CHECK(num(row[3]) == ps.data(fp, 0)[i]);
        CHECK(num(row[4]) == ps.data(fp, 1)[i]);
        CHECK(num(row[5]) == ps.data(f0, 0)[i]);
        CHECK(num(row[6]) == ps.data(f0, 1)[i]);
        CHECK(num(row[7]) == ps.data(fp, 0)[i] - ps.data(fr, 0)[i]);
        CHECK(num(row[8]) == ps.data(fp, 1)[i] - ps.data(fr, 1)[i]);
        CHECK(num(row[9]) == ps.data(fv, 0)[i]);
        CHECK(num(row[10]) == ps.data(fv, 1)[i]);
        CHECK(seven(num(row[11]), ps.data(frho)[i]));
        for (int k = 0; k < 4; ++k) CHECK(seven(num(row[12 + k]), ps.data(fs, k)[i]));
    }
    CHECK(soil_rows == e.count(Kind::soil));
    CHECK(soil_rows == 50);  // (1 / 0.1) x (0.5 / 0.1)

    // vtk/final.vtu: n points; the decoded Points (x, y, 0), id and velocity arrays are the
    // store's, in store order.
    const std::string vtu = test::read_file(dir / "vtk/final.vtu");
    CHECK(vtu.find("NumberOfPoints=\"" + std::to_string(n) + "\"") != std::string::npos);
    const auto pts = vtu_array<double>(vtu, "Points");
    const auto ids = vtu_array<std::int32_t>(vtu, "id");
    const auto vel = vtu_array<double>(vtu, "velocity");
    const auto stress = vtu_array<double>(vtu, "stress");
    REQUIRE(pts.size() == 3 * n);
    REQUIRE(ids.size() == n);
    REQUIRE(stress.size() == 9 * n);
    for (std::size_t i = 0; i < n; ++i) {
        CHECK(pts[3 * i] == ps.data(fp, 0)[i]);
        CHECK(pts[3 * i + 1] == ps.data(fp, 1)[i]);
        CHECK(pts[3 * i + 2] == 0.0);
        CHECK(ids[i] == std::int32_t(ps.id[i]));
        CHECK(vel[3 * i + 1] == ps.data(fv, 1)[i]);
        // the full symmetric tensor, row-major: xx xy xz / xy yy yz / xz yz zz
        CHECK(stress[9 * i + 0] == ps.data(fs, 0)[i]);
        CHECK(stress[9 * i + 1] == ps.data(fs, 3)[i]);
        CHECK(stress[9 * i + 3] == ps.data(fs, 3)[i]);
        CHECK(stress[9 * i + 4] == ps.data(fs, 1)[i]);
        CHECK(stress[9 * i + 8] == ps.data(fs, 2)[i]);
    }

    // monitors.csv: the monitor sampled at the start and after every step (monitor_interval 0),
    // its time increasing to the end time.
    const auto mon = lines_of(test::read_file(dir / "monitors.csv"));
    CHECK(mon[0] == "time_s,monitor,x_m,y_m,ux_m,uy_m,vx_m_s,vy_m_s,ax_m_s2,ay_m_s2");
    REQUIRE(mon.size() == 1 + e.stats().steps + 1);
    double last = -1;
    for (std::size_t k = 1; k < mon.size(); ++k) {
        const auto row = split(mon[k]);
        REQUIRE(row.size() == 10);
        CHECK(row[1] == "top");
        CHECK(num(row[0]) > last);
        last = num(row[0]);
    }
    CHECK(num(split(mon[1])[0]) == 0.0);
    CHECK(last == e.time());
    const std::uint32_t mi = e.index_of(e.monitor_ids()[0]);
    CHECK(num(split(mon.back())[3]) == ps.data(fp, 1)[mi]);  // y_m now

    // summary.json: what the engine did.
    const Json s = parse_json_text(test::read_file(dir / "summary.json"), "summary.json");
    REQUIRE(s.find("status")->string());
    CHECK(*s.find("status")->string() == "ok");
    CHECK(s.find("steps")->number() == double(e.stats().steps));
    CHECK(s.find("particles")->find("total")->number() == double(n));
    CHECK(s.find("particles")->find("soil")->number() == 50);
    CHECK(summary.find("steps")->number() == double(e.stats().steps));

    // case.pvd: the snapshots at 0.01 s (and the final state at 0.02 s); each file it names
    // exists.
    const std::string pvd = test::read_file(dir / "case.pvd");
    CHECK(pvd.find("file=\"vtk/final.vtu\"") != std::string::npos);
    std::size_t datasets = 0;
    for (auto at = pvd.find("file=\""); at != std::string::npos; at = pvd.find("file=\"", at + 1)) {
        const auto b = at + 6, end = pvd.find('"', b);
        CHECK_MESSAGE(fs::exists(dir / pvd.substr(b, end - b)), pvd.substr(b, end - b));
        ++datasets;
    }
    CHECK(datasets >= 2);
    CHECK(test::read_file(dir / "resolved.toml") == c.resolved_toml);
}
