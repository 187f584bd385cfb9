#include "seisph/neighbours.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace seisph {

namespace {

struct Grid {
    Vec lo{};
    double inv_cell = 0;
    std::array<long, kDim> n{};
    long total = 1;

    std::array<long, kDim> coords(const double* const* x, std::size_t i) const {
        std::array<long, kDim> c{};
        for (int d = 0; d < kDim; ++d)
            c[d] = std::clamp(static_cast<long>((x[d][i] - lo[d]) * inv_cell), 0L, n[d] - 1);
        return c;
    }
    long flat(const std::array<long, kDim>& c) const {
        long k = 0;
        for (int d = kDim - 1; d >= 0; --d) k = k * n[d] + c[d];
        return k;
    }
};

// Calls f(j) for every particle j in the 3^kDim cells around cell c.
template <class F>
void for_neighbour_cells(const Grid& g, const std::array<long, kDim>& c,
                         const std::vector<std::uint32_t>& start, F&& f) {
    std::array<long, kDim> lo{}, hi{};
    for (int d = 0; d < kDim; ++d)
        lo[d] = std::max(0L, c[d] - 1), hi[d] = std::min(g.n[d] - 1, c[d] + 1);
    // Cells of one x-row are contiguous after the sort: one index range per row.
    std::array<long, kDim> row_lo = lo, row_hi = lo;
    row_hi[0] = hi[0];
    const long rows_z = kDim == 3 ? hi[kDim - 1] - lo[kDim - 1] + 1 : 1;
    for (long z = 0; z < rows_z; ++z) {
        if constexpr (kDim == 3) row_lo[kDim - 1] = row_hi[kDim - 1] = lo[kDim - 1] + z;
        for (long y = lo[1]; y <= hi[1]; ++y) {
            row_lo[1] = row_hi[1] = y;
            const long k0 = g.flat(row_lo), k1 = g.flat(row_hi);
            for (std::uint32_t j = start[k0]; j < start[k1 + 1]; ++j) f(j);
        }
    }
}

}  // namespace

bool NeighbourSearch::needs_rebuild(const ParticleStore& ps) const {
    const std::size_t n = ps.size();
    if (rebuilds_ == 0 || pos_at_build_.size() != kDim * n) return true;
    const FieldId fp = ps.require(field::pos);
    const double* x[kDim];
    for (int d = 0; d < kDim; ++d) x[d] = ps.data(fp, d);
    const double limit2 = 0.25 * skin_ * skin_;
    const double* p0 = pos_at_build_.data();
    int moved = 0;
#pragma omp parallel for schedule(static) reduction(| : moved)
    for (std::size_t i = 0; i < n; ++i) {
        double r2 = 0;
        for (int d = 0; d < kDim; ++d) {
            const double dd = x[d][i] - p0[kDim * i + d];
            r2 += dd * dd;
        }
        moved |= r2 > limit2 ? 1 : 0;
    }
    return moved != 0;
}

