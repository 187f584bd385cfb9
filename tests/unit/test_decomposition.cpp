// Domain decomposition (seisph/decomposition.hpp): RCB, ghosts, migration, rebalance.
#include <doctest/doctest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <set>
#include <stdexcept>
#include <vector>

#include "seisph/decomposition.hpp"

using namespace seisph::decomp;

namespace {

// A point set owning its columns.
template <class T>
struct Cloud {
    int dim = 0;
    std::vector<T> c[3];
    std::vector<T> w;
    Points<T> view() const {
        Points<T> p;
        p.dim = dim;
        p.n = c[0].size();
        for (int d = 0; d < dim; ++d) p.x[d] = c[d].data();
        p.weight = w.empty() ? nullptr : w.data();
        return p;
    }
    std::size_t n() const { return c[0].size(); }
    void add(double x, double y = 0, double z = 0) {
        const double v[3] = {x, y, z};
        for (int d = 0; d < dim; ++d) c[d].push_back(static_cast<T>(v[d]));
    }
};

template <class T = double>
Cloud<T> lattice(int nx, int ny, int nz = 1, double dx = 1.0, double jitter = 0.0,
                 unsigned seed = 1) {
    Cloud<T> cl;
    cl.dim = nz > 1 ? 3 : 2;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-jitter, jitter);
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                const double x = i * dx + (jitter > 0 ? u(rng) : 0.0);
                const double y = j * dx + (jitter > 0 ? u(rng) : 0.0);
                const double z = k * dx + (jitter > 0 ? u(rng) : 0.0);
                cl.add(x, y, z);
            }
    return cl;
}

template <class T>
void check_partition(const Cloud<T>& cl, const Decomposition& d, int parts) {
    REQUIRE(d.parts == parts);
    REQUIRE(d.owner.size() == cl.n());
    std::vector<std::uint64_t> count(parts, 0);
    for (const auto o : d.owner) {
        REQUIRE(o >= 0);
        REQUIRE(o < parts);
        ++count[o];
    }
    CHECK(count == d.count);
    for (int p = 0; p < parts; ++p) CHECK(d.count[p] >= 1);
    // every point lies in its part's box
    for (std::size_t i = 0; i < cl.n(); ++i)
        for (int a = 0; a < cl.dim; ++a) {
            const Box& b = d.box[d.owner[i]];
            REQUIRE(cl.c[a][i] >= b.lo[a]);
            REQUIRE(cl.c[a][i] <= b.hi[a]);
        }
}

// Brute force: for each part, the points of other parts strictly within w of one of its own.
template <class T>
std::vector<std::set<std::uint32_t>> brute_ghosts(const Cloud<T>& cl, const Decomposition& d,
                                                  double w) {
    std::vector<std::set<std::uint32_t>> g(d.parts);
    const std::size_t n = cl.n();
    for (std::size_t q = 0; q < n; ++q)
        for (std::size_t i = 0; i < n; ++i) {
            if (d.owner[i] == d.owner[q]) continue;
            double r2 = 0;
            for (int a = 0; a < cl.dim; ++a) {
                const double dx = static_cast<double>(cl.c[a][q]) - static_cast<double>(cl.c[a][i]);
                r2 += dx * dx;
            }
            if (r2 < w * w) g[d.owner[i]].insert(static_cast<std::uint32_t>(q));
        }
    return g;
}

template <class T>
void check_halo_against_brute_force(const Cloud<T>& cl, const Decomposition& d, double w) {
    const Halo h = halo(cl.view(), d, w);
    const auto g = brute_ghosts(cl, d, w);
    std::map<std::pair<int, int>, std::uint64_t> pairs;
    std::size_t total = 0;
    for (int p = 0; p < d.parts; ++p) {
        const auto got = h.ghosts_of(p);
        CHECK(std::is_sorted(got.begin(), got.end()));
        const std::vector<std::uint32_t> want(g[p].begin(), g[p].end());
        CHECK(std::vector<std::uint32_t>(got.begin(), got.end()) == want);
        for (const auto q : want) ++pairs[{d.owner[q], p}];
        total += want.size();
    }
    CHECK(total > 0);
    REQUIRE(h.messages.size() == pairs.size());
    std::size_t k = 0;
    for (const auto& [key, count] : pairs) {
        CHECK(h.messages[k].from == key.first);
        CHECK(h.messages[k].to == key.second);
        CHECK(h.messages[k].count == count);
        ++k;
    }
}

}  // namespace

