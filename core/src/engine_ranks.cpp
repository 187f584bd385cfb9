// A run across MPI ranks (issue 21 section 1): Engine::distribute keeps this rank's part of the
// particles, the neighbour rebuild migrates particles and lays out the ghosts, the step
// exchanges the ghost fields each pass reads (sync_before / sync_after), and with_global_view
// gathers every particle to rank 0 for the observers. The core has no MPI: RankComm is given.
//
// Bitwise equality with one process. A pair sum runs over the neighbour list in its order, and
// one process's lists are in the order of its store, which each rebuild sorts by cell, stably
// (neighbours.cpp): within a cell the particles keep the order of the previous rebuild. Each
// rank therefore carries an order key per particle (Ranks::key) that orders particles as one
// process holds them: at a rebuild it sorts its owned and ghost particles by (cell of the
// global grid, key) and builds its owned particles' lists in exactly one process's cell-row
// order; the new key is (cell, rank within the cell). The rank within a cell needs every
// particle of the cell, so the ghost layer is sqrt(D) times the list radius wide (a cell is
// one list radius across). Sums over particles (the kinetic energy) are taken on rank 0 in the
// key order, in one process's chunks.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numeric>

#include "engine_internal.hpp"
#include "seisph/engine.hpp"

namespace seisph {

namespace {
using detail::ScopedTimer;

// The store's columns, the attributes as doubles, then every field component.
constexpr int kAttrs = 5;  // key, kind, material, group, id

std::vector<double*> field_columns(ParticleStore& ps) {
    std::vector<double*> c;
    for (FieldId f = 0; f < ps.field_count(); ++f)
        for (int k = 0; k < ps.components(f); ++k) c.push_back(ps.data(f, k));
    return c;
}
}  // namespace

int Engine::rank() const {
    return dist_ ? dist_->comm->rank() : 0;
}

std::optional<RankReport> Engine::rank_report() const {
    if (!dist_) return std::nullopt;
    return dist_->report;
}

void Engine::distribute(RankComm& comm) {
    if (dist_) throw std::logic_error("Engine::distribute: called twice");
    if (second_order_)
        throw InputError(
            "stabilisation.second_order_correction = true is not supported across MPI ranks "
            "yet (its moments are not exchanged); run the case without mpirun, or set it false");
    dist_ = std::make_unique<Ranks>();
    dist_->comm = &comm;
    dist_->report.ranks = comm.size();
    // The imbalance above which a rebuild bisects the particles anew (every rank reads the
    // same environment from mpirun): SEISPH_REBALANCE_THRESHOLD, default 1.1 (10 % above the
    // mean); 0 rebalances at every rebuild (the tests).
    dist_->report.rebalance_threshold = 1.1;
    if (const char* t = std::getenv("SEISPH_REBALANCE_THRESHOLD")) {
        char* end = nullptr;
        const double v = std::strtod(t, &end);
        if (end == t || *end != '\0' || !(v >= 0) || !std::isfinite(v))
            throw InputError(std::string("SEISPH_REBALANCE_THRESHOLD = '") + t +
                             "': not a number >= 0 (the imbalance, most owned particles on a "
                             "rank over the mean, above which a neighbour rebuild rebalances; "
                             "default 1.1)");
        dist_->report.rebalance_threshold = v;
    }
    const std::size_t n = ps_.size();
    // The bisection of every particle, indexed by id (stable across reorders); plane cuts only
    // (a lattice plane goes to one side), so that owner_of places a moved particle by its
    // position alone.
    std::vector<double> xs[kDim];
    for (int d = 0; d < kDim; ++d) {
        xs[d].resize(n);
        const double* x = ps_.data(f_pos_, d);
        for (std::size_t i = 0; i < n; ++i) xs[d][ps_.id[i]] = x[i];
    }
    decomp::Points<double> pts;
    pts.dim = kDim, pts.n = n;
    for (int d = 0; d < kDim; ++d) pts.x[d] = xs[d].data();
    decomp::RcbOptions opt;
    opt.plane_tolerance = 1.0;
    dist_->cuts = decomp::rcb(pts, comm.size(), opt);
    // A resumed run: the lists are those of the positions at the last rebuild, where load_state
    // left the store's order (the checkpoint is one process's state, whatever ranks wrote it);
    // the current positions come back after them.
    std::vector<double> now[kDim];
    if (resumed_) {
        const std::vector<double>& built = search_->positions_at_build();
        for (int d = 0; d < kDim; ++d) {
            now[d].resize(n);
            double* x = ps_.data(f_pos_, d);
            for (std::size_t i = 0; i < n; ++i)
                now[d][ps_.id[i]] = x[i], x[i] = built[kDim * i + d];
        }
    }
    // Keep this rank's part, in the store's order (the key: the index in one process's store).
    std::vector<std::uint32_t> order;
    order.reserve(n);
    std::vector<std::uint64_t> key;
    for (int pass = 0; pass < 2; ++pass)
        for (std::size_t i = 0; i < n; ++i)
            if ((dist_->cuts.owner[ps_.id[i]] == comm.rank()) == (pass == 0)) {
                if (pass == 0) key.push_back(i);
                order.push_back(static_cast<std::uint32_t>(i));
            }
    ps_.permute(order);
    ps_.resize(key.size());
    ps_.set_owned(key.size());
    dist_->key = std::move(key);
    // The lists of the last rebuild (at set-up) for this rank: not a rebuild of the run.
    {
        ScopedTimer timer{stats_.timers.seconds[PhaseTimers::neighbours]};
        rebuild_distributed(false, false);
    }
    if (resumed_)
        for (int d = 0; d < kDim; ++d) {
            double* x = ps_.data(f_pos_, d);
            for (std::size_t i = 0; i < ps_.size(); ++i) x[i] = now[d][ps_.id[i]];
        }
    index_owned();
}

bool Engine::needs_rebuild_distributed() const {
    const std::size_t n = ps_.owned();
    const std::vector<double>& p0 = search_->positions_at_build();
    bool moved = p0.size() != kDim * n;
    if (!moved) {
        const double* x[kDim];
        for (int d = 0; d < kDim; ++d) x[d] = ps_.data(f_pos_, d);
        const double limit2 = 0.25 * search_->skin() * search_->skin();
        int m = 0;
#pragma omp parallel for schedule(static) reduction(| : m)
        for (std::size_t i = 0; i < n; ++i) {
            double r2 = 0;
            for (int d = 0; d < kDim; ++d) {
                const double dd = x[d][i] - p0[kDim * i + d];
                r2 += dd * dd;
            }
            m |= r2 > limit2 ? 1 : 0;
        }
        moved = m != 0;
    }
    ScopedTimer timer{dist_->report.reduce_s};
    return dist_->comm->any(moved);
}

void Engine::rebuild_distributed(bool migrate, bool count) {
    ScopedTimer timer{dist_->report.rebuild_s};
    const RankComm& comm = *dist_->comm;
    std::size_t n = ps_.owned();
    ps_.resize(n);  // the ghosts go; the new plan brings them back
    if (migrate) {
        // Every owned particle to the rank whose region of the cut tree holds it now; when
        // the last rebuild left the ranks unbalanced, a new bisection first (Comm::rcb: its
        // result depends on the particles only, not on where they are now).
        std::vector<std::int32_t> dest(n);
        {
            const double* x[kDim];
            for (int d = 0; d < kDim; ++d) x[d] = ps_.data(f_pos_, d);
            if (comm.size() > 1 && dist_->report.imbalance > dist_->report.rebalance_threshold) {
                dist_->cuts =
                    comm.rcb(kDim, std::span<const double* const>(x, kDim), n, comm.size());
                std::copy(dist_->cuts.owner.begin(), dist_->cuts.owner.end(), dest.begin());
                ++dist_->report.rebalances;
            } else {
                for (std::size_t i = 0; i < n; ++i) {
                    double p[3] = {0, 0, 0};
                    for (int d = 0; d < kDim; ++d) p[d] = x[d][i];
                    dest[i] = dist_->cuts.owner_of(p);
                }
            }
        }
        RankParticles rp;
        rp.id.assign(ps_.id.begin(), ps_.id.end());
        const std::vector<double*> cols = field_columns(ps_);
        rp.column.resize(kAttrs + cols.size());
        for (auto& c : rp.column) c.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            rp.column[0][i] = static_cast<double>(dist_->key[i]);
            rp.column[1][i] = static_cast<double>(static_cast<int>(ps_.kind[i]));
            rp.column[2][i] = ps_.material[i];
            rp.column[3][i] = ps_.group[i];
            rp.column[4][i] = ps_.id[i];
        }
        for (std::size_t c = 0; c < cols.size(); ++c)
            std::copy_n(cols[c], n, rp.column[kAttrs + c].data());
        comm.migrate(rp, dest);
        n = rp.id.size();
        ps_.resize(n);
        ps_.set_owned(n);
        dist_->key.resize(n);
        const std::vector<double*> to = field_columns(ps_);
        for (std::size_t i = 0; i < n; ++i) {
            dist_->key[i] = static_cast<std::uint64_t>(rp.column[0][i]);
            ps_.kind[i] = static_cast<Kind>(static_cast<int>(rp.column[1][i]));
            ps_.material[i] = static_cast<std::uint8_t>(rp.column[2][i]);
            ps_.group[i] = static_cast<std::uint16_t>(rp.column[3][i]);
            ps_.id[i] = static_cast<std::uint32_t>(rp.column[4][i]);
        }
        for (std::size_t c = 0; c < to.size(); ++c)
            std::copy_n(rp.column[kAttrs + c].data(), n, to[c]);
    }