void NeighbourSearch::rebuild(ParticleStore& ps, bool reorder) {
    const std::size_t n = ps.size();
    if (n >= std::numeric_limits<std::uint32_t>::max())
        throw std::length_error("too many particles for 32-bit neighbour indices");
    const FieldId fp = ps.require(field::pos);
    const double rc = radius_ + skin_;

    auto positions = [&](const double** x) {
        for (int d = 0; d < kDim; ++d) x[d] = ps.data(fp, d);
    };
    const double* x[kDim];
    positions(x);

    Grid g;
    Vec lo, hi;
    lo.fill(std::numeric_limits<double>::infinity());
    hi.fill(-std::numeric_limits<double>::infinity());
    int finite = 1;
    for (int d = 0; d < kDim; ++d) {
        double l = lo[d], h = hi[d];
#pragma omp parallel for schedule(static) reduction(min : l) reduction(max : h) reduction(& : finite)
        for (std::size_t i = 0; i < n; ++i) {
            l = std::min(l, x[d][i]), h = std::max(h, x[d][i]);
            finite &= std::isfinite(x[d][i]) ? 1 : 0;
        }
        lo[d] = l, hi[d] = h;
    }
    if (!finite) throw std::runtime_error("a particle position is not finite");
    if (n == 0) lo.fill(0), hi.fill(0);
    g.lo = lo;
    g.inv_cell = 1.0 / rc;
    double cells = 1;  // counted in floating point first: a far-flung particle must not overflow
    for (int d = 0; d < kDim; ++d) cells *= std::floor((hi[d] - lo[d]) * g.inv_cell) + 1;
    if (!(cells <= static_cast<double>(16 * n + 1024))) {
        char buf[160];
        std::snprintf(buf, sizeof buf,
                      "neighbour grid too sparse: %zu particles spread over %.3g cells", n, cells);
        throw std::runtime_error(buf);
    }
    for (int d = 0; d < kDim; ++d) {
        g.n[d] = std::max(1L, static_cast<long>((hi[d] - lo[d]) * g.inv_cell) + 1);
        g.total *= g.n[d];
    }

    // Counting sort of the particles by cell.
    cell_of_.resize(n);
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i)
        cell_of_[i] = static_cast<std::uint32_t>(g.flat(g.coords(x, i)));
    cell_start_.assign(g.total + 1, 0);
    for (std::size_t i = 0; i < n; ++i) ++cell_start_[cell_of_[i] + 1];
    for (long k = 0; k < g.total; ++k) cell_start_[k + 1] += cell_start_[k];
    order_.resize(n);
    {
        std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
        for (std::size_t i = 0; i < n; ++i)
            order_[fill[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
    }
    if (reorder) {
        ps.permute(order_);
        positions(x);
        // Rebuilds are rare (Verlet skin): reallocating these costs less than holding them.
        cell_of_.clear(), cell_of_.shrink_to_fit();
        order_.clear(), order_.shrink_to_fit();
    } else {
        // Without reordering the cell ranges must still index particles: keep the sorted
        // order as an indirection by storing it in the lists directly.
        throw std::logic_error("NeighbourSearch::rebuild without reorder is not supported");
    }

    // Two passes: count, then fill, so that the CSR arrays are allocated once.
    const double rc2 = rc * rc;
    list_.offset.assign(n + 1, 0);
    auto visit = [&](std::size_t i, auto&& emit) {
        std::array<long, kDim> c{};
        for (int d = 0; d < kDim; ++d)
            c[d] = std::clamp(static_cast<long>((x[d][i] - g.lo[d]) * g.inv_cell), 0L, g.n[d] - 1);
        for_neighbour_cells(g, c, cell_start_, [&](std::uint32_t j) {
            if (j == i) return;
            double r2 = 0;
            for (int d = 0; d < kDim; ++d) {
                const double dd = x[d][i] - x[d][j];
                r2 += dd * dd;
            }
            if (r2 < rc2) emit(j);
        });
    };
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        std::uint32_t count = 0;
        visit(i, [&](std::uint32_t) { ++count; });
        list_.offset[i + 1] = count;
    }
    for (std::size_t i = 0; i < n; ++i) list_.offset[i + 1] += list_.offset[i];
    list_.index.resize(list_.offset[n]);
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        std::uint32_t k = list_.offset[i];
        visit(i, [&](std::uint32_t j) { list_.index[k++] = j; });
    }

    pos_at_build_.resize(kDim * n);
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i)
        for (int d = 0; d < kDim; ++d) pos_at_build_[kDim * i + d] = x[d][i];
    ++rebuilds_;
}

void NeighbourSearch::adopt(NeighbourList&& list, std::vector<double>&& positions, bool count) {
    list_ = std::move(list);
    pos_at_build_ = std::move(positions);
    if (count) ++rebuilds_;
}

std::size_t NeighbourSearch::bytes() const {
    return list_.bytes() +
           (order_.capacity() + cell_of_.capacity() + cell_start_.capacity()) *
               sizeof(std::uint32_t) +
           pos_at_build_.capacity() * sizeof(double);
}

NeighbourList brute_force_neighbours(const ParticleStore& ps, double radius) {
    const std::size_t n = ps.size();
    const FieldId fp = ps.require(field::pos);
    NeighbourList nl;
    nl.offset.assign(n + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t j = 0; j < n; ++j) {
            if (i == j) continue;
            double r2 = 0;
            for (int d = 0; d < kDim; ++d) {
                const double dd = ps.data(fp, d)[i] - ps.data(fp, d)[j];
                r2 += dd * dd;
            }
            if (r2 < radius * radius) nl.index.push_back(static_cast<std::uint32_t>(j));
        }
        nl.offset[i + 1] = static_cast<std::uint32_t>(nl.index.size());
    }
    return nl;
}

}  // namespace seisph
