// The command line as a user meets it: the bad-input catalogue (tests/data/bad_configs, each
// file's first line "# expect: <fragment>", an optional second line "# args: <more arguments>"
// for the command line), argument errors, outputs of a run, exit codes.
#include <doctest/doctest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "../test_util.hpp"
#include "seisph/plugin.hpp"

namespace fs = std::filesystem;
using namespace seisph;

namespace {
using Result = test::CliResult;
using test::seisph_cli;

std::string expected_fragment(const fs::path& f) {
    const std::string text = test::read_file(f);
    const std::string tag = "# expect: ";
    REQUIRE(text.rfind(tag, 0) == 0);
    return text.substr(tag.size(), text.find('\n') - tag.size());
}

// Extra arguments of a catalogue case: its second line "# args: ...", passed through the shell.
std::string extra_args(const fs::path& f) {
    const std::string text = test::read_file(f);
    const std::string tag = "# args: ";
    const auto line2 = text.find('\n') + 1;
    if (line2 == 0 || text.compare(line2, tag.size(), tag) != 0) return "";
    const auto end = text.find('\n', line2);
    return std::string(" ").append(text.substr(line2 + tag.size(), end == std::string::npos
                                                                       ? std::string::npos
                                                                       : end - line2 - tag.size()));
}
}  // namespace

TEST_CASE(
    "bad-input catalogue: every case exits 2 with a message naming what is wrong, writing "
    "nothing") {
    const fs::path dir = test::source_dir() / "tests/data/bad_configs";
    int n = 0;
    for (const auto& entry : fs::directory_iterator(dir)) {
        if (entry.path().extension() != ".toml") continue;
        ++n;
        const fs::path out = test::temp_dir("bad") / "run";
        std::string args = "run ";
        args.append(entry.path().string())
            .append(" --quiet --out ")
            .append(out.string())
            .append(extra_args(entry.path()));
        const Result r = seisph_cli(args);
        const std::string want = expected_fragment(entry.path());
        INFO(entry.path().filename().string() << ": " << r.output);
        CHECK(r.code == 2);
        CHECK(r.output.find("error") != std::string::npos);
        CHECK(r.output.find(want) != std::string::npos);
        CHECK(!fs::exists(out));
        // an unknown-key message lists each valid key once
        if (const auto at = r.output.find("valid keys here: "); at != std::string::npos) {
            std::istringstream list(r.output.substr(at + 17, r.output.find('\n', at) - at - 17));
            std::set<std::string> seen;
            for (std::string k; std::getline(list >> std::ws, k, ',');)
                CHECK(seen.insert(k).second);
        }
    }
    CHECK(n >= 45);
}

// Issue 20 item 9: the planned step count is printed; more than 1e9 steps is refused (the
// catalogue's time_dt_absurd / young_modulus_absurd) unless --allow-long.
TEST_CASE("check prints the planned steps, --allow-long accepts a case beyond 1e9 steps") {
    const std::string tiny = (test::source_dir() / "tests/data/tiny.toml").string();
    const Result ok = seisph_cli("check " + tiny);
    INFO(ok.output);
    REQUIRE(ok.code == 0);
    // tiny: 0.02 s at the adaptive step 0.2 * 0.12 m / c_p at rest
    CHECK(ok.output.find("planned: at least ") != std::string::npos);
    const std::string absurd =
        (test::source_dir() / "tests/data/bad_configs/time_dt_absurd.toml").string();
    const Result refused = seisph_cli("check " + absurd);
    CHECK(refused.code == 2);
    CHECK(refused.output.find("--allow-long") != std::string::npos);
    const Result allowed = seisph_cli("check " + absurd + " --allow-long");
    INFO(allowed.output);
    CHECK(allowed.code == 0);
    // 0.02 s / 1e-12 s
    CHECK(allowed.output.find("planned: at least 2e+10 steps") != std::string::npos);
}

// Issue 20 item 2: a boundary that reaches no soil is accepted with a warning, from check and
// run alike (one that cuts into a body is the catalogue's boundary_cuts_body*.toml, exit 2).
TEST_CASE("a boundary that touches no body gets a warning from check and run") {
    const std::string tiny = (test::source_dir() / "tests/data/tiny.toml").string();
    const std::string far =
        " --set 'boundaries.far.type=\"rigid_wall\"' --set boundaries.far.min=[3.0,3.0]"
        " --set boundaries.far.max=[4.0,4.0] --set 'boundaries.far.sides=[\"bottom\"]'";
    const Result c = seisph_cli("check " + tiny + far);
    INFO(c.output);
    CHECK(c.code == 0);
    CHECK(c.output.find("warning: boundaries.far (rigid_wall) touches no body") !=
          std::string::npos);
    const fs::path out = test::temp_dir("far-wall") / "run";
    const Result r = seisph_cli("run " + tiny + far + " --quiet --out " + out.string());
    INFO(r.output);
    CHECK(r.code == 0);
    CHECK(r.output.find("warning: boundaries.far (rigid_wall) touches no body") !=
          std::string::npos);
    // The box around the block touches it: no warning for it.
    CHECK(r.output.find("boundaries.box (rigid_wall) touches no body") == std::string::npos);
}

