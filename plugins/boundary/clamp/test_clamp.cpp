// clamp through the loader: it adopts the soil in its box, holds it, and makes no particles.
#include <doctest/doctest.h>

#include "../../../tests/test_util.hpp"
#include "seisph/errors.hpp"
#include "seisph/neighbours.hpp"
#include "seisph/registry.hpp"
#include "seisph/wall.hpp"

using namespace seisph;

namespace {
ParamValues clamp_params(std::vector<double> lo, std::vector<double> hi) {
    ParamValues p;
    p.set("min", std::move(lo));
    p.set("max", std::move(hi));
    return p;
}
}  // namespace

TEST_CASE(
    "clamp adopts the soil in its box, holds it at rest where it started, and leaves the rest") {
    Registry r;
    test::use_build_plugins(r);
    auto clamp = r.make_boundary("clamp", clamp_params({-0.3, -1.0}, {0.0, 1.0}));
    ParticleStore ps;
    for (const char* f : {field::pos, field::pos0, field::vel}) ps.add_field(f, kDim);
    ps.add_field(field::rho);
    ps.add_field(field::mass);
    ps.add_field(field::stress, kStressComponents);
    clamp->bind(ps);
    const double dx = 0.1;
    for (int j = 0; j < 4; ++j)  // a 1.0 x 0.4 strip from x = -0.3: 3 columns inside the box
        for (int i = 0; i < 10; ++i)
            add_boundary_particle(ps, Kind::soil, 0, {-0.3 + (i + 0.5) * dx, (j + 0.5) * dx}, 1000,
                                  dx);
    const FieldId fx = ps.require(field::pos), f0 = ps.require(field::pos0),
                  fv = ps.require(field::vel);
    for (std::size_t i = 0; i < ps.size(); ++i)
        for (int d = 0; d < kDim; ++d)
            ps.data(f0, d)[i] = ps.data(fx, d)[i], ps.data(fv, d)[i] = 0.5;
    const std::size_t before = ps.size();
    BodyInfo body{"strip", {-0.3, 0}, {0.7, 0.4}, 1000, 0, {}, {}, {}};
    SceneInfo scene{dx, 0.13, 0.26, {0, 0}, std::span<const BodyInfo>(&body, 1)};
    clamp->generate(ps, scene, 7);
    CHECK(ps.size() == before);     // no particles of its own
    NeighbourSearch ns(0.26, 0.0);  // (sorts the store by cell)
    ns.rebuild(ps);
    std::vector<std::uint32_t> own;
    for (std::size_t i = 0; i < ps.size(); ++i) {
        CHECK(ps.kind[i] == Kind::soil);  // still soil: stressed by the model like the body
        if (ps.group[i] == 7) {
            own.push_back(static_cast<std::uint32_t>(i));
            CHECK(ps.data(fx, 0)[i] < 0.0);
        } else {
            CHECK(ps.data(fx, 0)[i] > 0.0);
        }
    }
    CHECK(own.size() == 12);
    CHECK(clamp->describe().find("12 soil particles") != std::string::npos);
    CHECK((clamp->phases() & kPhasePreInteraction) == 0);
    // a step: the kick gave everyone velocity, the drift moved everyone
    const Kernel K(KernelType::cubic_spline, 0.13);
    const BoundaryStep st{ps, ns.list(), K, own, 0.0, 1e-3, {0, 0}, nullptr};
    clamp->after_kick(st);
    for (std::size_t i = 0; i < ps.size(); ++i) ps.data(fx, 0)[i] += 0.01;
    clamp->post_integration(st);
    for (std::size_t i = 0; i < ps.size(); ++i) {
        const bool held = ps.group[i] == 7;
        CHECK(ps.data(fv, 0)[i] == (held ? 0.0 : 0.5));
        CHECK(ps.data(fv, 1)[i] == (held ? 0.0 : 0.5));
        CHECK(ps.data(fx, 0)[i] == doctest::Approx(ps.data(f0, 0)[i] + (held ? 0.0 : 0.01)));
    }
}

TEST_CASE("clamp: a box without soil, or an inverted one, is an input error") {
    Registry r;
    test::use_build_plugins(r);
    CHECK_THROWS_AS(r.make_boundary("clamp", clamp_params({0.0, 0.0}, {-1.0, 1.0})), InputError);
    auto clamp = r.make_boundary("clamp", clamp_params({5.0, 5.0}, {6.0, 6.0}));
    ParticleStore ps;
    for (const char* f : {field::pos, field::pos0, field::vel}) ps.add_field(f, kDim);
    ps.add_field(field::rho);
    ps.add_field(field::mass);
    add_boundary_particle(ps, Kind::soil, 0, {0.05, 0.05}, 1000, 0.1);
    BodyInfo body{"b", {0, 0}, {0.1, 0.1}, 1000, 0, {}, {}, {}};
    SceneInfo scene{0.1, 0.13, 0.26, {0, 0}, std::span<const BodyInfo>(&body, 1)};
    CHECK_THROWS_WITH_AS(clamp->generate(ps, scene, 1), doctest::Contains("no soil particle"),
                         InputError);
}
