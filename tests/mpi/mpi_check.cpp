// Run under mpirun (tests/mpi/test_mpi.cpp starts it on 1, 2 and 4 ranks): the MPI layer
// against the serial answers. Every rank builds the same global point set (2D and 3D, a
// jittered lattice), decomposes it with decomp::rcb into one part per rank, keeps its own part
// and checks
//  - ghost exchange: after Comm::exchange every ghost slot holds its owner's values, and the
//    ghost set is decomp::halo's; Comm::halo_plan (the distributed ghost search, from each
//    rank's own particles only) gives rank_plan's plan of the replicated decomp::halo;
//  - Comm::rcb (the bisection across ranks) gives the tree of the same bisection on one rank
//    (MPI_COMM_SELF) with all the points, and balanced parts;
//  - migration: after moving the points and decomposing again, Comm::migrate leaves each rank
//    exactly the particles the new decomposition gives it, with their values, and the set as
//    a whole (ids, positions) unchanged;
//  - reductions: min (dt), any (health), sum (energy) equal the serial ones (min and any
//    exactly, the sum to rounding).
// Prints "mpi_check: N ranks: all checks passed" on rank 0 and exits 0, or names each failure
// and exits 1.
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <random>
#include <string>
#include <vector>

#include "seisph/decomposition.hpp"
#include "seisph/mpi_comm.hpp"

using namespace seisph;

namespace {

int failures = 0;
int my_rank = 0;

void expect(bool ok, const std::string& what) {
    if (!ok) {
        ++failures;
        std::fprintf(stderr, "mpi_check: rank %d: FAILED: %s\n", my_rank, what.c_str());
    }
}

// A value of column c of the particle with id q: distinct, exactly representable.
double value(int c, std::uint64_t q) {
    return 1000.0 * c + 0.25 * static_cast<double>(q) + std::sin(static_cast<double>(q + c));
}

struct Global {
    int dim;
    std::vector<double> x[3];
    std::size_t n() const { return x[0].size(); }
    decomp::Points<double> view() const {
        decomp::Points<double> p;
        p.dim = dim;
        p.n = n();
        for (int d = 0; d < dim; ++d) p.x[d] = x[d].data();
        return p;
    }
};

Global make(int dim, unsigned seed) {
    Global g;
    g.dim = dim;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-0.02, 0.02);
    const int nx = dim == 3 ? 18 : 70, ny = dim == 3 ? 12 : 40, nz = dim == 3 ? 10 : 1;
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                g.x[0].push_back(0.1 * i + u(rng));
                g.x[1].push_back(0.1 * j + u(rng));
                if (dim == 3) g.x[2].push_back(0.1 * k + u(rng));
            }
    return g;
}