TEST_CASE("rcb: a 2D lattice into 2, 3, 4 and 7 parts, counts equal within one lattice row") {
    const int nx = 60, ny = 40;
    const auto cl = lattice(nx, ny);
    RcbOptions planes;
    planes.plane_tolerance = 1.0;  // a plane between lattice lines wherever one exists
    for (const int parts : {2, 3, 4, 7}) {
        CAPTURE(parts);
        const Decomposition d = rcb(cl.view(), parts, planes);
        check_partition(cl, d, parts);
        const auto [mn, mx] = std::minmax_element(d.count.begin(), d.count.end());
        CHECK(*mx - *mn <= static_cast<std::uint64_t>(ny));  // one column of the lattice
        CHECK(d.cuts_by_index == 0);                         // every cut between lattice lines
        CHECK(d.imbalance() <= 1.0 + double(ny) / (double(nx * ny) / parts));
        // the cuts reproduce the assignment
        for (std::size_t i = 0; i < cl.n(); ++i) {
            const double x[2] = {cl.c[0][i], cl.c[1][i]};
            REQUIRE(d.owner_of(x) == d.owner[i]);
        }
        // tight boxes of different parts do not overlap (the regions are separated by planes)
        for (int a = 0; a < parts; ++a)
            for (int b = a + 1; b < parts; ++b) {
                bool apart = false;
                for (int k = 0; k < 2; ++k)
                    apart =
                        apart || d.box[a].hi[k] < d.box[b].lo[k] || d.box[b].hi[k] < d.box[a].lo[k];
                CHECK(apart);
            }
    }
    // 2 and 4 parts of 60 x 40: exact halves and quarters
    CHECK(rcb(cl.view(), 2, planes).count == std::vector<std::uint64_t>{1200, 1200});
    CHECK(rcb(cl.view(), 4, planes).count == std::vector<std::uint64_t>{600, 600, 600, 600});
}

TEST_CASE("rcb: at the exact median (plane_tolerance 0) lattice counts are equal to one point") {
    const auto cl = lattice(60, 40);
    RcbOptions exact;
    exact.plane_tolerance = 0.0;
    for (const int parts : {3, 7, 11}) {
        CAPTURE(parts);
        for (const Decomposition& d : {rcb(cl.view(), parts, exact), rcb(cl.view(), parts)}) {
            check_partition(cl, d, parts);
            const auto [mn, mx] = std::minmax_element(d.count.begin(), d.count.end());
            CHECK(*mx - *mn <= 1);  // the default tolerance (0.1 %) is below a column here
            // 3 parts: 800 points each, 20 whole columns; 7 and 11 cut through columns
            CHECK((parts == 3 ? d.cuts_by_index == 0 : d.cuts_by_index > 0));
            // with the point index, the cuts reproduce the assignment exactly
            for (std::size_t i = 0; i < cl.n(); ++i) {
                const double x[2] = {cl.c[0][i], cl.c[1][i]};
                REQUIRE(d.owner_of(x, static_cast<std::uint32_t>(i)) == d.owner[i]);
            }
        }
    }
}

TEST_CASE("rcb: the first cut lies across the longest extent, at the proportional median") {
    const auto cl = lattice(30, 90);  // longest in y
    const Decomposition d = rcb(cl.view(), 3);
    CHECK(d.tree[0].dim == 1);
    CHECK(d.tree[0].left_parts == 1);
    CHECK(d.tree[0].cut == doctest::Approx(30.0));  // rows 0..29 left: 900 of 2700
    CHECK(d.count == std::vector<std::uint64_t>{900, 900, 900});
}

