// config.cpp: parse_case on small TOML texts. Defaults, the key path an error names,
// degrees to radians, overrides, and the resolved case reading back as itself.
#include <doctest/doctest.h>
#include <toml++/toml.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <numbers>
#include <set>
#include <string>

#include "../test_util.hpp"
#include "seisph/case.hpp"
#include "seisph/errors.hpp"
#include "seisph/registry.hpp"
#include "seisph/schema.hpp"

using namespace seisph;

namespace {

// The smallest case: one linear-elastic block, one stage; no [physics], [time], [output].
const char* kMinimal = R"(
[discretisation]
spacing = 0.1

[materials.soil]
model = "linear_elastic"
density = 2000.0
young_modulus = 1.0e7
poisson_ratio = 0.3

[bodies.block]
material = "soil"
min = [0.0, 0.0]
max = [1.0, 0.5]

[[stages]]
duration = 0.02
)";

Case parse(const std::string& text, const std::vector<Override>& o = {}) {
    Registry r;
    test::use_build_plugins(r);
    return parse_case(text, "small.toml", o, r);
}

// The message of the InputError that parsing `text` throws ("" when it parses).
std::string error_of(const std::string& text, const std::vector<Override>& o = {}) {
    try {
        parse(text, o);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

// `text` with the first `from` replaced by `to`.
std::string with(std::string text, const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    REQUIRE_MESSAGE(at != std::string::npos, from);
    return text.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("config: the minimal case gets the documented defaults") {
    const Case c = parse(kMinimal);
    CHECK(c.name == "small");  // the source's stem
    CHECK(c.dx == 0.1);
    CHECK(c.h_factor == 1.2);
    CHECK(c.h() == doctest::Approx(0.12));  // 1.2 x 0.1
    CHECK(c.kernel == KernelType::cubic_spline);
    CHECK(c.skin_factor == 0.1);
    CHECK(c.gradient_correction);
    CHECK(!c.momentum_correction);
    CHECK(c.gravity[0] == 0.0);
    CHECK(c.gravity[kDim - 1] == -9.81);
    CHECK(c.av_alpha == 0.1);
    CHECK(c.av_beta == 0.0);
    CHECK(c.cfl == 0.2);
    CHECK(c.force_cfl == 0.25);
    CHECK(!c.fixed_dt.has_value());
    REQUIRE(c.stages.size() == 1);
    CHECK(c.stages[0].name == "stage1");
    CHECK(c.stages[0].duration == 0.02);
    CHECK(c.stages[0].damping == 0.0);
    CHECK(!c.stages[0].damping_critical);
    CHECK(!c.stages[0].shaken());
    CHECK(!c.stages[0].rayleigh.on);
    REQUIRE(c.materials.size() == 1);
    CHECK(c.materials[0].name == "soil");
    CHECK(c.materials[0].model == "linear_elastic");
    CHECK(c.materials[0].density == 2000.0);
    CHECK(c.material_index("soil") == 0);
    CHECK(c.material_index("rock") == -1);
    REQUIRE(c.bodies.size() == 1);
    // a rectangle is stored as its 4 corners, counter-clockwise from min
    REQUIRE(c.bodies[0].polygon.size() == 4);
    CHECK(c.bodies[0].polygon[0] == Vec{0.0, 0.0});
    CHECK(c.bodies[0].polygon[1] == Vec{1.0, 0.0});
    CHECK(c.bodies[0].polygon[2] == Vec{1.0, 0.5});
    CHECK(c.bodies[0].polygon[3] == Vec{0.0, 0.5});
    CHECK(c.boundaries.empty());
    CHECK(c.output.snapshot_interval == 0.0);
    CHECK(c.post.thresholds == std::vector<double>{0.1, 0.2, 0.3, 0.4});
    CHECK(c.initial.stress == "zero");
}

TEST_CASE("config: a misspelt key is an InputError naming its full path and the near name") {
    struct Typo {
        const char *from, *to, *path, *near;
    };
    const Typo typos[] = {
        {"spacing = 0.1", "spacing = 0.1\nh_facter = 1.3", "discretisation.h_facter", "h_factor"},
        {"poisson_ratio = 0.3", "poisson_ratio = 0.3\nyoungs_modulus = 1.0",
         "materials.soil.youngs_modulus", "young_modulus"},
        {"duration = 0.02", "duration = 0.02\ndampng = 1.0", "stages[0].dampng", "damping"},
        {"min = [0.0, 0.0]", "min = [0.0, 0.0]\nmaterail = \"soil\"", "bodies.block.materail",
         "material"},
    };
    for (const auto& t : typos) {
        const std::string msg = error_of(with(kMinimal, t.from, t.to));
        INFO(msg);
        CHECK(msg.rfind("small.toml:", 0) == 0);  // the source, then line:column
        CHECK(msg.find(t.path) != std::string::npos);
        CHECK(msg.find(std::string("did you mean '") + t.near + "'") != std::string::npos);
    }
}

TEST_CASE("config: missing and out-of-range values name the key") {
    CHECK(error_of(with(kMinimal, "spacing = 0.1", "")).find("discretisation.spacing") !=
          std::string::npos);
    CHECK(
        error_of(with(kMinimal, "duration = 0.02", "duration = -1.0")).find("stages[0].duration") !=
        std::string::npos);
    CHECK(error_of(with(kMinimal, "material = \"soil\"", "material = \"sol\""))
              .find("did you mean 'soil'") != std::string::npos);
    CHECK(error_of(with(kMinimal, "spacing = 0.1", "spacing = 0.1\nkernel = \"gauss\""))
              .find("discretisation.kernel") != std::string::npos);
    CHECK(
        error_of(std::string(kMinimal) + "[physics]\ngravity = [0.0]\n").find("physics.gravity") !=
        std::string::npos);  // kDim components
    // TOML syntax: the source, line and column
    CHECK(error_of("[discretisation\n").rfind("small.toml:1:", 0) == 0);
}

TEST_CASE("config: angles are given in degrees and stored in radians") {
    // Drucker-Prager's friction and dilatancy angles (declared "deg"): 30 deg = pi / 6 rad.
    const Case c =
        parse(with(with(kMinimal, "linear_elastic", "drucker_prager"), "poisson_ratio = 0.3",
                   "poisson_ratio = 0.3\nfriction_angle = 30.0\ndilatancy_angle = 10"));
    const ParamValues& p = c.materials[0].params.at("drucker_prager");
    CHECK(p.real("friction_angle") == doctest::Approx(std::numbers::pi / 6));
    CHECK(p.real("dilatancy_angle") == doctest::Approx(10 * std::numbers::pi / 180));
    CHECK(p.real("young_modulus") == 1.0e7);  // not an angle: as given

    // A generated slope at 45 degrees: the face rises as far as it runs (tan 45 = 1). Toe at
    // x = x0 + toe_length = 0.5 + 1 = 1.5, y = base = 0.25; crest at x = 1.5 + 2 / tan 45 = 3.5,
    // y = 0.25 + 2 = 2.25. Degrees taken as radians (45 rad) would put the crest elsewhere.
    const Case s = parse(with(kMinimal, "min = [0.0, 0.0]\nmax = [1.0, 0.5]",
                              "shape = \"slope\"\nheight = 2.0\nangle = 45.0\ncrest_length = 1.0\n"
                              "toe_length = 1.0\nbase_thickness = 0.25\nx0 = 0.5"));
    const auto& poly = s.bodies[0].polygon;
    auto has_vertex = [&](double x, double y) {
        for (const Vec& v : poly)
            if (std::abs(v[0] - x) < 1e-12 && std::abs(v[1] - y) < 1e-12) return true;
        return false;
    };
    CHECK(has_vertex(1.5, 0.25));  // toe
    CHECK(has_vertex(3.5, 2.25));  // crest
    CHECK(has_vertex(4.5, 2.25));  // end of the crest: 3.5 + crest_length 1
    CHECK(has_vertex(0.5, 0.0));   // x0 on the bottom
}

TEST_CASE("config: overrides replace values before validation, and bad ones name the key") {
    const Case c = parse(kMinimal, {{"discretisation.spacing", "0.05"},
                                    {"stages[0].damping", "\"critical\""},
                                    {"physics.gravity", "[0.0, 0.0]"}});
    CHECK(c.dx == 0.05);
    CHECK(c.stages[0].damping_critical);
    CHECK(c.gravity == Vec{0.0, 0.0});
    CHECK(error_of(kMinimal, {{"stages[3].duration", "1.0"}}).find("stages[3]") !=
          std::string::npos);
    CHECK(error_of(kMinimal, {{"discretisation.spacing", "-0.1"}}).find("discretisation.spacing") !=
          std::string::npos);
}

TEST_CASE("config: the resolved case parses to itself (every default written out)") {
    const Case c = parse(kMinimal);
    REQUIRE(!c.resolved_toml.empty());
    CHECK(c.resolved_toml.find("h_factor = 1.2") != std::string::npos);  // a default, written
    const Case again = parse(c.resolved_toml);
    CHECK(again.resolved_toml == c.resolved_toml);
    CHECK(again.dx == c.dx);
    CHECK(again.bodies[0].polygon == c.bodies[0].polygon);
}

// ---- the core schema (core/src/schema.cpp, `seisph describe`) -------------------------------

namespace {

// The schema section of a key path in a resolved case: "bodies.slope" -> "bodies.NAME",
// "stages[0].rayleigh" -> "stages[i].rayleigh".
std::string section_of(const std::vector<std::string>& path) {
    static const std::set<std::string> named = {"materials", "bodies", "boundaries",
                                                "ground_motions", "monitors"};
    std::string out;
    for (std::size_t i = 0; i < path.size(); ++i) {
        std::string part = path[i];
        if (i == 1 && named.count(path[0])) part = "NAME";
        out += (out.empty() || part.front() == '[' ? "" : ".") + part;
    }
    return out;
}

bool declared(const std::string& section, const std::string& name) {
    for (const auto& s : schema::sections())
        if (s.path == section)
            for (const auto& k : s.keys)
                if (k.spec.name == name) return true;
    return false;
}

}  // namespace

TEST_CASE("schema: every key the parser writes for a shipped case is declared in the schema") {
    // resolved.toml is the parser's own account of what it read (every default written out).
    // Each of its keys must be a declared core key, or a parameter of the plugin the table
    // names (materials' model, boundaries' and ground motions' type), or one of the sections
    // keyed by a name (a stage's models, the published PGA references).
    Registry registry;
    test::use_build_plugins(registry);
    int cases = 0, keys = 0;
    for (const auto& e :
         std::filesystem::recursive_directory_iterator(test::source_dir() / "configs")) {
        if (e.path().extension() != ".toml" ||
            e.path().string().find("/studies/") != std::string::npos)
            continue;
        Case c;
        try {
            c = load_case(e.path(), {}, registry);
        } catch (const DimensionError&) {
            continue;  // the 3D cases: the 3D core's (verification3d_tests parse them)
        }
        ++cases;
        const toml::table t = toml::parse(c.resolved_toml);
        std::function<void(const toml::table&, std::vector<std::string>)> walk =
            [&](const toml::table& tab, std::vector<std::string> path) {
                for (const auto& [k, node] : tab) {
                    const std::string name(k.str());
                    auto sub = path;
                    sub.push_back(name);
                    if (path.empty() && name == "stages") {
                        const auto* arr = node.as_array();
                        REQUIRE(arr);
                        for (const auto& st : *arr) walk(*st.as_table(), {"stages", "[i]"});
                        continue;
                    }
                    const bool by_name = (path.size() == 1 &&
                                          (path[0] == "materials" || path[0] == "bodies" ||
                                           path[0] == "boundaries" || path[0] == "ground_motions" ||
                                           path[0] == "monitors"));
                    if (by_name) {  // [bodies.slope]: its keys are the section's
                        walk(*node.as_table(), sub);
                        continue;
                    }
                    const std::string section = section_of(path);
                    if (section == "stages[i].models" ||
                        section == "post.pga_amplification_reference")
                        continue;  // keys named by the case (a material, a monitor)
                    if (node.is_table() && !declared(section, name)) {
                        walk(*node.as_table(), sub);
                        continue;
                    }
                    ++keys;
                    if (declared(section, name)) continue;
                    // a plugin's parameter: the table's model or type names the plugin
                    bool plugin = false;
                    if (path.size() == 2) {
                        const auto* owner = t.at_path(path[0] + "." + path[1]).as_table();
                        const auto* plug =
                            owner ? owner->get(path[0] == "materials" ? "model" : "type") : nullptr;
                        if (plug && plug->is_string())
                            for (const auto& p :
                                 registry.describe(*plug->value<std::string>()).params)
                                plugin = plugin || p.name == name;
                    }
                    INFO(e.path().string() << ": [" << section << "] " << name);
                    CHECK(plugin);
                }
            };
        walk(t, {});
    }
    CHECK(cases >= 30);
    CHECK(keys > 1000);
}

TEST_CASE("schema: a declared key is found under its condition, an undeclared one is refused") {
    CHECK(schema::key("discretisation", "spacing").unit == "m");
    CHECK(schema::key("stages[i]", "damping", "a number").type == ParamType::real);
    CHECK(schema::key("stages[i]", "damping", "a word").type == ParamType::string);
    CHECK_THROWS_AS(schema::key("stages[i]", "damping"), std::logic_error);
    CHECK_THROWS_AS(schema::key("discretisation", "spacin"), std::logic_error);
    CHECK_THROWS_AS(schema::section_specs("stages[i]"), std::logic_error);  // conditional keys
    // Each section once, each unconditional key once in its section.
    std::set<std::string> paths;
    for (const auto& s : schema::sections()) {
        CHECK(paths.insert(s.path).second);
        std::set<std::string> names;
        for (const auto& k : s.keys) {
            INFO(s.path << "." << k.spec.name);
            CHECK(!k.spec.doc.empty());
            if (k.when.empty()) CHECK(names.insert(k.spec.name).second);
        }
    }
}

TEST_CASE("schema: README's key reference is `seisph describe --markdown`") {
    const std::string readme = test::read_file(test::source_dir() / "README.md");
    const std::string begin = "<!-- seisph describe --markdown: begin -->\n";
    const std::string end = "<!-- seisph describe --markdown: end -->";
    const auto b = readme.find(begin), e = readme.find(end);
    REQUIRE(b != std::string::npos);
    REQUIRE(e != std::string::npos);
    const std::string block = readme.substr(b + begin.size(), e - b - begin.size());
    INFO("README.md's block differs from the schema: `make readme-keys` regenerates it");
    CHECK(block == "\n" + schema::describe_markdown() + "\n");
}