// Issue 20 (smaller): obvious unit slips are accepted with a warning naming the key and the
// likely slip; a plausible case gets none.
TEST_CASE("unit slips (radians as degrees, E beyond 1e12 Pa, density in g/cm^3) get a warning") {
    const std::string tiny = (test::source_dir() / "tests/data/tiny.toml").string();
    const Result plain = seisph_cli("check " + tiny);
    CHECK(plain.code == 0);
    CHECK(plain.output.find("warning") == std::string::npos);
    const Result slips = seisph_cli("check " + tiny +
                                    " --set materials.soil.density=2.0"
                                    " --set materials.soil.young_modulus=1e13");
    INFO(slips.output);
    CHECK(slips.code == 0);
    CHECK(slips.output.find("materials.soil.density = 2 kg/m^3 is below 100 kg/m^3") !=
          std::string::npos);
    CHECK(slips.output.find("materials.soil.young_modulus = 1e+13 Pa is above 1e12 Pa") !=
          std::string::npos);
    const std::string bui =
        (test::source_dir() / "configs/validation/bui2008_collapse.toml").string();
    const Result rad = seisph_cli("check " + bui + " --set materials.rods.friction_angle=0.35");
    INFO(rad.output);
    CHECK(rad.code == 0);
    CHECK(rad.output.find("materials.rods.friction_angle = 0.35 deg is below 1 degree") !=
          std::string::npos);
}

TEST_CASE("command-line errors exit 2 with a clear message") {
    const std::string tiny = (test::source_dir() / "tests/data/tiny.toml").string();
    struct Bad {
        std::string args, fragment;
    };
    const std::vector<Bad> bad = {
        {"runn " + tiny, "did you mean 'run'"},
        {"run /nonexistent/case.toml", "cannot open"},
        {"run " + (test::source_dir() / "tests/data").string(),
         "data: is a directory, not a case file"},
        {"check /dev/zero", "/dev/zero: not a regular file"},
        // a newline in a --set value dropped the rest of it, silently
        {"run " + tiny + " --set \"case.name=$(printf 'a\\nb')\"",
         "--set case.name=a\\nb: a control character (byte 0x0a at position 11)"},
        {"run " + tiny + " --set \"case.name=$(printf 'a\\tb')\"", "byte 0x09"},
        {"run " + tiny + " --out ''", "--out \"\": an empty directory name"},
        {"sweep " + tiny + " --out ''", "--out \"\": an empty directory name"},
        {"run " + tiny + " --set spacing", "expected KEY=VALUE"},
        {"run " + tiny + " --set discretisation.spacing=-1", "discretisation.spacing"},
        {"run " + tiny + " --threads -2", "--threads"},
        {"run " + tiny + " --bogus", "unrecognised option"},
        {"plugins --describe no_such_plugin", "unknown plugin"},
        {"", "usage"},
    };
    for (const auto& b : bad) {
        const Result r = seisph_cli(b.args);
        INFO(b.args << " -> " << r.output);
        CHECK(r.code == 2);
        CHECK(r.output.find(b.fragment) != std::string::npos);
    }
}

// --threads 999 ran 999 OpenMP threads on a 2-core machine, 1000 times slower.
TEST_CASE("--threads above the hardware threads is capped, with a warning") {
    const std::string tiny = (test::source_dir() / "tests/data/tiny.toml").string();
    const fs::path out = test::temp_dir("threads") / "run";
    const Result r = seisph_cli("run " + tiny + " --threads 999 --out " + out.string());
    INFO(r.output);
    CHECK(r.code == 0);
    CHECK(r.output.find("warning: --threads 999 is more than the") != std::string::npos);
    CHECK(r.output.find("hardware threads of this machine; using") != std::string::npos);
    CHECK(r.output.find("on 999 threads") == std::string::npos);
}

TEST_CASE("seisph --version says what the build holds: the plugin API, the dimensions, MPI") {
    const Result r = seisph_cli("--version");
    INFO(r.output);
    CHECK(r.code == 0);
    CHECK(r.output.find("plugin API " + std::to_string(kPluginApiVersion)) != std::string::npos);
    const bool have_3d = fs::exists(fs::path(SEISPH_PLUGIN_DIR) / "seisph_linear_elastic.3d.so");
    CHECK(r.output.find(have_3d ? "2D and 3D" : "2D only") != std::string::npos);
    CHECK((r.output.find("MPI yes") != std::string::npos ||
           r.output.find("MPI no") != std::string::npos));
}

TEST_CASE("describe lists the core keys by section, --json and --markdown, in 2D and 3D") {
    const Result post = seisph_cli("describe post");
    INFO(post.output);
    CHECK(post.code == 0);
    CHECK(post.output.find("[post]  post-processing") != std::string::npos);
    CHECK(post.output.find("[post.primary_slip]") != std::string::npos);
    CHECK(post.output.find("slip_threshold: real, m, default 0.2, valid > 0") != std::string::npos);
    CHECK(post.output.find("[output]") == std::string::npos);  // only the sections asked for
    // a conditional key says when it is read, a case-dependent default says what it is
    const Result bodies = seisph_cli("describe bodies");
    CHECK(bodies.output.find("crest_length (shape = \"slope\"): real, m, default 2 * height") !=
          std::string::npos);
    const Result md = seisph_cli("describe --markdown stages");
    CHECK(md.code == 0);
    CHECK(md.output.find("| `duration` | real | s | required | > 0 |") != std::string::npos);
    const Result js = seisph_cli("describe --json");
    CHECK(js.code == 0);
    CHECK(js.output.find("\"path\": \"stabilisation\"") != std::string::npos);
    const Result bad = seisph_cli("describe postt");
    CHECK(bad.code == 2);
    CHECK(bad.output.find("no core section starts with \"postt\"") != std::string::npos);
    CHECK(seisph_cli("describe --json --markdown").code == 2);
    if (fs::exists(fs::path(SEISPH_PLUGIN_DIR) / "seisph_linear_elastic.3d.so")) {
        const Result three = seisph_cli("describe --dimension 3 physics");
        CHECK(three.code == 0);
        CHECK(three.output.find("default [0, 0, -9.81], valid 3 values") != std::string::npos);
    }
}

