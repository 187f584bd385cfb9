#include "seisph/decomposition.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>

namespace seisph::decomp {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::uint64_t splitmix(std::uint64_t z) {
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

template <class T>
struct Rcb {
    const Points<T>& p;
    std::vector<std::uint32_t>& idx;
    Decomposition& out;
    std::vector<std::array<std::size_t, 2>>& leaf;  // per part: [lo, hi) in idx
    double plane_tolerance;

    double w(std::uint32_t i) const { return p.weight ? static_cast<double>(p.weight[i]) : 1.0; }
    // The strict total order on dimension d: coordinate, then index.
    bool less(int d, std::uint32_t a, std::uint32_t b) const {
        const T xa = p.x[d][a], xb = p.x[d][b];
        return xa < xb || (xa == xb && a < b);
    }

    // Reorders idx[lo, hi) so that its first k - lo elements are the smallest in the order
    // on d, with k the prefix whose weight is nearest `target` (the later on a tie), clamped
    // to [kmin, kmax]. Returns k and the prefix weight. Quickselect with a deterministic
    // pseudo-random median-of-three pivot.
    std::pair<std::size_t, double> select(int d, std::size_t lo, std::size_t hi, double target,
                                          std::size_t kmin, std::size_t kmax) {
        const std::size_t lo0 = lo, hi0 = hi;
        double before = 0;  // weight of idx[lo0, lo)
        std::uint64_t seed = splitmix(lo ^ (hi << 20) ^ static_cast<std::uint64_t>(d));
        std::size_t k = hi;
        double wk = 0;
        while (lo < hi) {
            const std::size_t len = hi - lo;
            std::uint32_t c[3];
            for (auto& ci : c) seed = splitmix(seed), ci = idx[lo + seed % len];
            if (less(d, c[1], c[0])) std::swap(c[0], c[1]);
            if (less(d, c[2], c[1])) std::swap(c[1], c[2]);
            if (less(d, c[1], c[0])) std::swap(c[0], c[1]);
            const std::uint32_t piv = c[1];
            // [lo, m) < piv, then piv at m, then (m, hi) > piv
            std::size_t m = lo;
            double wl = 0;
            for (std::size_t i = lo; i < hi; ++i)
                if (less(d, idx[i], piv)) wl += w(idx[i]), std::swap(idx[i], idx[m++]);
            const std::size_t pos = std::find(idx.begin() + m, idx.begin() + hi, piv) - idx.begin();
            std::swap(idx[m], idx[pos]);
            const double wp = w(piv);
            if (before + wl >= target) {
                hi = m;
                k = m, wk = before + wl;  // candidate if the loop ends on the left
            } else if (before + wl + wp >= target) {
                // the crossing element is piv: split before or after it, whichever is nearer
                const double b = before + wl, a = b + wp;
                if (a - target <= target - b)
                    k = m + 1, wk = a;
                else
                    k = m, wk = b;
                lo = hi;
                break;
            } else {
                before += wl + wp;
                lo = m + 1;
                k = hi, wk = before;
            }
        }
        // Clamp (each side must keep at least one point per part): move the boundary.
        if (k < kmin || k > kmax) {
            const std::size_t kk = std::clamp(k, kmin, kmax);
            // nth_element-like fix-up in the same total order, then recompute the weight.
            if (kk < k)
                std::nth_element(idx.begin() + lo0, idx.begin() + kk, idx.begin() + k,
                                 [&](auto a, auto b) { return less(d, a, b); });
            else
                std::nth_element(idx.begin() + k, idx.begin() + kk, idx.begin() + hi0,
                                 [&](auto a, auto b) { return less(d, a, b); });
            k = kk;
            wk = 0;
            for (std::size_t i = lo0; i < k; ++i) wk += w(idx[i]);
        }
        return {k, wk};
    }

