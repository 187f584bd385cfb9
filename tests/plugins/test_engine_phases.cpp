// The step's phase list (Engine::step_phases): what step() runs and `seisph check`'s plan prints
// are one list; eq. 11 reaches the engine through the fixity plugin's declared pair modifier.
#include <doctest/doctest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

#include "../test_util.hpp"
#include "seisph/engine.hpp"
#include "seisph/errors.hpp"
#include "seisph/registry.hpp"

using namespace seisph;

namespace {

bool has(const std::vector<StepPhase>& ph, StepPhase p) {
    return std::find(ph.begin(), ph.end(), p) != ph.end();
}
std::ptrdiff_t at(const std::vector<StepPhase>& ph, StepPhase p) {
    return std::find(ph.begin(), ph.end(), p) - ph.begin();
}
// The numbered lines of stage s's list in the plan ("  1. ...", "  2. ...").
std::vector<std::string> plan_steps(const std::string& plan, int s) {
    std::istringstream in(plan);
    std::vector<std::string> out;
    std::string line;
    int stage = 0;
    while (std::getline(in, line)) {
        if (line.rfind("stage ", 0) == 0) ++stage;
        if (stage == s + 1 && line.size() > 4 && line[0] == ' ' && line[1] == ' ' &&
            std::isdigit(static_cast<unsigned char>(line[2])) &&
            line.find(". ") != std::string::npos)
            out.push_back(line);
    }
    return out;
}

}  // namespace

TEST_CASE("the plan prints the phases the step runs, from one list") {
    Registry r;
    test::use_build_plugins(r);
    const Case c = load_case(test::source_dir() / "configs/demo/slope_shaken.toml", {}, r);
    Engine e(c, r);
    const std::string plan = e.plan();
    for (int s = 0; s < static_cast<int>(c.stages.size()); ++s) {
        const auto ph = e.step_phases(s);
        const auto lines = plan_steps(plan, s);
        INFO("stage " << s << "\n" << plan);
        REQUIRE(lines.size() == ph.size());
        for (std::size_t k = 0; k < ph.size(); ++k)
            CHECK(lines[k].find(std::to_string(k + 1) + ". ") == 2);
        // fixity (pre_interaction, after_kick, post_integration) and free_field are in the list
        CHECK(has(ph, StepPhase::boundaries_pre));
        CHECK(has(ph, StepPhase::boundaries_after_kick));
        CHECK(has(ph, StepPhase::boundaries_post));
        CHECK(has(ph, StepPhase::artificial_stress));  // Drucker-Prager asks for it ("auto")
        CHECK(!has(ph, StepPhase::viscous_stress));    // no Rayleigh damping in this case
        CHECK(!has(ph, StepPhase::gradient_correction));
        // the order of symplectic Euler: forces, kick, rates, stress, drift
        CHECK(at(ph, StepPhase::boundaries_pre) < at(ph, StepPhase::forces));
        CHECK(at(ph, StepPhase::artificial_stress) < at(ph, StepPhase::forces));
        CHECK(at(ph, StepPhase::forces) < at(ph, StepPhase::kick));
        CHECK(at(ph, StepPhase::kick) < at(ph, StepPhase::boundaries_after_kick));
        CHECK(at(ph, StepPhase::boundaries_after_kick) < at(ph, StepPhase::rates));
        CHECK(at(ph, StepPhase::rates) < at(ph, StepPhase::stress));
        CHECK(at(ph, StepPhase::stress) < at(ph, StepPhase::drift));
        CHECK(at(ph, StepPhase::drift) < at(ph, StepPhase::boundaries_post));
    }
    // the fixity plugin declares eq. 11 (Boundary::pair_modifier); the engine says who did
    CHECK(plan.find("eq. 11 boundary velocity on (declared by base (fixity))") !=
          std::string::npos);
}

TEST_CASE("Rayleigh damping adds the viscous stress around the forces, only in its stage") {
    Registry r;
    test::use_build_plugins(r);
    const Case c = load_case(test::source_dir() / "configs/verification/shear_column_damped.toml",
                             {{"verification.kind", "none"}}, r);
    Engine e(c, r);
    const auto ph = e.step_phases(0);
    REQUIRE(has(ph, StepPhase::viscous_stress));
    REQUIRE(has(ph, StepPhase::restore_stress));
    CHECK(at(ph, StepPhase::viscous_stress) < at(ph, StepPhase::forces));
    CHECK(at(ph, StepPhase::forces) < at(ph, StepPhase::restore_stress));
    CHECK(at(ph, StepPhase::restore_stress) < at(ph, StepPhase::kick));
    const std::string plan = e.plan();
    CHECK(plan.find("Rayleigh viscous stress added to sigma_n") != std::string::npos);
    // a step runs the list: the stress after it is the stored one (restore_stress ran), finite
    e.begin_stage(0);
    e.step();
    CHECK(e.stats().steps == 1);
}