    // One process's grid: its box over every particle, cells of the list radius.
    const double rc = search_->radius() + search_->skin();
    const double* x[kDim];
    for (int d = 0; d < kDim; ++d) x[d] = ps_.data(f_pos_, d);
    Vec lo, hi;
    bool finite = true;
    for (int d = 0; d < kDim; ++d) {
        double l = std::numeric_limits<double>::infinity(), h = -l;
        for (std::size_t i = 0; i < n; ++i) {
            l = std::min(l, x[d][i]), h = std::max(h, x[d][i]);
            finite = finite && std::isfinite(x[d][i]);
        }
        lo[d] = comm.min(l), hi[d] = comm.max(h);
    }
    if (comm.any(!finite))
        throw NumericalError("neighbour search failed: a particle position is not finite");
    const std::uint64_t total = comm.sum(std::uint64_t{n});
    const double inv_cell = 1.0 / rc;
    double cells = 1;
    for (int d = 0; d < kDim; ++d) cells *= std::floor((hi[d] - lo[d]) * inv_cell) + 1;
    if (!(cells <= static_cast<double>(16 * total + 1024))) {
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "neighbour search failed: neighbour grid too sparse: %llu particles spread "
                      "over %.3g cells",
                      static_cast<unsigned long long>(total), cells);
        throw NumericalError(buf);
    }
    std::array<long, kDim> gn{};
    for (int d = 0; d < kDim; ++d)
        gn[d] = std::max(1L, static_cast<long>((hi[d] - lo[d]) * inv_cell) + 1);

    // The owned particles in one process's order, (cell, key): neighbours near in memory.
    {
        std::vector<long> oc(n);
        for (std::size_t i = 0; i < n; ++i) {
            long k = 0;
            for (int d = kDim - 1; d >= 0; --d)
                k = k * gn[d] +
                    std::clamp(static_cast<long>((x[d][i] - lo[d]) * inv_cell), 0L, gn[d] - 1);
            oc[i] = k;
        }
        std::vector<std::uint32_t> ord(n);
        std::iota(ord.begin(), ord.end(), 0u);
        const std::vector<std::uint64_t>& key = dist_->key;
        std::sort(ord.begin(), ord.end(), [&](std::uint32_t a, std::uint32_t b) {
            return oc[a] != oc[b] ? oc[a] < oc[b] : key[a] < key[b];
        });
        ps_.permute(ord);
        std::vector<std::uint64_t> k2(n);
        for (std::size_t i = 0; i < n; ++i) k2[i] = key[ord[i]];
        dist_->key.swap(k2);
        for (int d = 0; d < kDim; ++d) x[d] = ps_.data(f_pos_, d);
    }

    // The ghosts: every particle of another rank that shares a cell with one of ours or lies
    // within the list radius of one (a cell's diagonal, sqrt(D) rc, covers both).
    const double width = std::sqrt(static_cast<double>(kDim)) * rc * (1 + 1e-6);
    dist_->plan = comm.halo_plan(kDim, std::span<const double* const>(x, kDim), n,
                                 std::span<const std::uint32_t>(ps_.id.data(), n), width);
    const decomp::RankPlan& plan = dist_->plan;
    const std::size_t m = plan.size();
    dist_->report.imbalance =
        total > 0 ? comm.max(static_cast<double>(n)) * comm.size() / static_cast<double>(total)
                  : 1.0;
    dist_->report.ghosts = comm.sum(std::uint64_t{m - n});
    ps_.resize(m);
    ps_.set_owned(n);
    {
        std::vector<double*> cols = field_columns(ps_);
        std::vector<std::vector<double>> attr(kAttrs, std::vector<double>(m, 0.0));
        for (std::size_t i = 0; i < n; ++i) {
            attr[0][i] = static_cast<double>(dist_->key[i]);
            attr[1][i] = static_cast<double>(static_cast<int>(ps_.kind[i]));
            attr[2][i] = ps_.material[i];
            attr[3][i] = ps_.group[i];
            attr[4][i] = ps_.id[i];
        }
        for (auto& a : attr) cols.push_back(a.data());
        comm.exchange(plan, cols);
        dist_->key.resize(m);
        for (std::size_t i = n; i < m; ++i) {
            dist_->key[i] = static_cast<std::uint64_t>(attr[0][i]);
            ps_.kind[i] = static_cast<Kind>(static_cast<int>(attr[1][i]));
            ps_.material[i] = static_cast<std::uint8_t>(attr[2][i]);
            ps_.group[i] = static_cast<std::uint16_t>(attr[3][i]);
            ps_.id[i] = static_cast<std::uint32_t>(attr[4][i]);
        }
    }
    for (int d = 0; d < kDim; ++d) x[d] = ps_.data(f_pos_, d);

    // Cells of every local particle (owned and ghosts), sorted by (cell, key): one process's
    // store order restricted to this rank's particles.
    std::vector<std::array<long, kDim>> cc(m);
    std::array<long, kDim> clo, chi;
    clo.fill(std::numeric_limits<long>::max()), chi.fill(std::numeric_limits<long>::min());
    for (std::size_t i = 0; i < m; ++i)
        for (int d = 0; d < kDim; ++d) {
            cc[i][d] = std::clamp(static_cast<long>((x[d][i] - lo[d]) * inv_cell), 0L, gn[d] - 1);
            clo[d] = std::min(clo[d], cc[i][d]), chi[d] = std::max(chi[d], cc[i][d]);
        }
    if (m == 0) clo.fill(0), chi.fill(0);
    std::array<long, kDim> ln{};
    long ltotal = 1;
    for (int d = 0; d < kDim; ++d) ln[d] = chi[d] - clo[d] + 1, ltotal *= ln[d];
    auto local_flat = [&](const std::array<long, kDim>& c) {
        long k = 0;
        for (int d = kDim - 1; d >= 0; --d) k = k * ln[d] + (c[d] - clo[d]);
        return k;
    };
    auto global_flat = [&](const std::array<long, kDim>& c) {
        long k = 0;
        for (int d = kDim - 1; d >= 0; --d) k = k * gn[d] + c[d];
        return k;
    };
    std::vector<long> cell(m);
    for (std::size_t i = 0; i < m; ++i) cell[i] = local_flat(cc[i]);
    std::vector<std::uint32_t> sorted(m);
    std::iota(sorted.begin(), sorted.end(), 0u);
    std::sort(sorted.begin(), sorted.end(), [&](std::uint32_t a, std::uint32_t b) {
        return cell[a] != cell[b] ? cell[a] < cell[b] : dist_->key[a] < dist_->key[b];
    });
    std::vector<std::uint32_t> start(static_cast<std::size_t>(ltotal) + 1, 0);
    for (std::size_t i = 0; i < m; ++i) ++start[cell[i] + 1];
    for (long k = 0; k < ltotal; ++k) start[k + 1] += start[k];

    // The owned particles' lists, visiting cells as neighbours.cpp does (rows of x, y then z).
    const double rc2 = rc * rc;
    auto visit = [&](std::size_t i, auto&& emit) {
        std::array<long, kDim> a{}, b{};
        for (int d = 0; d < kDim; ++d)
            a[d] = std::max(clo[d], cc[i][d] - 1), b[d] = std::min(chi[d], cc[i][d] + 1);
        std::array<long, kDim> row_lo = a, row_hi = a;
        row_hi[0] = b[0];
        const long zr = kDim == 3 ? b[kDim - 1] - a[kDim - 1] + 1 : 1;
        for (long z = 0; z < zr; ++z) {
            if constexpr (kDim == 3) row_lo[kDim - 1] = row_hi[kDim - 1] = a[kDim - 1] + z;
            for (long y = a[1]; y <= b[1]; ++y) {
                row_lo[1] = row_hi[1] = y;
                const long k0 = local_flat(row_lo), k1 = local_flat(row_hi);
                for (std::uint32_t s = start[k0]; s < start[k1 + 1]; ++s) {
                    const std::uint32_t j = sorted[s];
                    if (j == i) continue;
                    double r2 = 0;
                    for (int d = 0; d < kDim; ++d) {
                        const double dd = x[d][i] - x[d][j];
                        r2 += dd * dd;
                    }
                    if (r2 < rc2) emit(j);
                }
            }
        }
    };
    NeighbourList list;
    list.offset.assign(n + 1, 0);
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        std::uint32_t c = 0;
        visit(i, [&](std::uint32_t) { ++c; });
        list.offset[i + 1] = c;
    }
    for (std::size_t i = 0; i < n; ++i) list.offset[i + 1] += list.offset[i];
    list.index.resize(list.offset[n]);
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        std::uint32_t k = list.offset[i];
        visit(i, [&](std::uint32_t j) { list.index[k++] = j; });
    }

    // The new keys: (cell, rank in the cell), which orders as one process's store now does.
    // Every particle of an owned particle's cell is here (the ghost width), so the rank is
    // global.
    std::uint64_t most = 1;
    for (long k = 0; k < ltotal; ++k) most = std::max<std::uint64_t>(most, start[k + 1] - start[k]);
    most = static_cast<std::uint64_t>(comm.max(static_cast<double>(most)));
    std::vector<std::uint64_t> key(n);
    for (long k = 0; k < ltotal; ++k)
        for (std::uint32_t s = start[k]; s < start[k + 1]; ++s) {
            const std::uint32_t i = sorted[s];
            if (i < n)
                key[i] = static_cast<std::uint64_t>(global_flat(cc[i])) * most + (s - start[k]);
        }
    for (std::size_t i = 0; i < n; ++i) dist_->key[i] = key[i];

    std::vector<double> p0(kDim * n);
    for (std::size_t i = 0; i < n; ++i)
        for (int d = 0; d < kDim; ++d) p0[kDim * i + d] = x[d][i];
    search_->adopt(std::move(list), std::move(p0), count);
    // Everything a step reads of a ghost was exchanged with it.
    dist_->state_synced = dist_->vel_synced = true;
}