    void run(std::size_t lo, std::size_t hi, int first, int parts, int node) {
        CutNode& nd = out.tree[node];
        nd.first = first, nd.parts = parts;
        if (parts == 1) {
            leaf[first] = {lo, hi};
            return;
        }
        const int dim = p.dim;
        double blo[3] = {kInf, kInf, kInf}, bhi[3] = {-kInf, -kInf, -kInf};
        double wtot = 0;
        for (std::size_t i = lo; i < hi; ++i) {
            const std::uint32_t j = idx[i];
            for (int d = 0; d < dim; ++d) {
                const double v = p.x[d][j];
                blo[d] = std::min(blo[d], v), bhi[d] = std::max(bhi[d], v);
            }
            wtot += w(j);
        }
        int cd = 0;
        for (int d = 1; d < dim; ++d)
            if (bhi[d] - blo[d] > bhi[cd] - blo[cd]) cd = d;
        const int nl = parts / 2, nr = parts - nl;
        const double target = wtot * nl / parts;
        const std::size_t kmin = lo + nl, kmax = hi - nr;
        std::size_t k = 0;
        double wl = 0;
        std::tie(k, wl) = select(cd, lo, hi, target, kmin, kmax);

        // Equal coordinates across the boundary: move them all to one side if that keeps
        // enough points on each, so that the cut is a plane.
        T maxl = p.x[cd][idx[lo]], minr = p.x[cd][idx[k]];
        for (std::size_t i = lo; i < k; ++i) maxl = std::max(maxl, p.x[cd][idx[i]]);
        for (std::size_t i = k; i < hi; ++i) minr = std::min(minr, p.x[cd][idx[i]]);
        bool by_index = false;
        double cut = minr;
        if (!(maxl < minr)) {
            const T c = minr;  // == maxl
            std::size_t tl = 0, tr = 0;
            double wtl = 0, wtr = 0;
            for (std::size_t i = lo; i < k; ++i)
                if (p.x[cd][idx[i]] == c) ++tl, wtl += w(idx[i]);
            for (std::size_t i = k; i < hi; ++i)
                if (p.x[cd][idx[i]] == c) ++tr, wtr += w(idx[i]);
            const double tol = plane_tolerance * wtot;
            const bool okA = k - tl >= kmin && wtl <= tol;  // ties to the right
            const bool okB = k + tr <= kmax && wtr <= tol;  // ties to the left
            const double eA = std::abs(wl - wtl - target), eB = std::abs(wl + wtr - target);
            if (okA && (!okB || eA <= eB)) {
                // left range: < c first, ties last
                std::partition(idx.begin() + lo, idx.begin() + k,
                               [&](std::uint32_t j) { return p.x[cd][j] != c; });
                k -= tl;
                cut = c;
            } else if (okB) {
                std::partition(idx.begin() + k, idx.begin() + hi,
                               [&](std::uint32_t j) { return p.x[cd][j] == c; });
                k += tr;
                T m2 = p.x[cd][idx[k]];
                for (std::size_t i = k; i < hi; ++i) m2 = std::min(m2, p.x[cd][idx[i]]);
                cut = m2;
            } else {
                by_index = true;
                cut = c;
                std::uint32_t ci = 0xffffffffu;
                for (std::size_t i = k; i < hi; ++i)
                    if (p.x[cd][idx[i]] == c) ci = std::min(ci, idx[i]);
                nd.cut_index = ci;
            }
        }
        nd.dim = cd, nd.cut = cut, nd.by_index = by_index, nd.left_parts = nl;
        nd.left = node + 1, nd.right = node + 2 * nl;
        if (hi - lo > 20000) {
#pragma omp task default(shared) firstprivate(lo, k, first, nl, node)
            run(lo, k, first, nl, node + 1);
#pragma omp task default(shared) firstprivate(k, hi, first, nl, nr, node)
            run(k, hi, first + nl, nr, node + 2 * nl);
#pragma omp taskwait
        } else {
            run(lo, k, first, nl, node + 1);
            run(k, hi, first + nl, nr, node + 2 * nl);
        }
    }
};

template <class T>
void check_points(const Points<T>& p) {
    if (p.dim < 1 || p.dim > 3)
        throw std::invalid_argument("decomposition: dim " + std::to_string(p.dim) +
                                    " (valid: 1, 2, 3)");
    if (p.n >= (std::size_t{1} << 32))
        throw std::invalid_argument("decomposition: " + std::to_string(p.n) +
                                    " points (at most 2^32 - 1)");
    for (int d = 0; d < p.dim; ++d)
        if (p.n && !p.x[d]) throw std::invalid_argument("decomposition: no coordinate column");
}

}  // namespace

double Decomposition::imbalance() const {
    return decomp::imbalance(weight);
}

int Decomposition::owner_of(const double* x, std::uint32_t index) const {
    int k = 0;
    while (tree[k].parts > 1) {
        const CutNode& nd = tree[k];
        const double v = x[nd.dim];
        const bool left = v < nd.cut || (nd.by_index && v == nd.cut && index < nd.cut_index);
        k = left ? nd.left : nd.right;
    }
    return tree[k].first;
}

template <class T>
Decomposition rcb(const Points<T>& pts, int parts, const RcbOptions& opt) {
    check_points(pts);
    if (parts < 1) throw std::invalid_argument("rcb: parts must be at least 1");
    if (static_cast<std::size_t>(parts) > pts.n)
        throw std::invalid_argument("rcb: " + std::to_string(parts) + " parts for " +
                                    std::to_string(pts.n) + " points (at most one part per point)");
    if (pts.weight)
        for (std::size_t i = 0; i < pts.n; ++i) {
            const double w = pts.weight[i];
            if (!(w > 0) || !std::isfinite(w))
                throw std::invalid_argument("rcb: weight of point " + std::to_string(i) +
                                            " is not positive and finite");
        }
    Decomposition out;
    out.dim = pts.dim;
    out.parts = parts;
    out.owner.assign(pts.n, 0);
    out.count.assign(parts, 0);
    out.weight.assign(parts, 0.0);
    out.box.resize(parts);
    out.tree.resize(2 * static_cast<std::size_t>(parts) - 1);
    std::vector<std::uint32_t> idx(pts.n);
    for (std::size_t i = 0; i < pts.n; ++i) idx[i] = static_cast<std::uint32_t>(i);
    std::vector<std::array<std::size_t, 2>> leaf(parts);
    Rcb<T> r{pts, idx, out, leaf, opt.plane_tolerance};
#pragma omp parallel
#pragma omp single
    r.run(0, pts.n, 0, parts, 0);

#pragma omp parallel for schedule(dynamic, 1)
    for (int q = 0; q < parts; ++q) {
        Box b;
        b.lo.fill(kInf), b.hi.fill(-kInf);
        double w = 0;
        for (std::size_t i = leaf[q][0]; i < leaf[q][1]; ++i) {
            const std::uint32_t j = idx[i];
            out.owner[j] = q;
            w += r.w(j);
            for (int d = 0; d < pts.dim; ++d) {
                const double v = pts.x[d][j];
                b.lo[d] = std::min(b.lo[d], v), b.hi[d] = std::max(b.hi[d], v);
            }
        }
        for (int d = pts.dim; d < 3; ++d) b.lo[d] = b.hi[d] = 0;
        out.box[q] = b;
        out.weight[q] = w;
        out.count[q] = leaf[q][1] - leaf[q][0];
    }
    for (const auto& nd : out.tree)
        if (nd.parts > 1 && nd.by_index) ++out.cuts_by_index;
    return out;
}

template <class T>
Halo halo(const Points<T>& pts, const Decomposition& dc, double w) {
    check_points(pts);
    if (!(w > 0) || !std::isfinite(w))
        throw std::invalid_argument("halo: width must be positive and finite");
    if (dc.owner.size() != pts.n || dc.dim != pts.dim)
        throw std::invalid_argument("halo: the decomposition is of another point set");
    const int dim = pts.dim;
    const std::size_t n = pts.n;
    const int P = dc.parts;
    Halo h;
    h.width = w;
    h.offset.assign(P + 1, 0);
    if (n == 0) return h;

    // Cells of size s >= w (larger where the set is sparse, to keep the cell count near n).
    double lo[3] = {0, 0, 0}, ext[3] = {0, 0, 0};
    for (int d = 0; d < dim; ++d) {
        double a = kInf, b = -kInf;
        for (std::size_t i = 0; i < n; ++i)
            a = std::min<double>(a, pts.x[d][i]), b = std::max<double>(b, pts.x[d][i]);
        lo[d] = a, ext[d] = b - a;
    }
    double s = w * (1 + 1e-6);
    std::uint64_t dims[3] = {1, 1, 1}, ncell = 1;
    for (;;) {
        ncell = 1;
        for (int d = 0; d < dim; ++d) {
            dims[d] = static_cast<std::uint64_t>(std::floor(ext[d] / s)) + 1;
            ncell *= dims[d];
        }
        if (ncell <= n + 64) break;
        s *= 1.5;
    }
    auto cell_of = [&](std::size_t i) {
        std::uint64_t c = 0;
        for (int d = dim - 1; d >= 0; --d) {
            double f = std::floor((static_cast<double>(pts.x[d][i]) - lo[d]) / s);
            const std::uint64_t k =
                std::min<std::uint64_t>(dims[d] - 1, f < 0 ? 0 : static_cast<std::uint64_t>(f));
            c = c * dims[d] + k;
        }
        return static_cast<std::uint32_t>(c);
    };
    // Counting sort of the points by cell (stable: ascending index within a cell).
    std::vector<std::uint32_t> cell(n);
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) cell[i] = cell_of(i);
    std::vector<std::uint32_t> start(ncell + 1, 0);
    for (std::size_t i = 0; i < n; ++i) ++start[cell[i] + 1];
    for (std::uint64_t c = 0; c < ncell; ++c) start[c + 1] += start[c];
    std::vector<std::uint32_t> order(n);
    {
        std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
        for (std::size_t i = 0; i < n; ++i) order[fill[cell[i]]++] = static_cast<std::uint32_t>(i);
    }
    std::vector<std::uint32_t>().swap(cell);
    // Owners present in each cell: min and max (equal: one owner).
    std::vector<std::int32_t> omin(ncell, -1), omax(ncell, -1);
#pragma omp parallel for schedule(static)
    for (std::uint64_t c = 0; c < ncell; ++c)
        for (std::uint32_t k = start[c]; k < start[c + 1]; ++k) {
            const std::int32_t o = dc.owner[order[k]];
            omin[c] = omin[c] < 0 ? o : std::min(omin[c], o);
            omax[c] = std::max(omax[c], o);
        }