TEST_CASE("plugins --describe prints the declared parameters") {
    const Result r = seisph_cli("plugins --describe linear_elastic");
    CHECK(r.code == 0);
    CHECK(r.output.find("young_modulus") != std::string::npos);
    CHECK(r.output.find("Pa") != std::string::npos);
    CHECK(r.output.find("[0, 0.5)") != std::string::npos);
    const Result all = seisph_cli("plugins --json");
    CHECK(all.code == 0);
    CHECK(all.output.find("\"rigid_wall\"") != std::string::npos);
}

// Issue 16 section 2: one seisph for 2D and 3D. `plugins` says which dimensions each plugin is
// built for, --dimension 3 describes the 3D builds; [case] dimension takes 2 or 3 only.
TEST_CASE("plugins lists the dimensions of each plugin, and case.dimension is 2 or 3") {
    // a build with -DSEISPH_BUILD_3D=OFF has no 3D builds: then a 3D case is refused
    const bool have_3d = fs::exists(fs::path(SEISPH_PLUGIN_DIR) / "seisph_linear_elastic.3d.so");
    const Result all = seisph_cli("plugins");
    INFO(all.output);
    CHECK(all.code == 0);
    const std::string dims = have_3d ? "(2D, 3D)" : "(2D)";
    CHECK(all.output.find("linear_elastic  [constitutive]  " + dims + "  ") != std::string::npos);
    // free_field is built for 2D only (its CMakeLists.txt): listed so in either build
    CHECK(all.output.find("free_field  [boundary]  (2D)  ") != std::string::npos);
    const Result json = seisph_cli("plugins --json");
    CHECK(json.output.find("\"dimensions\"") != std::string::npos);
    const Result d3 = seisph_cli("plugins --dimension 3 --describe linear_elastic");
    INFO(d3.output);
    if (have_3d) {
        CHECK(d3.code == 0);
        CHECK(d3.output.find("seisph_linear_elastic.3d.so") != std::string::npos);
        CHECK(d3.output.find("young_modulus") != std::string::npos);
    } else {
        CHECK(d3.code == 2);
        CHECK(d3.output.find("this seisph was built without 3D") != std::string::npos);
        const Result c3 = seisph_cli(
            "check " + (test::source_dir() / "configs/verification/3d/geostatic.toml").string());
        INFO(c3.output);
        CHECK(c3.code == 2);
        CHECK(c3.output.find("case.dimension = 3: the case is 3D and this seisph core is 2D") !=
              std::string::npos);
        CHECK(c3.output.find("this seisph was built without 3D") != std::string::npos);
    }
    CHECK(seisph_cli("plugins --dimension 4").code == 2);
    const std::string tiny = (test::source_dir() / "tests/data/tiny.toml").string();
    const Result bad = seisph_cli("check " + tiny + " --set case.dimension=4");
    INFO(bad.output);
    CHECK(bad.code == 2);
    CHECK(bad.output.find("case.dimension") != std::string::npos);
    const Result two = seisph_cli("check " + tiny);
    CHECK(two.code == 0);
    CHECK(two.output.find("dimension = 2") != std::string::npos);
}

TEST_CASE("a run writes every output of DESIGN.md section 5, and resolved.toml re-runs as is") {
    const fs::path out = test::temp_dir("tiny") / "run";
    const std::string tiny = (test::source_dir() / "tests/data/tiny.toml").string();
    const Result r = seisph_cli("run " + tiny + " --quiet --threads 1 --out " + out.string());
    INFO(r.output);
    REQUIRE(r.code == 0);
    for (const char* f :
         {"summary.json", "resolved.toml", "monitors.csv", "particles/final.csv", "case.pvd",
          "vtk/final.vtu", "vtk/snap_00000.vtu", "final_displacement.png", "monitors.png",
          "final_displacement.pdf", "monitors.pdf"})
        CHECK_MESSAGE(fs::exists(out / f), f);
    // case.pvd lists each time once (the last snapshot, at the end time, was listed beside
    // final.vtu with the same time)
    {
        const std::string pvd = test::read_file(out / "case.pvd");
        std::set<std::string> times;
        int n = 0;
        for (auto at = pvd.find("timestep=\""); at != std::string::npos;
             at = pvd.find("timestep=\"", at + 1), ++n)
            CHECK_MESSAGE(times.insert(pvd.substr(at, pvd.find('"', at + 10) - at)).second, pvd);
        CHECK(n >= 2);
        CHECK(pvd.find("vtk/final.vtu") != std::string::npos);
    }
    const std::string summary = test::read_file(out / "summary.json");
    for (const char* key :
         {"\"status\": \"ok\"", "\"particle_steps_per_s\"", "\"peak_rss_bytes\"", "\"timers\"",
          "\"neighbour_search\"", "\"metrics\"", "\"max_displacement_m\""})
        CHECK_MESSAGE(summary.find(key) != std::string::npos, key);
    const std::string csv = test::read_file(out / "particles/final.csv");
    CHECK(csv.rfind("id,kind,material,x,y,x0,y0,ux,uy,vx,vy,density,sxx,syy,szz,sxy,eps_p", 0) ==
          0);
    CHECK(test::read_file(out / "monitors.csv")
              .rfind("time_s,monitor,x_m,y_m,ux_m,uy_m,vx_m_s,vy_m_s,ax_m_s2,ay_m_s2", 0) == 0);
    const std::string resolved = test::read_file(out / "resolved.toml");
    CHECK(resolved.find("h_factor") != std::string::npos);
    // numbers in their shortest round-trip form (spacing = 0.1 in tiny.toml), not
    // 0.10000000000000001
    CHECK(resolved.find("spacing = 0.1\n") != std::string::npos);
    CHECK(resolved.find("0000000001") == std::string::npos);

    const fs::path again = out.parent_path() / "again";
    const Result r2 = seisph_cli("run " + (out / "resolved.toml").string() +
                                 " --quiet --threads 1 --out " + again.string());
    INFO(r2.output);
    CHECK(r2.code == 0);
    // Same case, same thread count: the same final state, byte for byte.
    CHECK(test::read_file(again / "particles/final.csv") == csv);
}