void Engine::sync(std::initializer_list<FieldId> fields) {
    ScopedTimer timer{dist_->report.exchange_s};
    std::vector<double*> cols;
    for (const FieldId f : fields)
        if (f >= 0)
            for (int k = 0; k < ps_.components(f); ++k) cols.push_back(ps_.data(f, k));
    dist_->comm->exchange(dist_->plan, cols);
}

// The ghost exchanges of a step: what each pass reads of its neighbours, just before it.
void Engine::sync_before(StepPhase p) {
    using P = StepPhase;
    switch (p) {
        case P::boundaries_pre:
        case P::artificial_stress:
        case P::gradient_correction:
        case P::forces:
            // Positions (drift, the boundaries' motion), velocity, density and the stress
            // (with Rayleigh's viscous part): what the walls extrapolate and the pairs read.
            if (!dist_->state_synced) sync({f_pos_, f_vel_, f_rho_, f_stress_});
            dist_->state_synced = true;
            if (p == P::forces) sync({art_stress_ ? f_art_ : -1, f_kc_});
            break;
        case P::kick:
            dist_->vel_synced = false;
            break;
        case P::boundaries_after_kick:
        case P::rates:
            if (!dist_->vel_synced) sync({f_vel_});  // the kicked velocity
            dist_->vel_synced = true;
            break;
        case P::regularisation:
            if ((stats_.steps + 1) % case_.stabilisation.regularisation_every == 0)
                sync({f_stress_});
            break;
        default:
            break;
    }
}