    const double w2 = w * w;
    const int nthreads = omp_get_max_threads();
    std::vector<std::vector<std::uint64_t>> found_t(nthreads);  // (part << 32) | point
#pragma omp parallel
    {
        auto& found = found_t[omp_get_thread_num()];
        std::vector<std::uint64_t> nb;
        std::vector<std::int32_t> got;
#pragma omp for schedule(dynamic, 256)
        for (std::uint64_t c = 0; c < ncell; ++c) {
            if (start[c] == start[c + 1]) continue;
            // neighbour cells (3^dim)
            nb.clear();
            std::uint64_t ci[3] = {0, 0, 0}, r = c;
            for (int d = 0; d < dim; ++d) ci[d] = r % dims[d], r /= dims[d];
            const int n3 = dim == 1 ? 3 : dim == 2 ? 9 : 27;
            bool uniform = true;
            for (int t = 0; t < n3; ++t) {
                int tt = t;
                std::uint64_t nc = 0, mul = 1;
                bool ok = true;
                for (int d = 0; d < dim; ++d) {
                    const int o = tt % 3 - 1;
                    tt /= 3;
                    const std::int64_t k = static_cast<std::int64_t>(ci[d]) + o;
                    if (k < 0 || k >= static_cast<std::int64_t>(dims[d])) {
                        ok = false;
                        break;
                    }
                    nc += static_cast<std::uint64_t>(k) * mul;
                    mul *= dims[d];
                }
                if (!ok || start[nc] == start[nc + 1]) continue;
                nb.push_back(nc);
                if (omin[nc] != omax[nc] || omin[nc] != omin[c]) uniform = false;
            }
            if (uniform) continue;
            for (std::uint32_t kq = start[c]; kq < start[c + 1]; ++kq) {
                const std::uint32_t q = order[kq];
                const std::int32_t oq = dc.owner[q];
                double xq[3];
                for (int d = 0; d < dim; ++d) xq[d] = pts.x[d][q];
                got.clear();
                auto has = [&](std::int32_t o) {
                    return o == oq || std::find(got.begin(), got.end(), o) != got.end();
                };
                for (const std::uint64_t nc : nb) {
                    if (omin[nc] == omax[nc] && has(omin[nc])) continue;
                    for (std::uint32_t ki = start[nc]; ki < start[nc + 1]; ++ki) {
                        const std::uint32_t i = order[ki];
                        const std::int32_t oi = dc.owner[i];
                        if (has(oi)) continue;
                        double r2 = 0;
                        for (int d = 0; d < dim; ++d) {
                            const double dx = xq[d] - static_cast<double>(pts.x[d][i]);
                            r2 += dx * dx;
                        }
                        if (r2 < w2) got.push_back(oi);
                    }
                }
                for (const std::int32_t o : got)
                    found.push_back((static_cast<std::uint64_t>(o) << 32) | q);
            }
        }
    }
    std::vector<std::uint32_t>().swap(order);
    std::vector<std::uint32_t>().swap(start);
    std::size_t total = 0;
    for (const auto& f : found_t) total += f.size();
    std::vector<std::uint64_t> all;
    all.reserve(total);
    for (auto& f : found_t) {
        all.insert(all.end(), f.begin(), f.end());
        std::vector<std::uint64_t>().swap(f);
    }
    std::sort(all.begin(), all.end());
    h.index.resize(total);
    for (std::size_t k = 0; k < total; ++k) {
        h.index[k] = static_cast<std::uint32_t>(all[k] & 0xffffffffu);
        ++h.offset[(all[k] >> 32) + 1];
    }
    std::vector<std::uint64_t>().swap(all);
    for (int p = 0; p < P; ++p) h.offset[p + 1] += h.offset[p];