// The fuzzer's seeds are where its mutations start: a seed that fails validation only explores
// the error path. Each must check cleanly (its "#--set" lines are the fuzzer's, not needed here).
TEST_CASE("every fuzz_parse_case seed is a valid case") {
    int n = 0;
    for (const auto& f :
         fs::directory_iterator(test::source_dir() / "tests/fuzz/corpus/fuzz_parse_case")) {
        if (f.path().extension() != ".toml") continue;
        const Result r = seisph_cli("check " + f.path().string());
        INFO(f.path().filename().string() << ": " << r.output);
        CHECK(r.code == 0);
        ++n;
    }
    CHECK(n >= 2);
}

TEST_CASE("the resolved case of a polygon body validates again (vertices are written out)") {
    // Found by fuzz/fuzz_parse_case: resolved.toml lacked bodies.*.vertices.
    const Result r =
        seisph_cli("check " + (test::source_dir() / "configs/demo/slope_settle.toml").string());
    REQUIRE(r.code == 0);
    const fs::path resolved = test::temp_dir("resolved") / "resolved.toml";
    std::ofstream(resolved) << r.output.substr(0, r.output.find("# step plan"));
    const Result again = seisph_cli("check " + resolved.string());
    INFO(again.output);
    CHECK(again.code == 0);
    CHECK(again.output.find("vertices") != std::string::npos);
}

// momentum_correction alone (gradient_correction off) pairs a corrected momentum term with the
// plain velocity gradient: not adjoint (test_elastic_wave.cpp), so it is accepted with a warning.
TEST_CASE(
    "momentum_correction without gradient_correction is accepted with a warning naming both keys") {
    const std::string tiny = (test::source_dir() / "tests/data/tiny.toml").string();
    const Result both =
        seisph_cli("check " + tiny + " --set discretisation.momentum_correction=true");
    CHECK(both.code == 0);
    CHECK(both.output.find("warning") == std::string::npos);
    const Result alone = seisph_cli("check " + tiny +
                                    " --set discretisation.momentum_correction=true"
                                    " --set discretisation.gradient_correction=false");
    INFO(alone.output);
    CHECK(alone.code == 0);
    CHECK(alone.output.find("warning") != std::string::npos);
    CHECK(alone.output.find("discretisation.momentum_correction") != std::string::npos);
    CHECK(alone.output.find("discretisation.gradient_correction") != std::string::npos);
}

TEST_CASE(
    "1 and 2 threads give bitwise-identical results (gather-only loops, order-free reductions)") {
    const std::string tiny = (test::source_dir() / "tests/data/tiny.toml").string();
    const fs::path base = test::temp_dir("threads");
    for (int t : {1, 2}) {
        const Result r =
            seisph_cli("run " + tiny + " --quiet --threads " + std::to_string(t) + " --out " +
                       (base / std::to_string(t)).string() + " --set stages[0].duration=0.05");
        REQUIRE(r.code == 0);
    }
    CHECK(test::read_file(base / "1/particles/final.csv") ==
          test::read_file(base / "2/particles/final.csv"));
}

TEST_CASE("check prints the resolved case and the step plan without running") {
    const Result r = seisph_cli("check " + (test::source_dir() / "tests/data/tiny.toml").string());
    CHECK(r.code == 0);
    CHECK(r.output.find("# step plan") != std::string::npos);
    CHECK(r.output.find("soil -> linear_elastic") != std::string::npos);
    CHECK(r.output.find("ground motion: none (base-motion phase skipped)") != std::string::npos);
    CHECK(r.output.find("artificial stress off") != std::string::npos);
}

// A body outside [domain] was "valid" for check and a numerical failure at step 0 for run.
TEST_CASE("a body outside [domain] is bad input for check and run alike, naming both") {
    const std::string f =
        (test::source_dir() / "tests/data/bad_configs/body_outside_domain.toml").string();
    const fs::path out = test::temp_dir("outside") / "run";
    for (const std::string& cmd : {"check " + f, "run " + f + " --quiet --out " + out.string()}) {
        const Result r = seisph_cli(cmd);
        INFO(cmd << " -> " << r.output);
        CHECK(r.code == 2);
        CHECK(r.output.find("bodies.block reaches [0, 0] m, outside the domain") !=
              std::string::npos);
        CHECK(r.output.find("domain.min = [0.2, -1], domain.max = [3, 2]") != std::string::npos);
        CHECK(r.output.find("case is valid") == std::string::npos);
    }
    CHECK(!fs::exists(out));
    // A body on the domain's edge is inside.
    const Result edge = seisph_cli("check " + f + " --set domain.min=[0.0,-1.0]");
    INFO(edge.output);
    CHECK(edge.code == 0);
}