void check_set(const mpi::Comm& comm, int dim) {
    const int P = comm.size(), me = comm.rank();
    const std::string tag = std::to_string(dim) + "D: ";
    Global g = make(dim, 17 + dim);
    const std::size_t n = g.n();
    const double w = 0.1 * 2.52;
    const decomp::Decomposition d = decomp::rcb(g.view(), P);
    const decomp::Halo h = decomp::halo(g.view(), d, w);
    const decomp::RankPlan plan = decomp::rank_plan(h, d.owner, me);

    // ---- ghost exchange: positions and two more columns, owners' values, ghosts poisoned
    const int nc = dim + 2;
    std::vector<std::vector<double>> col(nc, std::vector<double>(plan.size(), NAN));
    for (std::size_t k = 0; k < plan.owned; ++k) {
        const std::uint32_t q = plan.global[k];
        for (int a = 0; a < dim; ++a) col[a][k] = g.x[a][q];
        col[dim][k] = value(dim, q), col[dim + 1][k] = value(dim + 1, q);
    }
    std::vector<double*> ptr;
    for (auto& c : col) ptr.push_back(c.data());

    // ---- RCB across the ranks equals the same bisection on one rank with all the points
    {
        const std::vector<const double*> xs(ptr.begin(), ptr.begin() + dim);
        const decomp::Decomposition dd = comm.rcb(dim, xs, plan.owned, nullptr, P);
        const mpi::Comm self(true);
        std::vector<const double*> gx;
        for (int a = 0; a < dim; ++a) gx.push_back(g.x[a].data());
        const decomp::Decomposition ref = self.rcb(dim, gx, n, nullptr, P);
        bool tree = dd.tree.size() == ref.tree.size();
        for (std::size_t k = 0; tree && k < ref.tree.size(); ++k) {
            const auto &a = dd.tree[k], &b = ref.tree[k];
            tree = a.first == b.first && a.parts == b.parts && a.dim == b.dim && a.cut == b.cut &&
                   a.left_parts == b.left_parts && a.left == b.left && a.right == b.right;
        }
        expect(tree, tag + "Comm::rcb: the cut tree differs from the one-rank reference");
        expect(dd.count == ref.count && dd.weight == ref.weight,
               tag + "Comm::rcb: the part counts differ from the one-rank reference");
        std::size_t wrong = 0;
        for (std::size_t k = 0; k < plan.owned; ++k) {
            const std::uint32_t q = plan.global[k];
            double xq[3] = {0, 0, 0};
            for (int a = 0; a < dim; ++a) xq[a] = g.x[a][q];
            wrong += dd.owner[k] != ref.owner[q] || ref.owner_of(xq) != ref.owner[q];
        }
        expect(wrong == 0, tag + "Comm::rcb: " + std::to_string(wrong) + " owners differ");
        // jittered lattice, no ties: each cut within one point of its proportion
        expect(ref.imbalance() <= 1.0 + 2.0 * std::log2(2.0 * P) / (double(n) / P),
               tag + "Comm::rcb: imbalance " + std::to_string(ref.imbalance()));
    }

    // ---- the distributed ghost search gives the replicated one's plan
    {
        const std::vector<const double*> xs(ptr.begin(), ptr.begin() + dim);
        const std::vector<std::uint32_t> ids(plan.global.begin(), plan.global.begin() + plan.owned);
        const decomp::RankPlan dp = comm.halo_plan(dim, xs, plan.owned, ids, w);
        auto same = [](const std::vector<decomp::RankPlan::Peer>& a,
                       const std::vector<decomp::RankPlan::Peer>& b) {
            if (a.size() != b.size()) return false;
            for (std::size_t k = 0; k < a.size(); ++k)
                if (a[k].rank != b[k].rank || a[k].local != b[k].local) return false;
            return true;
        };
        expect(dp.owned == plan.owned && dp.global == plan.global,
               tag + "halo_plan: the ghost slots differ from rank_plan's");
        expect(same(dp.recv, plan.recv), tag + "halo_plan: the receive lists differ");
        expect(same(dp.send, plan.send), tag + "halo_plan: the send lists differ");
    }
    comm.exchange(plan, ptr);
    std::size_t bad = 0;
    for (std::size_t k = plan.owned; k < plan.size(); ++k) {
        const std::uint32_t q = plan.global[k];
        for (int a = 0; a < dim; ++a) bad += col[a][k] != g.x[a][q];
        bad += col[dim][k] != value(dim, q);
        bad += col[dim + 1][k] != value(dim + 1, q);
    }
    expect(bad == 0, tag + std::to_string(bad) + " ghost values differ from their owners'");
    // the ghosts are exactly the points of other ranks within w of one of this rank's (brute
    // force over the received positions and all global points)
    std::size_t missing = 0;
    {
        std::vector<char> is_ghost(n, 0);
        for (std::size_t k = plan.owned; k < plan.size(); ++k) is_ghost[plan.global[k]] = 1;
        for (std::size_t q = 0; q < n; ++q) {
            if (d.owner[q] == me) continue;
            bool near = false;
            for (std::size_t k = 0; k < plan.owned && !near; ++k) {
                double r2 = 0;
                for (int a = 0; a < dim; ++a) {
                    const double dx = g.x[a][q] - col[a][k];
                    r2 += dx * dx;
                }
                near = r2 < w * w;
            }
            missing += near != static_cast<bool>(is_ghost[q]);
        }
    }
    expect(missing == 0, tag + std::to_string(missing) + " points wrongly in or out of the halo");
    const std::uint64_t ghosts = comm.sum(static_cast<std::uint64_t>(plan.size() - plan.owned));
    expect(ghosts == h.index.size(), tag + "total ghosts " + std::to_string(ghosts) + ", halo " +
                                         std::to_string(h.index.size()));
    if (P > 1) expect(ghosts > 0, tag + "no ghosts on more than one rank");

    // ---- migration: shear the set (as a slope moving), decompose again, migrate
    mpi::Particles mine;
    mine.column.assign(dim + 1, {});
    for (std::size_t k = 0; k < plan.owned; ++k) {
        const std::uint32_t q = plan.global[k];
        mine.id.push_back(q);
        for (int a = 0; a < dim; ++a)
            mine.column[a].push_back(g.x[a][q] + 0.5 * g.x[1][q] * (a == 0));
        mine.column[dim].push_back(value(7, q));
    }
    for (std::size_t q = 0; q < n; ++q) g.x[0][q] += 0.5 * g.x[1][q];
    const decomp::Decomposition d2 = decomp::rcb(g.view(), P);
    std::vector<std::int32_t> dest(mine.size());
    for (std::size_t k = 0; k < mine.size(); ++k) dest[k] = d2.owner[mine.id[k]];
    const std::size_t left = comm.migrate(mine, dest);
    const std::uint64_t moved = comm.sum(static_cast<std::uint64_t>(left));
    const decomp::Migration mp = decomp::migration_plan(d.owner, d2.owner, P);
    expect(moved == mp.moved(), tag + "migrated " + std::to_string(moved) + ", the plan says " +
                                    std::to_string(mp.moved()));
    std::vector<std::uint64_t> want;
    for (std::size_t q = 0; q < n; ++q)
        if (d2.owner[q] == me) want.push_back(q);
    expect(mine.id == want, tag + "after migration this rank does not hold its new part");
    bad = 0;
    for (std::size_t k = 0; k < mine.size(); ++k) {
        const auto q = mine.id[k];
        for (int a = 0; a < dim; ++a) bad += mine.column[a][k] != g.x[a][q];
        bad += mine.column[dim][k] != value(7, q);
    }
    expect(bad == 0, tag + std::to_string(bad) + " values changed in migration");
    // the set as a whole: count, sum of ids, sum of positions (exact in integers of 2^-40)
    const std::uint64_t count = comm.sum(static_cast<std::uint64_t>(mine.size()));
    std::uint64_t idsum = 0, possum = 0, want_pos = 0;
    for (std::size_t k = 0; k < mine.size(); ++k) {
        idsum += mine.id[k];
        for (int a = 0; a < dim; ++a)
            possum +=
                static_cast<std::uint64_t>(std::llround(std::ldexp(mine.column[a][k] + 10, 40)));
    }
    for (std::size_t q = 0; q < n; ++q)
        for (int a = 0; a < dim; ++a)
            want_pos += static_cast<std::uint64_t>(std::llround(std::ldexp(g.x[a][q] + 10, 40)));
    expect(count == n,
           tag + "particle count " + std::to_string(count) + " of " + std::to_string(n));
    expect(comm.sum(idsum) == n * (n - 1) / 2, tag + "the ids changed in migration");
    expect(comm.sum(possum) == want_pos, tag + "the positions changed in migration");

    // ---- reductions against the serial ones
    double dt_local = INFINITY, e_local = 0, dt_serial = INFINITY, e_serial = 0;
    bool flag_local = false;
    const std::size_t sick = n / 3;
    for (std::size_t k = 0; k < mine.size(); ++k) {
        const auto q = mine.id[k];
        dt_local = std::min(dt_local, 1e-4 * (1.5 + std::cos(0.37 * q)));
        e_local += 0.5 * value(1, q) * value(1, q);
        flag_local = flag_local || q == sick;
    }
    for (std::size_t q = 0; q < n; ++q) {
        dt_serial = std::min(dt_serial, 1e-4 * (1.5 + std::cos(0.37 * q)));
        e_serial += 0.5 * value(1, q) * value(1, q);
    }
    expect(comm.min(dt_local) == dt_serial, tag + "min(dt) differs from the serial minimum");
    expect(comm.any(flag_local), tag + "a failing particle on one rank was not seen by all");
    expect(!comm.any(false), tag + "any(false) is true");
    const double e = comm.sum(e_local);
    expect(std::abs(e - e_serial) <= 1e-13 * e_serial,
           tag + "energy sum " + std::to_string(e) + " against serial " + std::to_string(e_serial));
    const auto all = comm.allgather(static_cast<double>(me));
    bool ok = static_cast<int>(all.size()) == P;
    for (int r = 0; ok && r < P; ++r) ok = all[r] == r;
    expect(ok, tag + "allgather");
}

}  // namespace

int main(int argc, char** argv) {
    try {
        mpi::Environment env(argc, argv);
        int total = 0;
        int size = 0;
        {
            mpi::Comm comm;
            my_rank = comm.rank();
            size = comm.size();
            check_set(comm, 2);
            check_set(comm, 3);
            total = static_cast<int>(comm.sum(static_cast<std::uint64_t>(failures)));
        }
        if (my_rank == 0) {
            if (total == 0)
                std::printf("mpi_check: %d ranks (%d threads each): all checks passed\n", size,
                            omp_get_max_threads());
            else
                std::printf("mpi_check: %d ranks: %d checks FAILED\n", size, total);
        }
        return total == 0 ? 0 : 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "mpi_check: rank %d: %s\n", my_rank, e.what());
        return 1;
    }
}