TEST_CASE("without a boundary declaring eq. 11 the engine applies none") {
    Registry r;
    test::use_build_plugins(r);
    const Case c = load_case(test::source_dir() / "configs/verification/geostatic.toml", {}, r);
    Engine e(c, r);
    const std::string plan = e.plan();
    CHECK(plan.find("eq. 11 boundary velocity off (no boundary declares it)") != std::string::npos);
    CHECK(e.particles().find(field::beta_max) < 0);
    const auto ph = e.step_phases(0);
    CHECK(!has(ph, StepPhase::boundaries_post));  // rigid_wall does not move: no such phase
    CHECK(has(ph, StepPhase::boundaries_pre));
}

namespace {

// A base boundary registered from the test (no library): one row of particles under the block
// of tests/data/tiny.toml, with eq. 11's fields registered; `mode` says what it declares:
// "none" (fields, no declaration), "eq11" (declared), "bad" (declared without a normal field).
class TestBase final : public Boundary {
  public:
    explicit TestBase(const ParamValues& p) : mode_(p.string("mode")) {}
    unsigned phases() const override { return 0; }
    void bind(ParticleStore& ps) override {
        beta_ = ps.add_field(field::beta_max, 1);
        depth_ = ps.add_field(field::wall_distance, 1);
        if (mode_ != "bad") normal_ = ps.add_field(field::normal, kDim);
    }
    void generate(ParticleStore& ps, const SceneInfo& scene, std::uint16_t group) override {
        for (int k = -2; k <= 11; ++k) {
            const std::size_t i =
                add_boundary_particle(ps, Kind::fixity, group,
                                      Vec{(k + 0.5) * scene.dx, -0.5 * scene.dx}, 2000.0, scene.dx);
            ps.data(beta_)[i] = 1.5, ps.data(depth_)[i] = 0.5 * scene.dx;
            if (normal_ >= 0) ps.data(normal_, 1)[i] = 1.0;
        }
    }
    PairModifier pair_modifier() const override {
        PairModifier m;
        if (mode_ == "none") return m;
        m.type = PairModifier::Type::eq11_virtual_velocity;
        m.beta_max = beta_, m.wall_distance = depth_, m.normal = normal_;
        return m;
    }

  private:
    std::string mode_;
    FieldId beta_ = -1, depth_ = -1, normal_ = -1;
};

Case tiny_on_test_base(Registry& r, const std::string& mode) {
    test::use_build_plugins(r);
    if (!r.has("test_base"))
        r.add_boundary("test_base", "a test's base declaring eq. 11 or not",
                       {string_param("mode", std::string("none"), {"none", "eq11", "bad"},
                                     "what pair modifier it declares")},
                       [](const ParamValues& p) { return std::make_unique<TestBase>(p); });
    return load_case(test::source_dir() / "tests/data/tiny.toml",
                     {{"boundaries.box.type", "test_base"}, {"boundaries.box.mode", mode}}, r);
}

}  // namespace

TEST_CASE("eq. 11 acts where a boundary declares it, not where its fields merely exist") {
    std::vector<double> L[2];
    for (const std::string mode : {"none", "eq11"}) {
        Registry r;
        const Case c = tiny_on_test_base(r, mode);
        Engine e(c, r);
        const std::string plan = e.plan();
        INFO(mode << "\n" << plan);
        CHECK(e.particles().find(field::beta_max) >= 0);  // the fields are there in both
        if (mode == "none")
            CHECK(plan.find("eq. 11 boundary velocity off") != std::string::npos);
        else
            CHECK(plan.find("eq. 11 boundary velocity on (declared by box (test_base))") !=
                  std::string::npos);
        e.begin_stage(0);
        for (int k = 0; k < 3; ++k) e.step();  // gravity: the soil moves against the base
        const ParticleStore& ps = e.particles();
        const FieldId fl = ps.require(field::velgrad);
        for (std::size_t i = 0; i < ps.owned(); ++i)
            if (ps.kind[i] == Kind::soil) L[mode == "eq11"].push_back(ps.data(fl, 3)[i]);
    }
    REQUIRE(L[0].size() == L[1].size());
    double most = 0;
    for (std::size_t k = 0; k < L[0].size(); ++k)
        most = std::max(most, std::abs(L[1][k] - L[0][k]));
    MESSAGE("largest change of L_yy from eq. 11 after 3 steps: " << most << " 1/s");
    CHECK(most > 0.0);  // beta scales the soil-base pairs' velocity difference
}

TEST_CASE("a boundary declaring eq. 11 without its fields is a plugin error") {
    Registry r;
    const Case c = tiny_on_test_base(r, "bad");
    CHECK_THROWS_WITH_AS(Engine(c, r), doctest::Contains("declares the eq. 11 pair modifier"),
                         PluginError);
}