// Issue 20 item 10: soil that leaves [domain] at a plausible speed (off the end of a floor) was
// "numerical failure: particle left the domain", status "unstable", and the files held a state
// from long before. It is reported as what it is: which body, where, past which side, the
// nearest boundary; status "left_domain" (exit 3) and the state where it left.
TEST_CASE("soil leaving the domain is reported as left_domain, naming the body and the side") {
    const std::string f = (test::source_dir() / "tests/data/left_domain.toml").string();
    const fs::path out = test::temp_dir("left-domain") / "run";
    const Result r = seisph_cli("run " + f + " --quiet --threads 1 --out " + out.string());
    INFO(r.output);
    CHECK(r.code == 3);
    CHECK(r.output.find("soil left the domain: soil of bodies.block left the domain at t = ") !=
          std::string::npos);
    CHECK(r.output.find("past the domain's right side (domain.max[0] = 1.6 m)") !=
          std::string::npos);
    CHECK(r.output.find("the nearest boundary, boundaries.floor (rigid_wall)") !=
          std::string::npos);
    CHECK(r.output.find("numerical failure") == std::string::npos);
    const std::string summary = test::read_file(out / "summary.json");
    CHECK(summary.find("\"status\": \"left_domain\"") != std::string::npos);
    // the state written is the one where it left (about t = 0.16 s), not an earlier copy
    const auto at = summary.find("\"state_time_s\": ");
    REQUIRE(at != std::string::npos);
    CHECK(std::strtod(summary.c_str() + at + 16, nullptr) > 0.15);
}

// Issue 20 item 6: no memory check below the 1e9-point limit; `check` grew to the case's size
// and `run` under a limit died with a bare "std::bad_alloc". The estimate from the lattice is
// printed by check and run, and a case above what is available (or --max-memory) is refused
// with exit 2 before a particle is allocated (the catalogue's memory_estimate_too_large).
TEST_CASE("a case above the memory available is refused from its estimate, before allocating") {
    const std::string tiny = (test::source_dir() / "tests/data/tiny.toml").string();
    const Result ok = seisph_cli("check " + tiny);
    INFO(ok.output);
    CHECK(ok.code == 0);
    CHECK(ok.output.find("# memory: about ") != std::string::npos);
    CHECK(ok.output.find("(50 soil + ") != std::string::npos);
    // 5e7 particles (about 96 GiB): refused at once by check, which allocates nothing
    const Result big =
        seisph_cli("check " + tiny + " --set discretisation.spacing=0.0001 --max-memory 64G");
    INFO(big.output);
    CHECK(big.code == 2);
    CHECK(big.output.find("case tiny needs about 95.") != std::string::npos);
    CHECK(big.output.find("(5e+07 soil + ") != std::string::npos);
    CHECK(big.output.find("GiB available (") != std::string::npos);
    CHECK(big.output.find("case is valid") == std::string::npos);
    // --max-memory below the estimate (tiny: about 64.5 MiB, the process's floor included)
    const Result lim = seisph_cli("check " + tiny + " --max-memory 10M");
    INFO(lim.output);
    CHECK(lim.code == 2);
    CHECK(lim.output.find("more than the 10 MiB available (--max-memory)") != std::string::npos);
    const Result bad = seisph_cli("check " + tiny + " --max-memory 4Q");
    CHECK(bad.code == 2);
    CHECK(bad.output.find("--max-memory = \"4Q\": expected a size in bytes") != std::string::npos);
    // ulimit -v is a limit too (not under AddressSanitizer, which maps terabytes of shadow)
    if (!std::getenv("ASAN_OPTIONS")) {
        const fs::path out = test::temp_dir("ulimit") / "run";
        const auto [code, text] =
            test::shell("ulimit -v 400000; " + std::string(SEISPH_EXE) + " run " + tiny +
                        " --set discretisation.spacing=0.001 --quiet --out " + out.string());
        INFO(text);
        CHECK(code == 2);
        CHECK(text.find("ulimit -v (RLIMIT_AS)") != std::string::npos);
        CHECK(text.find("std::bad_alloc") == std::string::npos);
        CHECK(!fs::exists(out));
    }
}

TEST_CASE("std::bad_alloc becomes a message naming what ran out and what was being done") {
    const std::string tiny = (test::source_dir() / "tests/data/tiny.toml").string();
    const fs::path out = test::temp_dir("oom") / "run";
    const Result r =
        seisph_cli("run " + tiny + " --quiet --out " + out.string() + " --oom-after-steps 3");
    INFO(r.output);
    CHECK(r.code == 1);
    CHECK(r.output.find("error: out of memory (std::bad_alloc) in seisph run while running case "
                        "tiny (128 particles, estimated at ") != std::string::npos);
    CHECK(r.output.find("reduce the case") != std::string::npos);
}

// A failed verification printed FAIL and exited 0: nothing for a script or CI to gate on.
TEST_CASE("run --verify exits 4 when the verification fails, 0 when it passes, 2 without one") {
    const std::string f = (test::source_dir() / "tests/data/verify_harmonic.toml").string();
    const fs::path tmp = test::temp_dir("verify");
    const std::string common = " --quiet --threads 1 --force --out " + (tmp / "run").string();
    // The 0.02 s of shaking is far from steady state: the ratio misses 1/cos by about 60 %.
    const Result fail = seisph_cli("run " + f + common + " --verify");
    INFO(fail.output);
    CHECK(fail.code == 4);
    CHECK(fail.output.find("FAIL") != std::string::npos);
    CHECK(fail.output.find("verification failed: harmonic_amplification") != std::string::npos);
    CHECK(fail.output.find("nan") == std::string::npos);
    CHECK(test::read_file(tmp / "run/summary.json").find("\"status\": \"ok\"") !=
          std::string::npos);
    const Result plain = seisph_cli("run " + f + common);  // without --verify: reported only
    CHECK(plain.code == 0);
    CHECK(plain.output.find("FAIL") != std::string::npos);
    const Result pass =
        seisph_cli("run " + f + common + " --verify --set verification.tolerance=1.0");
    INFO(pass.output);
    CHECK(pass.code == 0);
    CHECK(pass.output.find("PASS") != std::string::npos);
    const Result none = seisph_cli("run " + (test::source_dir() / "tests/data/tiny.toml").string() +
                                   " --quiet --verify --out " + (tmp / "none").string());
    INFO(none.output);
    CHECK(none.code == 2);
    CHECK(none.output.find("--verify: case tiny has no [verification]") != std::string::npos);
    CHECK(!fs::exists(tmp / "none"));
}