    // Messages: for each receiving part, its ghosts' owners.
    std::vector<std::vector<Halo::Message>> msg(P);
#pragma omp parallel for schedule(dynamic, 1)
    for (int p = 0; p < P; ++p) {
        std::vector<std::int32_t> from;
        from.reserve(h.ghosts(p));
        for (const std::uint32_t q : h.ghosts_of(p)) from.push_back(dc.owner[q]);
        std::sort(from.begin(), from.end());
        for (std::size_t a = 0; a < from.size();) {
            std::size_t b = a;
            while (b < from.size() && from[b] == from[a]) ++b;
            msg[p].push_back({from[a], p, b - a});
            a = b;
        }
    }
    for (auto& m : msg) h.messages.insert(h.messages.end(), m.begin(), m.end());
    std::sort(h.messages.begin(), h.messages.end(), [](const auto& a, const auto& b) {
        return a.from != b.from ? a.from < b.from : a.to < b.to;
    });
    return h;
}

RankPlan rank_plan(const Halo& h, std::span<const std::int32_t> owner, int rank) {
    const int P = static_cast<int>(h.offset.size()) - 1;
    if (P < 1 || rank < 0 || rank >= P)
        throw std::invalid_argument("rank_plan: rank " + std::to_string(rank) + " of " +
                                    std::to_string(P) + " parts");
    RankPlan rp;
    rp.rank = rank;
    constexpr std::uint32_t kNone = 0xffffffffu;
    std::vector<std::uint32_t> local(owner.size(), kNone);
    for (std::size_t i = 0; i < owner.size(); ++i) {
        if (owner[i] < 0 || owner[i] >= P)
            throw std::invalid_argument("rank_plan: owner of point " + std::to_string(i) +
                                        " outside [0, " + std::to_string(P) + ")");
        if (owner[i] == rank) {
            local[i] = static_cast<std::uint32_t>(rp.global.size());
            rp.global.push_back(static_cast<std::uint32_t>(i));
        }
    }
    rp.owned = rp.global.size();
    for (const std::uint32_t q : h.index)
        if (q >= owner.size()) throw std::invalid_argument("rank_plan: the halo is of another set");
    // receive: my ghosts, grouped by owner (stable: ascending index within a group)
    std::vector<std::uint32_t> mine(h.ghosts_of(rank).begin(), h.ghosts_of(rank).end());
    std::stable_sort(mine.begin(), mine.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return owner[a] < owner[b]; });
    for (const std::uint32_t q : mine) {
        if (rp.recv.empty() || rp.recv.back().rank != owner[q]) rp.recv.push_back({owner[q], {}});
        rp.recv.back().local.push_back(static_cast<std::uint32_t>(rp.global.size()));
        rp.global.push_back(q);
    }
    // send: my points in the other parts' ghost lists
    for (int p = 0; p < P; ++p) {
        if (p == rank) continue;
        RankPlan::Peer peer{p, {}};
        for (const std::uint32_t q : h.ghosts_of(p))
            if (owner[q] == rank) peer.local.push_back(local[q]);
        if (!peer.local.empty()) rp.send.push_back(std::move(peer));
    }
    return rp;
}