TEST_CASE("rcb: a 3D lattice (float and double) into 3, 5 and 7 parts") {
    const auto cd = lattice<double>(20, 15, 10);
    const auto cf = lattice<float>(20, 15, 10);
    for (const int parts : {3, 5, 7}) {
        CAPTURE(parts);
        RcbOptions planes;
        planes.plane_tolerance = 1.0;
        const Decomposition d = rcb(cd.view(), parts, planes);
        const Decomposition f = rcb(cf.view(), parts, planes);
        check_partition(cd, d, parts);
        CHECK(d.owner == f.owner);  // integer lattice: float and double coordinates agree
        const auto [mn, mx] = std::minmax_element(d.count.begin(), d.count.end());
        CHECK(*mx - *mn <= 20u * 15u);  // at most one lattice plane
        CHECK(d.cuts_by_index == 0);
        for (std::size_t i = 0; i < cd.n(); ++i) {
            const double x[3] = {cd.c[0][i], cd.c[1][i], cd.c[2][i]};
            REQUIRE(d.owner_of(x) == d.owner[i]);
        }
    }
}

TEST_CASE("rcb: weights are respected") {
    // 100 points on a line, weight 3 on x < 50 and 1 beyond: half the weight (100) lies at
    // x < 33.3, not at the middle.
    Cloud<double> cl;
    cl.dim = 1;
    for (int i = 0; i < 100; ++i) cl.add(i), cl.w.push_back(i < 50 ? 3.0 : 1.0);
    const Decomposition d = rcb(cl.view(), 2);
    CHECK(d.count[0] == 33);  // 99 of 200 left, 101 right (34 left would be 102 / 98)
    CHECK(d.weight[0] == 99.0);
    CHECK(d.weight[1] == 101.0);
    CHECK(d.imbalance() == doctest::Approx(1.01));

    // a 2D lattice whose left half weighs 4: four parts of equal weight, not of equal count
    auto l = lattice(40, 10);
    for (std::size_t i = 0; i < l.n(); ++i) l.w.push_back(l.c[0][i] < 20 ? 4.0 : 1.0);
    const Decomposition q = rcb(l.view(), 4);
    check_partition(l, q, 4);
    const double mean = (200 * 4.0 + 200 * 1.0) / 4;
    for (int p = 0; p < 4; ++p) CHECK(std::abs(q.weight[p] - mean) <= 4.0 * 10);  // one column
    CHECK(*std::max_element(q.count.begin(), q.count.end()) >= 150);  // light parts are large
    const auto pw = part_weights(q.owner, std::vector<double>(l.w.begin(), l.w.end()).data(), 4);
    CHECK(pw == q.weight);
}

TEST_CASE("rcb: all points at one place are split by index, cleanly") {
    Cloud<double> cl;
    cl.dim = 3;
    for (int i = 0; i < 10; ++i) cl.add(1.5, -2.0, 7.0);
    const Decomposition d = rcb(cl.view(), 3);
    check_partition(cl, d, 3);
    CHECK(d.cuts_by_index == 2);
    const auto [mn, mx] = std::minmax_element(d.count.begin(), d.count.end());
    CHECK(*mx - *mn <= 1);
    for (std::uint32_t i = 0; i < 10; ++i) {
        const double x[3] = {1.5, -2.0, 7.0};
        CHECK(d.owner_of(x, i) == d.owner[i]);
    }
    // every point sees every other within any positive width: each is a ghost of both other parts
    const Halo h = halo(cl.view(), d, 0.1);
    for (int p = 0; p < 3; ++p) CHECK(h.ghosts(p) == 10 - d.count[p]);
    CHECK(h.messages.size() == 6);
    // one point per part is allowed; more parts than points is refused
    CHECK(rcb(cl.view(), 10).count == std::vector<std::uint64_t>(10, 1));
    CHECK_THROWS_AS(rcb(cl.view(), 11), std::invalid_argument);
    CHECK_THROWS_AS(rcb(cl.view(), 0), std::invalid_argument);
    Cloud<double> empty;
    empty.dim = 2;
    CHECK_THROWS_AS(rcb(empty.view(), 1), std::invalid_argument);
    cl.w.assign(10, 1.0);
    cl.w[4] = 0.0;
    CHECK_THROWS_AS(rcb(cl.view(), 2), std::invalid_argument);
    CHECK_THROWS_AS(halo(cl.view(), d, 0.0), std::invalid_argument);
}