TEST_CASE("check shows the stabilisation that is on: automatic, and as the case sets it") {
    // The demo's soil is cohesive Drucker-Prager: the model asks for the artificial stress, with
    // Gray et al.'s epsilon 0.3 and n = W(0)/W(dx) = 2.55 for the cubic spline at h = 1.2 dx
    // (VERIFICATION.md D); it does not ask for the stress filter.
    const std::string demo = (test::source_dir() / "configs/demo/slope_shaken.toml").string();
    const Result a = seisph_cli("check " + demo);
    CHECK(a.code == 0);
    CHECK(a.output.find("stabilisation: artificial stress on (epsilon 0.3, n 2.55") !=
          std::string::npos);
    CHECK(a.output.find("stress regularisation off; XSPH off") != std::string::npos);
    // Each switched explicitly.
    const Result b =
        seisph_cli("check " + demo +
                   " --set stabilisation.artificial_stress=\"off\" --set "
                   "stabilisation.stress_regularisation=\"shepard\" --set "
                   "stabilisation.regularisation_every=10 --set stabilisation.xsph=0.5");
    CHECK(b.code == 0);
    CHECK(b.output.find("stabilisation: artificial stress off; stress regularisation Shepard "
                        "every 10 steps; XSPH epsilon 0.5;") != std::string::npos);
    // A cohesionless soil (Bui's rods) carries no tension: no artificial stress unless asked.
    const Result c = seisph_cli(
        "check " + (test::source_dir() / "configs/validation/bui2008_collapse.toml").string());
    CHECK(c.output.find("stabilisation: artificial stress off") != std::string::npos);
    const Result d = seisph_cli(
        "check " + (test::source_dir() / "configs/validation/bui2008_collapse.toml").string() +
        " --set stabilisation.artificial_stress=\"on\" --set "
        "stabilisation.artificial_stress_epsilon=0.5 --set "
        "stabilisation.stress_regularisation=\"mls\"");
    CHECK(d.output.find("artificial stress on (epsilon 0.5, n 2.55") != std::string::npos);
    CHECK(d.output.find("stress regularisation MLS every 40 steps") != std::string::npos);
}

TEST_CASE("a numerical blow-up exits 3, reports where, and writes no NaN") {
    // A block thrown upwards at 500 m/s into the box: the velocity blows up within a step.
    const fs::path out = test::temp_dir("blowup") / "run";
    const std::string tiny = (test::source_dir() / "tests/data/tiny.toml").string();
    const Result r =
        seisph_cli("run " + tiny + " --quiet --out " + out.string() +
                   " --set bodies.block.velocity=[0.0,500.0] --set stages[0].duration=1.0");
    INFO(r.output);
    CHECK(r.code == 3);
    CHECK(r.output.find("numerical failure") != std::string::npos);
    CHECK(r.output.find("particle") != std::string::npos);
    CHECK(r.output.find("t = ") != std::string::npos);
    const std::string summary = test::read_file(out / "summary.json");
    CHECK(summary.find("\"status\": \"unstable\"") != std::string::npos);
    const std::string csv = test::read_file(out / "particles/final.csv");
    CHECK(!csv.empty());
    CHECK(csv.find("nan") == std::string::npos);
    CHECK(csv.find("inf") == std::string::npos);
}

TEST_CASE("a finished run is not overwritten without --force") {
    const fs::path out = test::temp_dir("force") / "run";
    const std::string tiny = (test::source_dir() / "tests/data/tiny.toml").string();
    REQUIRE(seisph_cli("run " + tiny + " --quiet --out " + out.string()).code == 0);
    const Result again = seisph_cli("run " + tiny + " --quiet --out " + out.string());
    CHECK(again.code == 2);
    CHECK(again.output.find("--force") != std::string::npos);
    CHECK(seisph_cli("run " + tiny + " --quiet --force --out " + out.string()).code == 0);
}

TEST_CASE("a plugin directory writable by other users is not searched, with a warning why") {
    const fs::path dir = test::temp_dir("untrusted");
    fs::copy_file(fs::path(SEISPH_PLUGIN_DIR) / "seisph_linear_elastic.so",
                  dir / "seisph_linear_elastic.so");
    fs::permissions(dir, fs::perms::all);  // 0777
    const fs::path out = test::temp_dir("untrusted-run") / "run";
    const Result r =
        seisph_cli("run " + (test::source_dir() / "tests/data/tiny.toml").string() +
                   " --quiet --plugin-path " + dir.string() + " --out " + out.string());
    INFO(r.output);
    CHECK(r.code == 0);  // the installed plugins still serve the case
    CHECK(r.output.find("writable by other users") != std::string::npos);
}

