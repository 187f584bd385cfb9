// The plugin loader: load, describe, wrong API version refused, a plugin of the other dimension
// refused, unknown plugin refused with the list, a plugin's exception caught, a non-plugin
// library refused.
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "../test_util.hpp"
#include "seisph/errors.hpp"
#include "seisph/registry.hpp"

using namespace seisph;

namespace {
std::string error_of(auto&& f) {
    try {
        f();
    } catch (const PluginError& e) {
        return e.what();
    }
    return "";
}
}  // namespace

TEST_CASE("plugins load by name from the search path and describe their parameters") {
    Registry r;
    test::use_build_plugins(r);
    r.load("linear_elastic");
    const auto& d = r.describe("linear_elastic");
    CHECK(d.kind == PluginKind::constitutive);
    REQUIRE(d.params.size() == 2);
    CHECK(d.params[0].name == "young_modulus");
    CHECK(d.params[0].unit == "Pa");
    CHECK(!d.params[0].fallback.has_value());
    CHECK(d.params[1].range_text() == "[0, 0.5)");
    const auto names = r.available();
    CHECK(std::find(names.begin(), names.end(), "rigid_wall") != names.end());
}

TEST_CASE("an object keeps its library loaded after the registry is gone") {
    std::shared_ptr<ConstitutiveModel> m;
    {
        Registry r;
        test::use_build_plugins(r);
        ParamValues p;
        p.set("young_modulus", 1e7);
        p.set("poisson_ratio", 0.25);
        m = r.make_constitutive("linear_elastic", p);
    }
    // Calling into the plugin's code after the registry died must still work.
    const ElasticModuli el = m->elastic();
    CHECK(el.shear == doctest::Approx(1e7 / 2.5));
    CHECK(el.poisson() == doctest::Approx(0.25));
}

TEST_CASE("unknown plugin: refused with the list of valid names and a suggestion") {
    Registry r;
    test::use_build_plugins(r);
    const std::string msg = error_of([&] { r.load("linear_elastc"); });
    CHECK(msg.find("unknown plugin 'linear_elastc'") != std::string::npos);
    CHECK(msg.find("did you mean 'linear_elastic'") != std::string::npos);
    CHECK(msg.find("rigid_wall") != std::string::npos);
}

TEST_CASE("wrong API version: refused, naming both versions") {
    Registry r;
    r.set_search_path({SEISPH_FIXTURE_DIR});
    const std::string msg = error_of([&] { r.load("bad_api"); });
    CHECK(msg.find("API version " + std::to_string(kPluginApiVersion + 41)) != std::string::npos);
    CHECK(msg.find("provides version " + std::to_string(kPluginApiVersion)) != std::string::npos);
}

// Issue 16 section 2: the handshake carries the dimension and the data layout. A library built
// against the 3D core under a 2D name (seisph_<name>.so) is refused before it registers,
// naming both dimensions and layouts; a plugin built for 3D only says so to a 2D case.
TEST_CASE("a plugin built for the other dimension is refused, naming both dimensions") {
    const std::filesystem::path wrong =
        std::filesystem::path(SEISPH_FIXTURE_DIR) / "wrong" / "seisph_wrong_dimension.so";
    if (!std::filesystem::exists(SEISPH_PLUGIN_DIR "/seisph_linear_elastic.3d.so")) {
        MESSAGE("built without 3D (SEISPH_BUILD_3D=OFF): nothing to refuse");
        return;
    }
    REQUIRE(std::filesystem::exists(wrong));
    Registry r;
    r.set_search_path({wrong.parent_path()});
    const std::string msg = error_of([&] { r.load("wrong_dimension"); });
    INFO(msg);
    CHECK(msg.find(wrong.string()) != std::string::npos);
    CHECK(msg.find("was built for 3D (layout 3D: Vec 24 B, 6 stress components") !=
          std::string::npos);
    CHECK(msg.find("this core is 2D (layout 2D: Vec 16 B, 4 stress components") !=
          std::string::npos);
    CHECK(!r.has("throwing"));  // it did not register
}