Migration migration_plan(std::span<const std::int32_t> old_owner,
                         std::span<const std::int32_t> new_owner, int parts) {
    if (old_owner.size() != new_owner.size())
        throw std::invalid_argument("migration_plan: the assignments differ in size");
    const std::size_t n = old_owner.size();
    // (from * parts + to, point), sorted: by pair, points ascending within each
    std::vector<std::pair<std::uint64_t, std::uint32_t>> mv;
    for (std::size_t i = 0; i < n; ++i) {
        const std::int32_t a = old_owner[i], b = new_owner[i];
        if (a < 0 || a >= parts || b < 0 || b >= parts)
            throw std::invalid_argument("migration_plan: owner of point " + std::to_string(i) +
                                        " outside [0, " + std::to_string(parts) + ")");
        if (a != b)
            mv.push_back(
                {static_cast<std::uint64_t>(a) * parts + b, static_cast<std::uint32_t>(i)});
    }
    std::sort(mv.begin(), mv.end());
    Migration m;
    m.offset.push_back(0);
    for (std::size_t a = 0; a < mv.size();) {
        std::size_t b = a;
        while (b < mv.size() && mv[b].first == mv[a].first) m.index.push_back(mv[b++].second);
        m.messages.push_back(
            {static_cast<int>(mv[a].first / parts), static_cast<int>(mv[a].first % parts), b - a});
        m.offset.push_back(m.index.size());
        a = b;
    }
    return m;
}