// Issue 20 item 7: a world-writable library in a safe directory, a directory under a
// world-writable parent (no sticky bit) and a group-writable directory were all loaded. Each is
// skipped with a warning, by plugins --describe, plugins and run alike; the installed copy
// serves instead. A directory under /tmp (1777, sticky) stays searched.
TEST_CASE("plugin search path: unsafe libraries and directories, and their ancestors, skipped") {
    const fs::path base = test::temp_dir("perm");
    const fs::path lib = fs::path(SEISPH_PLUGIN_DIR) / "seisph_linear_elastic.so";
    struct Probe {
        fs::path dir;
        std::string warning;
    };
    fs::create_directories(base / "file"), fs::create_directories(base / "open/sub"),
        fs::create_directories(base / "group"), fs::create_directories(base / "safe");
    for (const char* d : {"file", "open/sub", "group", "safe"})
        fs::copy_file(lib, base / d / "seisph_linear_elastic.so");
    fs::permissions(base / "file/seisph_linear_elastic.so",
                    fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                        fs::perms::others_read | fs::perms::others_write);  // 0646
    fs::permissions(base / "open", fs::perms::all);                         // 0777, no sticky bit
    fs::permissions(base / "group", fs::perms::owner_all | fs::perms::group_all |
                                        fs::perms::others_read | fs::perms::others_exec);  // 0775
    const std::vector<Probe> probes = {
        {base / "file",
         "seisph_linear_elastic.so is writable by other users (mode 0646) and is "
         "not loaded"},
        {base / "open/sub", "lies in " + (base / "open").string() +
                                ", which is writable by other users and its group without the "
                                "sticky bit (mode 0777)"},
        {base / "group", "is writable by its group (mode 0775) and is not searched"},
    };
    const std::string tiny = (test::source_dir() / "tests/data/tiny.toml").string();
    for (const auto& p : probes) {
        const std::string path = " --plugin-path " + p.dir.string();
        const Result d = seisph_cli("plugins --describe linear_elastic" + path);
        INFO(p.dir << ": " << d.output);
        CHECK(d.code == 0);
        CHECK(d.output.find("warning: plugin ") != std::string::npos);
        CHECK(d.output.find(p.warning) != std::string::npos);
        CHECK(d.output.find("library: " + p.dir.string()) == std::string::npos);
        const Result l = seisph_cli("plugins" + path);
        CHECK(l.output.find(p.warning) != std::string::npos);
        const Result r =
            seisph_cli("run " + tiny + " --quiet --force --out " + (base / "run").string() + path);
        CHECK(r.code == 0);
        CHECK(r.output.find(p.warning) != std::string::npos);
    }
    const Result safe =
        seisph_cli("plugins --describe linear_elastic --plugin-path " + (base / "safe").string());
    INFO(safe.output);
    CHECK(safe.output.find("warning") == std::string::npos);
    CHECK(safe.output.find("library: " + (base / "safe").string()) != std::string::npos);
}

// Issue 20 (smaller): --force over an older run that wrote more snapshots left its extra
// vtk/snap_*.vtu beside the new run's. The run's own outputs are cleared first, nothing else.
TEST_CASE("--force over a longer run leaves none of its snapshots, other files stay") {
    const fs::path out = test::temp_dir("force-snaps") / "run";
    const std::string tiny = (test::source_dir() / "tests/data/tiny.toml").string();
    REQUIRE(seisph_cli("run " + tiny + " --quiet --out " + out.string() +
                       " --set output.snapshot_interval=0.002")
                .code == 0);
    REQUIRE(fs::exists(out / "vtk/snap_00009.vtu"));
    std::ofstream(out / "notes.txt") << "mine\n";
    std::ofstream(out / "vtk/mine.vtu") << "mine\n";
    std::ofstream(out / "figure.pdf") << "mine\n";
    // pictures of a field and a threshold this run does not ask for, PNG and PDF
    for (const char* f :
         {"final_speed.png", "final_speed.pdf", "sliding_mass_0.7m.png", "sliding_mass_0.7m.pdf"})
        std::ofstream(out / f) << "old\n";
    const Result r = seisph_cli("run " + tiny + " --quiet --force --out " + out.string());
    INFO(r.output);
    REQUIRE(r.code == 0);
    std::set<std::string> vtk;
    for (const auto& f : fs::directory_iterator(out / "vtk")) vtk.insert(f.path().filename());
    CHECK(vtk ==
          std::set<std::string>{"final.vtu", "mine.vtu", "snap_00000.vtu", "snap_00001.vtu"});
    CHECK(fs::exists(out / "notes.txt"));
    CHECK(fs::exists(out / "figure.pdf"));
    for (const char* f :
         {"final_speed.png", "final_speed.pdf", "sliding_mass_0.7m.png", "sliding_mass_0.7m.pdf"})
        CHECK_MESSAGE(!fs::exists(out / f), f);
    CHECK(fs::exists(out / "final_displacement.pdf"));
}

// Issue 20 (smaller): a full disk (here a file-size limit, which fails a write the same way
// without root or a small file system) left a .tmp behind and no summary.json. The temporary
// is removed, a minimal summary.json says "failed" and why, and the run exits 1 naming the file.
TEST_CASE("a write that fails mid-run: no .tmp left, summary.json failed with the reason, exit 1") {
    const fs::path out = test::temp_dir("fsize") / "run";
    // 40 blocks of 512 bytes (sh): resolved.toml and the minimal summary fit, a snapshot of
    // 1250 particles does not
    const auto [code, text] = test::shell(
        "ulimit -f 40; " + std::string(SEISPH_EXE) + " run " +
        (test::source_dir() / "tests/data/tiny.toml").string() + " --quiet --out " + out.string() +
        " --set discretisation.spacing=0.02 --set stages[0].duration=0.005"
        " --set output.snapshot_interval=0.001");
    INFO(text);
    CHECK(code == 1);
    CHECK(text.find("error: the run stopped at t = ") != std::string::npos);
    CHECK(text.find("cannot write " + (out / "vtk/snap_00000.vtu").string() + ": File too large") !=
          std::string::npos);
    for (const auto& f : fs::recursive_directory_iterator(out))
        CHECK_MESSAGE(f.path().extension() != ".tmp", f.path());
    const std::string summary = test::read_file(out / "summary.json");
    CHECK(summary.find("\"status\": \"failed\"") != std::string::npos);
    CHECK(summary.find("File too large") != std::string::npos);
}