void Engine::sync_after(StepPhase p) {
    using P = StepPhase;
    switch (p) {
        case P::time_step: {
            ScopedTimer timer{dist_->report.reduce_s};
            dt_ = dist_->comm->min(dt_);
            break;
        }
        case P::boundaries_pre:
            sync({f_vel_, f_stress_});  // the walls' virtual state
            break;
        case P::boundaries_after_kick:
            sync({f_vel_});
            break;
        default:
            break;
    }
}

// One process's kinetic_energy (chunks of 4096 particles in store order, summed in order) from
// every rank's particles, on rank 0, in the key order.
double Engine::global_kinetic_energy() const {
    ScopedTimer timer{dist_->report.gather_s};
    const std::size_t n = ps_.owned();
    const double* m = ps_.data(f_mass_);
    const double* v[kDim];
    for (int d = 0; d < kDim; ++d) v[d] = ps_.data(f_vel_, d);
    std::vector<double> mine(2 * n);
    for (std::size_t i = 0; i < n; ++i) {
        double e = -1;  // not soil
        if (ps_.kind[i] == Kind::soil) {
            double v2 = 0;
            for (int d = 0; d < kDim; ++d) v2 += v[d][i] * v[d][i];
            e = 0.5 * m[i] * v2;
        }
        mine[2 * i] = static_cast<double>(dist_->key[i]), mine[2 * i + 1] = e;
    }
    const std::vector<double> all = dist_->comm->gather(mine);
    std::vector<double> result(1, 0.0);
    if (rank() == 0) {
        const std::size_t total = all.size() / 2, chunk = 4096;
        std::vector<std::uint32_t> order(total);
        std::iota(order.begin(), order.end(), 0u);
        std::sort(order.begin(), order.end(),
                  [&](std::uint32_t a, std::uint32_t b) { return all[2 * a] < all[2 * b]; });
        double sum = 0;
        for (std::size_t c = 0; c * chunk < total; ++c) {
            double e = 0;
            for (std::size_t i = c * chunk; i < std::min(total, (c + 1) * chunk); ++i)
                if (all[2 * order[i] + 1] >= 0) e += all[2 * order[i] + 1];
            sum += e;
        }
        result[0] = sum;
    }
    dist_->comm->broadcast(result);
    return result[0];
}