TEST_CASE("halo: the ghosts of a jittered 2D lattice are the brute-force set within w") {
    const auto cl = lattice(36, 22, 1, 0.1, 0.02, 7);
    for (const int parts : {2, 5, 7}) {
        CAPTURE(parts);
        const Decomposition d = rcb(cl.view(), parts);
        for (const double w : {0.1 * 2.52, 0.1 * 1.0, 0.45}) {
            CAPTURE(w);
            check_halo_against_brute_force(cl, d, w);
        }
    }
}

TEST_CASE("halo: the ghosts of a 3D lattice (exact spacing and jittered) are the brute-force set") {
    // On the exact lattice, w = 2 dx puts points at exactly w: r < w excludes them.
    const auto exact = lattice(14, 10, 8, 0.5);
    const Decomposition d = rcb(exact.view(), 6);
    check_halo_against_brute_force(exact, d, 1.0);
    check_halo_against_brute_force(exact, d, 1.26);
    const auto jit = lattice<float>(12, 11, 9, 0.1, 0.03, 3);
    const Decomposition j = rcb(jit.view(), 5);
    check_halo_against_brute_force(jit, j, 0.252);
}

TEST_CASE("halo: a part with no neighbour within w has no ghosts") {
    // two clusters 10 apart, 2 parts: one per cluster
    Cloud<double> cl;
    cl.dim = 2;
    for (int i = 0; i < 5; ++i)
        for (int j = 0; j < 5; ++j) cl.add(i, j), cl.add(100 + i, j);
    const Decomposition d = rcb(cl.view(), 2);
    const Halo h = halo(cl.view(), d, 3.0);
    CHECK(h.ghosts(0) == 0);
    CHECK(h.ghosts(1) == 0);
    CHECK(h.messages.empty());
    CHECK(halo(cl.view(), d, 96.5).ghosts(0) == 5);  // the facing column, within 96.5 of x = 4
}

TEST_CASE("rcb and halo: the same result on 1, 2 and 4 threads") {
    Cloud<float> cl;
    cl.dim = 3;
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (int i = 0; i < 120000; ++i) {
        const float x = u(rng), y = u(rng);
        cl.add(4 * x, 2 * y, u(rng) * (1 + x));  // a non-uniform density in z
    }
    const int before = omp_get_max_threads();
    std::vector<Decomposition> ds;
    std::vector<Halo> hs;
    for (const int t : {1, 2, 4}) {
        omp_set_num_threads(t);
        ds.push_back(rcb(cl.view(), 13));
        hs.push_back(halo(cl.view(), ds.back(), 0.05));
    }
    omp_set_num_threads(before);
    for (int k = 1; k < 3; ++k) {
        CHECK(ds[k].owner == ds[0].owner);
        CHECK(ds[k].weight == ds[0].weight);
        CHECK(hs[k].offset == hs[0].offset);
        CHECK(hs[k].index == hs[0].index);
    }
    CHECK(hs[0].index.size() > 0);
    const auto [mn, mx] = std::minmax_element(ds[0].count.begin(), ds[0].count.end());
    CHECK(*mx - *mn <= 1);  // random coordinates: no ties, counts equal to one point
}

TEST_CASE("migration_plan: the moves turn the old assignment into the new one") {
    auto cl = lattice(30, 20, 1, 1.0, 0.2, 5);
    const Decomposition a = rcb(cl.view(), 6);
    // shear the cloud, as a slope moving, and decompose again
    for (std::size_t i = 0; i < cl.n(); ++i) cl.c[0][i] += 0.4 * cl.c[1][i];
    const Decomposition b = rcb(cl.view(), 6);
    const Migration m = migration_plan(a.owner, b.owner, 6);
    std::vector<std::int32_t> now = a.owner;
    std::size_t changed = 0;
    for (std::size_t i = 0; i < cl.n(); ++i) changed += a.owner[i] != b.owner[i];
    CHECK(m.moved() == changed);
    CHECK(changed > 0);
    REQUIRE(m.offset.size() == m.messages.size() + 1);
    for (std::size_t k = 0; k < m.messages.size(); ++k) {
        const auto& msg = m.messages[k];
        CHECK(msg.from != msg.to);
        CHECK(msg.count == m.offset[k + 1] - m.offset[k]);
        if (k)
            CHECK((m.messages[k - 1].from < msg.from ||
                   (m.messages[k - 1].from == msg.from && m.messages[k - 1].to < msg.to)));
        for (std::uint64_t e = m.offset[k]; e < m.offset[k + 1]; ++e) {
            const auto i = m.index[e];
            CHECK(now[i] == msg.from);
            now[i] = msg.to;
            if (e > m.offset[k]) CHECK(m.index[e - 1] < i);
        }
    }
    CHECK(now == b.owner);
    CHECK(migration_plan(a.owner, a.owner, 6).moved() == 0);
    CHECK_THROWS_AS(migration_plan(a.owner, std::vector<std::int32_t>(3, 0), 6),
                    std::invalid_argument);
    std::vector<std::int32_t> bad = a.owner;
    bad[0] = 6;
    CHECK_THROWS_AS(migration_plan(a.owner, bad, 6), std::invalid_argument);
}