// Issue 20 (smaller): a NUL in the case name (TOML "\u0000") cut the output folder's name and
// the messages at the NUL (the catalogue's case_name_nul.toml, with --out); without --out it
// left an empty runs/ab folder. Refused, the character shown escaped, nothing written.
TEST_CASE("a NUL in the case name is refused without creating runs/") {
    const fs::path cwd = test::temp_dir("nul-name");
    const std::string f =
        (test::source_dir() / "tests/data/bad_configs/case_name_nul.toml").string();
    const Result r = seisph_cli("run " + f + " --quiet --out " + (cwd / "x").string());
    INFO(r.output);
    CHECK(r.code == 2);
    CHECK(r.output.find("\"ab\\u0000cd\"") != std::string::npos);
    CHECK(r.output.find("it holds byte 0x00 at position 2") != std::string::npos);
    const std::string cmd = "cd " + cwd.string() + " && " + std::string(SEISPH_EXE) + " run " + f +
                            " --quiet >/dev/null 2>&1";
    const int rc = std::system(cmd.c_str());
    CHECK(WIFEXITED(rc));
    CHECK(WEXITSTATUS(rc) == 2);
    CHECK(!fs::exists(cwd / "runs"));
}

TEST_CASE("sliding volume counts the soil displaced beyond each threshold (area x 1 m)") {
    // A 1 m x 0.5 m block with no gravity, moving at 1 m/s for 0.45 s, away from any wall:
    // every particle has moved 0.45 m, so the volume is the block's 0.5 m^3 per metre up to a
    // threshold of 0.4 m and zero at 0.5 m.
    const fs::path out = test::temp_dir("sliding") / "run";
    std::string args = "run ";
    args.append((test::source_dir() / "tests/data/tiny.toml").string())
        .append(" --quiet --out ")
        .append(out.string());
    for (const char* set : {"physics.gravity=[0.0,0.0]", "bodies.block.velocity=[1.0,0.0]",
                            "stages[0].duration=0.45", "stages[0].damping=0.0",
                            "post.thresholds=[0.1,0.4,0.5]", "boundaries.box.sides=[\"top\"]",
                            "boundaries.box.min=[-5.0,2.0]", "boundaries.box.max=[5.0,3.0]"})
        args.append(" --set '").append(set).append("'");
    const Result r = seisph_cli(args);
    INFO(r.output);
    REQUIRE(r.code == 0);
    const std::string s = test::read_file(out / "summary.json");
    CHECK(s.find("\"0.1\": 0.5") != std::string::npos);
    CHECK(s.find("\"0.4\": 0.5") != std::string::npos);
    CHECK(s.find("\"0.5\": 0") != std::string::npos);
}

TEST_CASE("a slope generated from its dimensions validates and holds area / dx^2 particles") {
    // 2 m at 40 degrees, 3 m crest, 2 m toe, 1 m base layer: 18.38 m^2, i.e. 1838 particles at
    // dx = 0.1 (lattice rounding along the face allows about 2 %).
    const fs::path dir = test::temp_dir("slope-shape");
    std::ofstream(dir / "slope.toml")
        << "[discretisation]\nspacing = 0.1\n[materials.soil]\nmodel = \"linear_elastic\"\n"
           "density = 1500.0\nyoung_modulus = 5e6\npoisson_ratio = 0.25\n"
           "[bodies.slope]\nmaterial = \"soil\"\nshape = \"slope\"\nheight = 2.0\n"
           "angle = 40.0\ncrest_length = 3.0\ntoe_length = 2.0\nbase_thickness = 1.0\n"
           "[[stages]]\nduration = 0.1\n";
    const Result r = seisph_cli("check " + (dir / "slope.toml").string());
    INFO(r.output);
    REQUIRE(r.code == 0);
    const auto at = r.output.find("(soil ");
    REQUIRE(at != std::string::npos);
    const double n = std::stod(r.output.substr(at + 6));
    const double area = 1.0 * (2.0 + 2.0 / std::tan(40.0 * 3.14159265358979 / 180.0) + 3.0) +
                        0.5 * 2.0 * 2.0 / std::tan(40.0 * 3.14159265358979 / 180.0) + 3.0 * 2.0;
    CHECK(n == doctest::Approx(area / 0.01).epsilon(0.02));
}

TEST_CASE(
    "decompose prints the halo and efficiency table of a generated slope, refuses bad input") {
    const Result r = seisph_cli("decompose --particles 20000 --ranks 1 4 8 --threads 1");
    INFO(r.output);
    REQUIRE(r.code == 0);
    const auto at = r.output.find("particles at dx");
    REQUIRE(at != std::string::npos);
    const auto start = r.output.rfind(", ", at) + 2;
    const double n = std::stod(r.output.substr(start));
    CHECK(n == doctest::Approx(20000).epsilon(0.03));  // 150,000 m^3 at dx = cbrt(7.5)
    // one row per rank count; one rank has no halo
    CHECK(r.output.find("\n| 1 | ") != std::string::npos);
    CHECK(r.output.find(" | 1.0000 | 0.000 | 0.000 | 0.0 | 0 | 0 | 0 | ") != std::string::npos);
    CHECK(r.output.find("\n| 4 | ") != std::string::npos);
    CHECK(r.output.find("\n| 8 | ") != std::string::npos);
    const Result bad = seisph_cli("decompose --particles 10");
    CHECK(bad.code == 2);
    CHECK(bad.output.find("--particles") != std::string::npos);
    CHECK(seisph_cli("decompose --particles 2000 --ranks 0").code == 2);
}
