// Cell-list neighbour search against brute force on random particles.
#include <doctest/doctest.h>

#include <algorithm>
#include <random>
#include <set>

#include "seisph/neighbours.hpp"

using namespace seisph;

namespace {
ParticleStore random_cloud(std::size_t n, double size, unsigned seed) {
    ParticleStore ps;
    const FieldId fp = ps.add_field(field::pos, kDim);
    const FieldId fv = ps.add_field("tag");
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, size);
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t k = ps.append(Kind::soil, 0, 0);
        for (int d = 0; d < kDim; ++d) ps.data(fp, d)[k] = u(rng);
        ps.data(fv)[k] = static_cast<double>(i) * 10.0;
    }
    return ps;
}

// Neighbour sets keyed by original id, independent of the ordering.
std::vector<std::set<std::uint32_t>> by_id(const ParticleStore& ps, const NeighbourList& nl) {
    std::vector<std::set<std::uint32_t>> s(ps.size());
    for (std::size_t i = 0; i < ps.size(); ++i)
        for (auto j : nl.of(i)) s[ps.id[i]].insert(ps.id[j]);
    return s;
}
}  // namespace

TEST_CASE("cell lists find exactly the brute-force neighbours") {
    for (unsigned seed : {1u, 2u, 3u}) {
        ParticleStore ps = random_cloud(1500, 2.0, seed);
        const double radius = 0.17, skin = 0.03;
        NeighbourSearch ns(radius, skin);
        CHECK(ns.needs_rebuild(ps));
        ns.rebuild(ps);
        const auto got = by_id(ps, ns.list());
        const auto want = by_id(ps, brute_force_neighbours(ps, radius + skin));
        CHECK(got == want);
        CHECK(!ns.needs_rebuild(ps));
    }
}

TEST_CASE("reordering moves every field with its particle") {
    ParticleStore ps = random_cloud(500, 1.0, 7);
    NeighbourSearch ns(0.1, 0.01);
    ns.rebuild(ps);
    const FieldId tag = ps.require("tag");
    for (std::size_t i = 0; i < ps.size(); ++i)
        CHECK(ps.data(tag)[i] == doctest::Approx(ps.id[i] * 10.0));
    // Sorted by cell: consecutive particles are mostly close in space.
    const FieldId fp = ps.require(field::pos);
    double mean_gap = 0;
    for (std::size_t i = 1; i < ps.size(); ++i)
        mean_gap += std::abs(ps.data(fp, 1)[i] - ps.data(fp, 1)[i - 1]);
    CHECK(mean_gap / ps.size() < 0.2);
}

TEST_CASE("lists are rebuilt only after a particle moves more than half the skin") {
    ParticleStore ps = random_cloud(200, 1.0, 9);
    NeighbourSearch ns(0.1, 0.02);
    ns.rebuild(ps);
    const FieldId fp = ps.require(field::pos);
    ps.data(fp, 0)[5] += 0.009;
    CHECK(!ns.needs_rebuild(ps));
    ps.data(fp, 0)[5] += 0.002;
    CHECK(ns.needs_rebuild(ps));
}
