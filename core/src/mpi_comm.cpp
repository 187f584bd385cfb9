#include "seisph/mpi_comm.hpp"

// C API only (Open MPI and MPICH otherwise pull in their deprecated C++ bindings)
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <stdexcept>
#include <string>

namespace seisph::mpi {

namespace {
void check(int rc, const char* what) {
    if (rc != MPI_SUCCESS) {
        char msg[MPI_MAX_ERROR_STRING];
        int len = 0;
        MPI_Error_string(rc, msg, &len);
        throw std::runtime_error(std::string("MPI: ") + what + ": " + std::string(msg, len));
    }
}
}  // namespace

Environment::Environment(int& argc, char**& argv) {
    int provided = 0;
    check(MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
    if (provided < MPI_THREAD_FUNNELED)
        throw std::runtime_error("MPI: the library does not provide MPI_THREAD_FUNNELED");
}

Environment::~Environment() {
    MPI_Finalize();
}

struct Comm::Impl {
    MPI_Comm comm = MPI_COMM_NULL;
};

Comm::Comm(bool self_only) : impl_(std::make_unique<Impl>()) {
    int init = 0;
    MPI_Initialized(&init);
    if (!init) throw std::logic_error("seisph::mpi::Comm: MPI is not initialised");
    check(MPI_Comm_dup(self_only ? MPI_COMM_SELF : MPI_COMM_WORLD, &impl_->comm), "MPI_Comm_dup");
    MPI_Comm_set_errhandler(impl_->comm, MPI_ERRORS_RETURN);
}

Comm::~Comm() {
    int fin = 0;
    MPI_Finalized(&fin);
    if (!fin && impl_->comm != MPI_COMM_NULL) MPI_Comm_free(&impl_->comm);
}

int Comm::rank() const {
    int r = 0;
    MPI_Comm_rank(impl_->comm, &r);
    return r;
}
int Comm::size() const {
    int s = 0;
    MPI_Comm_size(impl_->comm, &s);
    return s;
}

double Comm::min(double v) const {
    double r = 0;
    check(MPI_Allreduce(&v, &r, 1, MPI_DOUBLE, MPI_MIN, impl_->comm), "MPI_Allreduce(min)");
    return r;
}
double Comm::max(double v) const {
    double r = 0;
    check(MPI_Allreduce(&v, &r, 1, MPI_DOUBLE, MPI_MAX, impl_->comm), "MPI_Allreduce(max)");
    return r;
}
double Comm::sum(double v) const {
    double r = 0;
    check(MPI_Allreduce(&v, &r, 1, MPI_DOUBLE, MPI_SUM, impl_->comm), "MPI_Allreduce(sum)");
    return r;
}
std::uint64_t Comm::sum(std::uint64_t v) const {
    std::uint64_t r = 0;
    check(MPI_Allreduce(&v, &r, 1, MPI_UINT64_T, MPI_SUM, impl_->comm), "MPI_Allreduce(sum)");
    return r;
}
bool Comm::any(bool v) const {
    int in = v ? 1 : 0, r = 0;
    check(MPI_Allreduce(&in, &r, 1, MPI_INT, MPI_LOR, impl_->comm), "MPI_Allreduce(or)");
    return r != 0;
}
std::vector<double> Comm::allgather(double v) const {
    std::vector<double> r(size());
    check(MPI_Allgather(&v, 1, MPI_DOUBLE, r.data(), 1, MPI_DOUBLE, impl_->comm), "MPI_Allgather");
    return r;
}

void Comm::exchange(const decomp::RankPlan& plan, std::span<double* const> columns) const {
    const std::size_t nc = columns.size();
    if (nc == 0) return;
    std::vector<std::vector<double>> sbuf(plan.send.size()), rbuf(plan.recv.size());
    std::vector<MPI_Request> req;
    req.reserve(plan.send.size() + plan.recv.size());
    constexpr int kTag = 21;
    for (std::size_t k = 0; k < plan.recv.size(); ++k) {
        const auto& peer = plan.recv[k];
        rbuf[k].resize(peer.local.size() * nc);
        req.emplace_back();
        check(MPI_Irecv(rbuf[k].data(), static_cast<int>(rbuf[k].size()), MPI_DOUBLE, peer.rank,
                        kTag, impl_->comm, &req.back()),
              "MPI_Irecv");
    }
    for (std::size_t k = 0; k < plan.send.size(); ++k) {
        const auto& peer = plan.send[k];
        auto& b = sbuf[k];
        b.resize(peer.local.size() * nc);
        for (std::size_t c = 0; c < nc; ++c)
            for (std::size_t i = 0; i < peer.local.size(); ++i)
                b[c * peer.local.size() + i] = columns[c][peer.local[i]];
        req.emplace_back();
        check(MPI_Isend(b.data(), static_cast<int>(b.size()), MPI_DOUBLE, peer.rank, kTag,
                        impl_->comm, &req.back()),
              "MPI_Isend");
    }
    check(MPI_Waitall(static_cast<int>(req.size()), req.data(), MPI_STATUSES_IGNORE),
          "MPI_Waitall");
    for (std::size_t k = 0; k < plan.recv.size(); ++k) {
        const auto& peer = plan.recv[k];
        for (std::size_t c = 0; c < nc; ++c)
            for (std::size_t i = 0; i < peer.local.size(); ++i)
                columns[c][peer.local[i]] = rbuf[k][c * peer.local.size() + i];
    }
}

namespace {

// Cells of size >= w over a point set (at most about n cells), the points sorted by cell.
struct Grid {
    int dim = 0;
    double lo[3] = {0, 0, 0}, s = 1;
    std::int64_t dims[3] = {1, 1, 1};
    std::vector<std::uint32_t> start, order;

    Grid(int dim_, const double* const* x, std::size_t n, double w) : dim(dim_) {
        double hi[3] = {0, 0, 0};
        for (int d = 0; d < dim; ++d) {
            lo[d] = n ? x[d][0] : 0, hi[d] = lo[d];
            for (std::size_t i = 0; i < n; ++i)
                lo[d] = std::min(lo[d], x[d][i]), hi[d] = std::max(hi[d], x[d][i]);
        }
        s = w * (1 + 1e-6);
        for (;;) {
            std::uint64_t cells = 1;
            for (int d = 0; d < dim; ++d) {
                dims[d] = static_cast<std::int64_t>(std::floor((hi[d] - lo[d]) / s)) + 1;
                cells *= static_cast<std::uint64_t>(dims[d]);
            }
            if (cells <= n + 64) break;
            s *= 1.5;
        }
        std::uint64_t cells = 1;
        for (int d = 0; d < dim; ++d) cells *= static_cast<std::uint64_t>(dims[d]);
        start.assign(cells + 1, 0);
        std::vector<std::uint32_t> cell(n);
        for (std::size_t i = 0; i < n; ++i) {
            std::int64_t c[3];
            for (int d = 0; d < dim; ++d) c[d] = coord(x[d][i], d);
            cell[i] = static_cast<std::uint32_t>(key(c));
            ++start[cell[i] + 1];
        }
        for (std::uint64_t c = 0; c < cells; ++c) start[c + 1] += start[c];
        order.resize(n);
        std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
        for (std::size_t i = 0; i < n; ++i) order[fill[cell[i]]++] = static_cast<std::uint32_t>(i);
    }
    std::int64_t coord(double v, int d) const {
        const double f = std::floor((v - lo[d]) / s);
        return std::clamp<std::int64_t>(f < -1 ? -1 : static_cast<std::int64_t>(f), -1, dims[d]);
    }
    std::uint64_t key(const std::int64_t* c) const {
        std::uint64_t k = 0;
        for (int d = dim - 1; d >= 0; --d) k = k * dims[d] + static_cast<std::uint64_t>(c[d]);
        return k;
    }
    /// Some point strictly within w of p (x: the grid's points)?
    bool near(const double* p, const double* const* x, double w2) const {
        std::int64_t c[3];
        for (int d = 0; d < dim; ++d) c[d] = coord(p[d], d);
        const int n3 = dim == 1 ? 3 : dim == 2 ? 9 : 27;
        for (int t = 0; t < n3; ++t) {
            std::int64_t nc[3];
            int tt = t;
            bool ok = true;
            for (int d = 0; d < dim; ++d) {
                nc[d] = c[d] + tt % 3 - 1, tt /= 3;
                ok = ok && nc[d] >= 0 && nc[d] < dims[d];
            }
            if (!ok) continue;
            const std::uint64_t k = key(nc);
            for (std::uint32_t e = start[k]; e < start[k + 1]; ++e) {
                const std::uint32_t i = order[e];
                double r2 = 0;
                for (int d = 0; d < dim; ++d) {
                    const double dx = p[d] - x[d][i];
                    r2 += dx * dx;
                }
                if (r2 < w2) return true;
            }
        }
        return false;
    }
};

}  // namespace

decomp::RankPlan Comm::halo_plan(int dim, std::span<const double* const> x, std::size_t n,
                                 std::span<const std::uint32_t> id, double w) const {
    if (dim < 1 || dim > 3 || static_cast<int>(x.size()) < dim || id.size() != n)
        throw std::invalid_argument("halo_plan: dim, columns and ids do not fit");
    if (!(w > 0) || !std::isfinite(w))
        throw std::invalid_argument("halo_plan: width must be positive and finite");
    const int P = size(), me = rank();
    // every rank's bounding box (empty: +inf / -inf)
    std::vector<double> box(6 * P);
    double mine[6];
    for (int d = 0; d < 3; ++d) {
        mine[d] = INFINITY, mine[3 + d] = -INFINITY;
        if (d >= dim) mine[d] = mine[3 + d] = 0;
        for (std::size_t i = 0; d < dim && i < n; ++i)
            mine[d] = std::min(mine[d], x[d][i]), mine[3 + d] = std::max(mine[3 + d], x[d][i]);
    }
    check(MPI_Allgather(mine, 6, MPI_DOUBLE, box.data(), 6, MPI_DOUBLE, impl_->comm),
          "MPI_Allgather(box)");
    // candidates for each rank: my points within w of its box (a superset of its ghosts here)
    std::vector<std::vector<std::uint32_t>> cand(P);
    for (int r = 0; r < P; ++r) {
        if (r == me || !(box[6 * r] <= box[6 * r + 3])) continue;
        for (std::size_t i = 0; i < n; ++i) {
            double d2 = 0;
            for (int d = 0; d < dim; ++d) {
                const double v = x[d][i];
                const double e = v < box[6 * r + d]       ? box[6 * r + d] - v
                                 : v > box[6 * r + 3 + d] ? v - box[6 * r + 3 + d]
                                                          : 0.0;
                d2 += e * e;
            }
            if (d2 <= w * w) cand[r].push_back(static_cast<std::uint32_t>(i));
        }
    }
    std::vector<int> sc(P), rc(P), sd(P, 0), rd(P, 0);
    for (int r = 0; r < P; ++r) sc[r] = static_cast<int>(cand[r].size());
    check(MPI_Alltoall(sc.data(), 1, MPI_INT, rc.data(), 1, MPI_INT, impl_->comm), "MPI_Alltoall");
    for (int r = 1; r < P; ++r) sd[r] = sd[r - 1] + sc[r - 1], rd[r] = rd[r - 1] + rc[r - 1];
    const int ns = sd[P - 1] + sc[P - 1], nr = rd[P - 1] + rc[P - 1];
    // send id and coordinates, (dim + 1) doubles a candidate (ids < 2^32 are exact)
    const int m = dim + 1;
    std::vector<double> sbuf(static_cast<std::size_t>(ns) * m),
        rbuf(static_cast<std::size_t>(nr) * m);
    for (int r = 0, k = 0; r < P; ++r)
        for (const std::uint32_t i : cand[r]) {
            sbuf[k * m] = id[i];
            for (int d = 0; d < dim; ++d) sbuf[k * m + 1 + d] = x[d][i];
            ++k;
        }
    std::vector<int> scm(P), sdm(P), rcm(P), rdm(P);
    for (int r = 0; r < P; ++r)
        scm[r] = sc[r] * m, sdm[r] = sd[r] * m, rcm[r] = rc[r] * m, rdm[r] = rd[r] * m;
    check(MPI_Alltoallv(sbuf.data(), scm.data(), sdm.data(), MPI_DOUBLE, rbuf.data(), rcm.data(),
                        rdm.data(), MPI_DOUBLE, impl_->comm),
          "MPI_Alltoallv(candidates)");
    // keep those within w of one of mine, ascending id per sender; answer with their positions
    // in the sender's candidate list
    const Grid grid(dim, x.data(), n, w);
    decomp::RankPlan plan;
    plan.rank = me;
    plan.owned = n;
    plan.global.assign(id.begin(), id.end());
    std::vector<std::vector<int>> keep(P);
    for (int s = 0; s < P; ++s) {
        std::vector<std::pair<std::uint32_t, int>> kept;  // (id, position in the list)
        for (int k = 0; k < rc[s]; ++k) {
            const double* c = &rbuf[static_cast<std::size_t>(rd[s] + k) * m];
            if (grid.near(c + 1, x.data(), w * w))
                kept.push_back({static_cast<std::uint32_t>(c[0]), k});
        }
        std::sort(kept.begin(), kept.end());
        if (kept.empty()) continue;
        decomp::RankPlan::Peer peer{s, {}};
        for (const auto& [gid, k] : kept) {
            peer.local.push_back(static_cast<std::uint32_t>(plan.global.size()));
            plan.global.push_back(gid);
            keep[s].push_back(k);
        }
        plan.recv.push_back(std::move(peer));
    }
    std::vector<int> kc(P), kr(P), kd(P, 0), krd(P, 0);
    for (int r = 0; r < P; ++r) kc[r] = static_cast<int>(keep[r].size());
    check(MPI_Alltoall(kc.data(), 1, MPI_INT, kr.data(), 1, MPI_INT, impl_->comm), "MPI_Alltoall");
    for (int r = 1; r < P; ++r) kd[r] = kd[r - 1] + kc[r - 1], krd[r] = krd[r - 1] + kr[r - 1];
    std::vector<int> kbuf, kin(static_cast<std::size_t>(krd[P - 1] + kr[P - 1]));
    for (const auto& k : keep) kbuf.insert(kbuf.end(), k.begin(), k.end());
    check(MPI_Alltoallv(kbuf.data(), kc.data(), kd.data(), MPI_INT, kin.data(), kr.data(),
                        krd.data(), MPI_INT, impl_->comm),
          "MPI_Alltoallv(kept)");
    for (int r = 0; r < P; ++r) {
        if (kr[r] == 0) continue;
        decomp::RankPlan::Peer peer{r, {}};
        for (int k = 0; k < kr[r]; ++k) peer.local.push_back(cand[r][kin[krd[r] + k]]);
        plan.send.push_back(std::move(peer));
    }
    return plan;
}

namespace {
// Doubles in order as unsigned integers (for a bisection on the bits).
std::uint64_t order_key(double v) {
    std::uint64_t u;
    std::memcpy(&u, &v, 8);
    return (u >> 63) ? ~u : u | (1ULL << 63);
}
double from_key(std::uint64_t k) {
    const std::uint64_t u = (k >> 63) ? k & ~(1ULL << 63) : ~k;
    double v;
    std::memcpy(&v, &u, 8);
    return v;
}
}  // namespace

decomp::Decomposition Comm::rcb(int dim, std::span<const double* const> x, std::size_t n,
                                const double* weight, int parts) const {
    if (dim < 1 || dim > 3 || static_cast<int>(x.size()) < dim)
        throw std::invalid_argument("rcb: dim and columns do not fit");
    if (parts < 1) throw std::invalid_argument("rcb: parts must be at least 1");
    auto w = [&](std::size_t i) { return weight ? weight[i] : 1.0; };
    decomp::Decomposition out;
    out.dim = dim;
    out.parts = parts;
    out.tree.resize(2 * static_cast<std::size_t>(parts) - 1);
    out.tree[0].first = 0, out.tree[0].parts = parts;
    std::vector<int> node(n, 0);  // the tree node each of my points is in
    std::vector<int> level = {0};
    while (!level.empty()) {
        std::vector<int> inner;
        for (const int k : level)
            if (out.tree[k].parts > 1) inner.push_back(k);
        if (inner.empty()) break;
        const std::size_t m = inner.size();
        std::vector<int> slot(out.tree.size(), -1);
        for (std::size_t a = 0; a < m; ++a) slot[inner[a]] = static_cast<int>(a);
        // global extent and weight of each inner node
        std::vector<double> lo(3 * m, INFINITY), hi(3 * m, -INFINITY), wt(m, 0.0);
        for (std::size_t i = 0; i < n; ++i) {
            const int a = slot[node[i]];
            if (a < 0) continue;
            for (int d = 0; d < dim; ++d)
                lo[3 * a + d] = std::min(lo[3 * a + d], x[d][i]),
                           hi[3 * a + d] = std::max(hi[3 * a + d], x[d][i]);
            wt[a] += w(i);
        }
        check(MPI_Allreduce(MPI_IN_PLACE, lo.data(), static_cast<int>(lo.size()), MPI_DOUBLE,
                            MPI_MIN, impl_->comm),
              "MPI_Allreduce(lo)");
        check(MPI_Allreduce(MPI_IN_PLACE, hi.data(), static_cast<int>(hi.size()), MPI_DOUBLE,
                            MPI_MAX, impl_->comm),
              "MPI_Allreduce(hi)");
        check(MPI_Allreduce(MPI_IN_PLACE, wt.data(), static_cast<int>(m), MPI_DOUBLE, MPI_SUM,
                            impl_->comm),
              "MPI_Allreduce(weight)");
        std::vector<int> cd(m, 0);
        std::vector<double> target(m);
        std::vector<std::uint64_t> klo(m), khi(m);
        for (std::size_t a = 0; a < m; ++a) {
            for (int d = 1; d < dim; ++d)
                if (hi[3 * a + d] - lo[3 * a + d] > hi[3 * a + cd[a]] - lo[3 * a + cd[a]])
                    cd[a] = d;
            const auto& nd = out.tree[inner[a]];
            target[a] = wt[a] * (nd.parts / 2) / nd.parts;
            // the smallest data value c with W(x <= c) >= target lies in [lo, hi]
            klo[a] = order_key(lo[3 * a + cd[a]]), khi[a] = order_key(hi[3 * a + cd[a]]);
        }
        // bisection: find the smallest key k with W(x <= from_key(k)) >= target
        std::vector<double> below(m);
        for (int it = 0; it < 66; ++it) {
            bool open = false;
            std::vector<std::uint64_t> mid(m);
            for (std::size_t a = 0; a < m; ++a) {
                mid[a] = klo[a] + (khi[a] - klo[a]) / 2;
                open = open || klo[a] < khi[a];
            }
            if (!open) break;
            std::fill(below.begin(), below.end(), 0.0);
            for (std::size_t i = 0; i < n; ++i) {
                const int a = slot[node[i]];
                if (a >= 0 && order_key(x[cd[a]][i]) <= mid[a]) below[a] += w(i);
            }
            check(MPI_Allreduce(MPI_IN_PLACE, below.data(), static_cast<int>(m), MPI_DOUBLE,
                                MPI_SUM, impl_->comm),
                  "MPI_Allreduce(below)");
            for (std::size_t a = 0; a < m; ++a) {
                if (klo[a] >= khi[a]) continue;
                if (below[a] >= target[a])
                    khi[a] = mid[a];
                else
                    klo[a] = mid[a] + 1;
            }
        }
        // c = from_key(klo): the crossing value. Plane below c (x < c left) or above it
        // (x <= c left), whichever divides nearer the target; the weights of both by one more
        // allreduce.
        std::vector<double> wb(2 * m, 0.0);  // W(x < c), W(x <= c)
        std::vector<double> c(m);
        for (std::size_t a = 0; a < m; ++a) c[a] = from_key(klo[a]);
        for (std::size_t i = 0; i < n; ++i) {
            const int a = slot[node[i]];
            if (a < 0) continue;
            const double v = x[cd[a]][i];
            if (v < c[a]) wb[2 * a] += w(i);
            if (v <= c[a]) wb[2 * a + 1] += w(i);
        }
        check(MPI_Allreduce(MPI_IN_PLACE, wb.data(), static_cast<int>(2 * m), MPI_DOUBLE, MPI_SUM,
                            impl_->comm),
              "MPI_Allreduce(split)");
        std::vector<int> next;
        for (std::size_t a = 0; a < m; ++a) {
            auto& nd = out.tree[inner[a]];
            const int nl = nd.parts / 2;
            const bool below_c =
                wb[2 * a] > 0 &&
                (target[a] - wb[2 * a] <= wb[2 * a + 1] - target[a] || wb[2 * a + 1] >= wt[a]);
            nd.dim = cd[a];
            // x <= c left: the plane is the next double above c
            nd.cut = below_c ? c[a] : std::nextafter(c[a], INFINITY);
            nd.by_index = false;
            nd.left_parts = nl;
            nd.left = inner[a] + 1, nd.right = inner[a] + 2 * nl;
            out.tree[nd.left].first = nd.first, out.tree[nd.left].parts = nl;
            out.tree[nd.right].first = nd.first + nl, out.tree[nd.right].parts = nd.parts - nl;
            next.push_back(nd.left), next.push_back(nd.right);
        }
        for (std::size_t i = 0; i < n; ++i) {
            const int a = slot[node[i]];
            if (a < 0) continue;
            const auto& nd = out.tree[inner[a]];
            node[i] = x[nd.dim][i] < nd.cut ? nd.left : nd.right;
        }
        level = std::move(next);
    }
    out.owner.resize(n);
    out.count.assign(parts, 0);
    out.weight.assign(parts, 0.0);
    out.box.resize(parts);
    std::vector<double> cnt(parts, 0.0);
    for (auto& b : out.box) b.lo.fill(INFINITY), b.hi.fill(-INFINITY);
    for (std::size_t i = 0; i < n; ++i) {
        const int p = out.tree[node[i]].first;
        out.owner[i] = p;
        cnt[p] += 1, out.weight[p] += w(i);
        for (int d = 0; d < dim; ++d)
            out.box[p].lo[d] = std::min(out.box[p].lo[d], x[d][i]),
            out.box[p].hi[d] = std::max(out.box[p].hi[d], x[d][i]);
    }
    check(MPI_Allreduce(MPI_IN_PLACE, cnt.data(), parts, MPI_DOUBLE, MPI_SUM, impl_->comm),
          "MPI_Allreduce(count)");
    check(MPI_Allreduce(MPI_IN_PLACE, out.weight.data(), parts, MPI_DOUBLE, MPI_SUM, impl_->comm),
          "MPI_Allreduce(weight)");
    for (int p = 0; p < parts; ++p) {
        out.count[p] = static_cast<std::uint64_t>(cnt[p]);
        check(
            MPI_Allreduce(MPI_IN_PLACE, out.box[p].lo.data(), 3, MPI_DOUBLE, MPI_MIN, impl_->comm),
            "MPI_Allreduce(box)");
        check(
            MPI_Allreduce(MPI_IN_PLACE, out.box[p].hi.data(), 3, MPI_DOUBLE, MPI_MAX, impl_->comm),
            "MPI_Allreduce(box)");
        for (int d = dim; d < 3; ++d) out.box[p].lo[d] = out.box[p].hi[d] = 0;
    }
    return out;
}

std::size_t Comm::migrate(Particles& p, std::span<const std::int32_t> dest) const {
    const int P = size();
    const std::size_t n = p.size(), nc = p.column.size();
    if (dest.size() != n) throw std::invalid_argument("migrate: dest has the wrong size");
    for (const auto& c : p.column)
        if (c.size() != n) throw std::invalid_argument("migrate: columns of different lengths");
    if (min(static_cast<double>(nc)) != max(static_cast<double>(nc)))
        throw std::invalid_argument("migrate: ranks carry different numbers of columns");
    std::vector<int> scount(P, 0), rcount(P, 0), sdisp(P, 0), rdisp(P, 0);
    for (const auto r : dest) {
        if (r < 0 || r >= P) throw std::invalid_argument("migrate: destination outside the ranks");
        ++scount[r];
    }
    for (int r = 1; r < P; ++r) sdisp[r] = sdisp[r - 1] + scount[r - 1];
    // the particles ordered by destination (ascending local index within one)
    std::vector<std::uint32_t> order(n);
    {
        std::vector<int> fill = sdisp;
        for (std::size_t i = 0; i < n; ++i) order[fill[dest[i]]++] = static_cast<std::uint32_t>(i);
    }
    check(MPI_Alltoall(scount.data(), 1, MPI_INT, rcount.data(), 1, MPI_INT, impl_->comm),
          "MPI_Alltoall");
    for (int r = 1; r < P; ++r) rdisp[r] = rdisp[r - 1] + rcount[r - 1];
    const std::size_t nin = static_cast<std::size_t>(rdisp[P - 1] + rcount[P - 1]);
    Particles out;
    {
        std::vector<std::uint64_t> sid(n);
        for (std::size_t k = 0; k < n; ++k) sid[k] = p.id[order[k]];
        out.id.resize(nin);
        check(MPI_Alltoallv(sid.data(), scount.data(), sdisp.data(), MPI_UINT64_T, out.id.data(),
                            rcount.data(), rdisp.data(), MPI_UINT64_T, impl_->comm),
              "MPI_Alltoallv(id)");
    }
    out.column.resize(nc);
    std::vector<double> sbuf(n);
    for (std::size_t c = 0; c < nc; ++c) {
        for (std::size_t k = 0; k < n; ++k) sbuf[k] = p.column[c][order[k]];
        out.column[c].resize(nin);
        check(MPI_Alltoallv(sbuf.data(), scount.data(), sdisp.data(), MPI_DOUBLE,
                            out.column[c].data(), rcount.data(), rdisp.data(), MPI_DOUBLE,
                            impl_->comm),
              "MPI_Alltoallv(column)");
    }
    // sorted by id
    std::vector<std::uint32_t> perm(nin);
    std::iota(perm.begin(), perm.end(), 0u);
    std::sort(perm.begin(), perm.end(),
              [&](std::uint32_t a, std::uint32_t b) { return out.id[a] < out.id[b]; });
    p.id.resize(nin);
    for (std::size_t k = 0; k < nin; ++k) p.id[k] = out.id[perm[k]];
    for (std::size_t c = 0; c < nc; ++c) {
        p.column[c].resize(nin);
        for (std::size_t k = 0; k < nin; ++k) p.column[c][k] = out.column[c][perm[k]];
    }
    return n - static_cast<std::size_t>(scount[rank()]);
}

}  // namespace seisph::mpi