std::vector<double> part_weights(std::span<const std::int32_t> owner, const double* weight,
                                 int parts) {
    std::vector<double> w(parts, 0.0);
    for (std::size_t i = 0; i < owner.size(); ++i) {
        if (owner[i] < 0 || owner[i] >= parts)
            throw std::invalid_argument("part_weights: owner of point " + std::to_string(i) +
                                        " outside [0, " + std::to_string(parts) + ")");
        w[owner[i]] += weight ? weight[i] : 1.0;
    }
    return w;
}

double imbalance(std::span<const double> part_weight) {
    if (part_weight.empty()) return 1.0;
    double mx = 0, sum = 0;
    for (const double w : part_weight) mx = std::max(mx, w), sum += w;
    const double mean = sum / static_cast<double>(part_weight.size());
    return mean > 0 ? mx / mean : kInf;
}

bool needs_rebalance(std::span<const double> part_weight, double threshold) {
    return imbalance(part_weight) > threshold;
}

template Decomposition rcb<float>(const Points<float>&, int, const RcbOptions&);
template Decomposition rcb<double>(const Points<double>&, int, const RcbOptions&);
template Halo halo<float>(const Points<float>&, const Decomposition&, double);
template Halo halo<double>(const Points<double>&, const Decomposition&, double);

}  // namespace seisph::decomp