TEST_CASE("a plugin that offers only 3D: a 2D case is told so, not 'unknown plugin'") {
    namespace fs = std::filesystem;
    const fs::path dir = test::temp_dir("only3d");
    if (!fs::exists(fs::path(SEISPH_PLUGIN_DIR) / "seisph_linear_elastic.3d.so")) {
        MESSAGE("built without 3D (SEISPH_BUILD_3D=OFF): no 3D library to copy");
        return;
    }
    fs::copy_file(fs::path(SEISPH_PLUGIN_DIR) / "seisph_linear_elastic.3d.so",
                  dir / "seisph_only3d.3d.so", fs::copy_options::overwrite_existing);
    Registry r;
    r.set_search_path({dir});
    const std::string msg = error_of([&] { r.load("only3d"); });
    INFO(msg);
    CHECK(msg.find("plugin 'only3d' offers only 3D (" + (dir / "seisph_only3d.3d.so").string()) !=
          std::string::npos);
    CHECK(msg.find("this case is 2D ([case] dimension = 2)") != std::string::npos);
    CHECK(r.dimensions("only3d") == std::vector<int>{3});
    CHECK(r.dimensions("linear_elastic") == std::vector<int>{2, 3});
    // the 3D file is not taken for a 2D plugin named "only3d.3d"
    const auto names = r.available();
    CHECK(std::find(names.begin(), names.end(), "only3d.3d") == names.end());
    CHECK(std::find(names.begin(), names.end(), "only3d") == names.end());
    const auto any = r.available_any_dimension();
    CHECK(std::find(any.begin(), any.end(), "only3d") != any.end());
}

TEST_CASE("a plugin whose factory throws: the exception is caught and named") {
    Registry r;
    r.set_search_path({SEISPH_FIXTURE_DIR});
    r.load("throwing");
    const std::string msg = error_of([&] { r.make_constitutive("throwing", ParamValues{}); });
    CHECK(msg.find("plugin 'throwing' failed") != std::string::npos);
    CHECK(msg.find("refuses to build") != std::string::npos);
}

TEST_CASE("a library without the entry points is refused") {
    Registry r;
    r.set_search_path({SEISPH_FIXTURE_DIR});
    const std::string msg = error_of([&] { r.load("not_a_plugin"); });
    CHECK(msg.find("is not a seisph plugin") != std::string::npos);
}

TEST_CASE("a constitutive plugin asked for as a boundary is refused") {
    Registry r;
    test::use_build_plugins(r);
    const std::string msg = error_of([&] { r.make_boundary("linear_elastic", ParamValues{}); });
    CHECK(msg.find("not a boundary") != std::string::npos);
}

// A library cut short (an interrupted copy or build) was mapped as is and crashed `seisph
// plugins` and `seisph run` with SIGBUS (exit 135, no message); a text file named .so gave
// "Bad file descriptor". Both are refused, naming the file, before anything is mapped.
TEST_CASE("a truncated plugin library or a text file named .so is refused, not mapped") {
    namespace fs = std::filesystem;
    const fs::path dir = test::temp_dir("bad-so");
    fs::permissions(dir, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                             fs::perms::others_read | fs::perms::others_exec);
    const std::string full =
        test::read_file(fs::path(SEISPH_PLUGIN_DIR) / "seisph_linear_elastic.so");
    REQUIRE(full.size() > 4096);
    std::ofstream(dir / "seisph_cut.so", std::ios::binary) << full.substr(0, full.size() / 2);
    std::ofstream(dir / "seisph_text.so") << "this is not a library\n";
    std::ofstream(dir / "seisph_tiny.so", std::ios::binary) << full.substr(0, 40);
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"cut", "lies outside the file"},
        {"text", "not an ELF file"},
        {"tiny", "shorter than an ELF header"}};
    for (const auto& [name, why] : cases) {
        INFO(name);
        Registry r;
        r.set_search_path({dir});
        const std::string msg = error_of([&] { r.load(name); });
        CHECK(msg.find((dir / ("seisph_" + name + ".so")).string()) != std::string::npos);
        CHECK(msg.find(why) != std::string::npos);
        // Through the command line: exit 2 with the message (on main the cut library was
        // SIGBUS, code -1 here).
        const auto cli =
            test::seisph_cli("plugins --describe " + name + " --plugin-path " + dir.string());
        INFO(cli.output);
        CHECK(cli.code == 2);
        CHECK(cli.output.find("seisph_" + name + ".so") != std::string::npos);
    }
    const auto all = test::seisph_cli("plugins --plugin-path " + dir.string());
    INFO(all.output);
    CHECK(all.code == 2);
    CHECK(all.output.find("is not a loadable library") != std::string::npos);
}