void Engine::with_global_view(const std::function<void()>& f) {
    if (!dist_ || dist_->viewing) {
        f();
        return;
    }
    std::optional<ScopedTimer> timer;
    timer.emplace(dist_->report.gather_s);
    const std::size_t n = ps_.owned();
    const std::vector<double*> cols = field_columns(ps_);
    const std::size_t stride = kAttrs + cols.size() + kDim;  // + the position at the rebuild
    const std::vector<double>& built = search_->positions_at_build();
    std::vector<double> mine(stride * n);
    for (std::size_t i = 0; i < n; ++i) {
        double* r = mine.data() + stride * i;
        r[0] = static_cast<double>(dist_->key[i]);
        r[1] = static_cast<double>(static_cast<int>(ps_.kind[i]));
        r[2] = ps_.material[i], r[3] = ps_.group[i], r[4] = ps_.id[i];
        for (std::size_t c = 0; c < cols.size(); ++c) r[kAttrs + c] = cols[c][i];
        for (int d = 0; d < kDim; ++d) r[kAttrs + cols.size() + d] = built[kDim * i + d];
    }
    const std::vector<double> all = dist_->comm->gather(mine);
    if (rank() != 0) return;
    const std::size_t total = all.size() / stride;
    std::vector<std::uint32_t> order(total);
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(),
              [&](std::uint32_t a, std::uint32_t b) { return all[stride * a] < all[stride * b]; });
    ParticleStore full = ps_;
    full.resize(total);
    full.set_owned(total);
    const std::vector<double*> to = field_columns(full);
    for (std::size_t i = 0; i < total; ++i) {
        const double* r = all.data() + stride * order[i];
        full.kind[i] = static_cast<Kind>(static_cast<int>(r[1]));
        full.material[i] = static_cast<std::uint8_t>(r[2]);
        full.group[i] = static_cast<std::uint16_t>(r[3]);
        full.id[i] = static_cast<std::uint32_t>(r[4]);
        for (std::size_t c = 0; c < to.size(); ++c) to[c][i] = r[kAttrs + c];
    }
    dist_->view_built.resize(kDim * total);
    for (std::size_t i = 0; i < total; ++i)
        for (int d = 0; d < kDim; ++d)
            dist_->view_built[kDim * i + d] = all[stride * order[i] + kAttrs + to.size() + d];
    std::swap(ps_, full);
    std::vector<std::uint32_t> mon = monitor_index_;
    for (std::size_t k = 0; k < monitor_ids_.size(); ++k)
        for (std::size_t i = 0; i < total; ++i)
            if (ps_.id[i] == monitor_ids_[k]) monitor_index_[k] = static_cast<std::uint32_t>(i);
    struct Restore {
        Engine& e;
        ParticleStore& full;
        std::vector<std::uint32_t>& mon;
        ~Restore() {
            std::swap(e.ps_, full);
            e.monitor_index_.swap(mon);
            e.dist_->viewing = false;
            e.dist_->view_built = {};
        }
    } restore{*this, full, mon};
    dist_->viewing = true;
    timer.reset();  // the gather and the view's set-up; f's own time is the observers'
    f();
}

}  // namespace seisph