TEST_CASE("rebalance: imbalance of the current assignment against a threshold") {
    CHECK(imbalance(std::vector<double>{5, 5, 5, 5}) == 1.0);
    CHECK(imbalance(std::vector<double>{2, 1, 1, 0}) == 2.0);
    CHECK(needs_rebalance(std::vector<double>{2, 1, 1, 0}, 1.5));
    CHECK_FALSE(needs_rebalance(std::vector<double>{2, 1, 1, 0}, 2.5));
    CHECK_FALSE(needs_rebalance(std::vector<double>{5, 5, 5, 5}, 1.05));

    // Particles drift under fixed cuts: owner_of reassigns them, and the imbalance grows until
    // the criterion asks for a new decomposition, which restores the balance.
    auto cl = lattice(40, 20);
    const Decomposition d = rcb(cl.view(), 4);
    for (std::size_t i = 0; i < cl.n(); ++i)
        if (cl.c[0][i] < 20) cl.c[0][i] += 15.5;  // the left half crowds into the middle
    std::vector<std::int32_t> owner(cl.n());
    for (std::size_t i = 0; i < cl.n(); ++i) {
        const double x[2] = {cl.c[0][i], cl.c[1][i]};
        owner[i] = d.owner_of(x);
    }
    const auto w = part_weights(owner, nullptr, 4);
    CHECK(needs_rebalance(w, 1.1));
    const Decomposition e = rcb(cl.view(), 4);
    CHECK_FALSE(needs_rebalance(e.weight, 1.1));  // within one column of 20 (of 200 a part)
    CHECK(migration_plan(owner, e.owner, 4).moved() > 0);
}

TEST_CASE("rank_plan: what each rank sends is what the receiving rank's ghost slots expect") {
    const auto cl = lattice(24, 18, 1, 0.1, 0.02, 9);
    const Decomposition d = rcb(cl.view(), 5);
    const Halo h = halo(cl.view(), d, 0.25);
    std::vector<RankPlan> plans;
    for (int r = 0; r < 5; ++r) plans.push_back(rank_plan(h, d.owner, r));
    for (int r = 0; r < 5; ++r) {
        const RankPlan& rp = plans[r];
        CHECK(rp.owned == d.count[r]);
        CHECK(rp.size() == rp.owned + h.ghosts(r));
        for (std::size_t k = 0; k < rp.owned; ++k) CHECK(d.owner[rp.global[k]] == r);
        CHECK(std::is_sorted(rp.global.begin(), rp.global.begin() + rp.owned));
        // every receive matches the sender's send list, point for point and in order
        for (const auto& in : rp.recv) {
            const RankPlan& src = plans[in.rank];
            const auto it = std::find_if(src.send.begin(), src.send.end(),
                                         [&](const auto& p) { return p.rank == r; });
            REQUIRE(it != src.send.end());
            REQUIRE(it->local.size() == in.local.size());
            for (std::size_t k = 0; k < in.local.size(); ++k) {
                CHECK(in.local[k] >= rp.owned);
                CHECK(src.global[it->local[k]] == rp.global[in.local[k]]);
                CHECK(it->local[k] < src.owned);
            }
        }
        std::size_t sends = 0;
        for (const auto& m : h.messages) sends += m.from == r;
        CHECK(rp.send.size() == sends);
    }
    CHECK_THROWS_AS(rank_plan(h, d.owner, 5), std::invalid_argument);
}
