#include "seisph/mpi_comm.hpp"

// C API only (Open MPI and MPICH otherwise pull in their deprecated C++ bindings)
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>

#include <algorithm>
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

Comm::Comm() : impl_(std::make_unique<Impl>()) {
    int init = 0;
    MPI_Initialized(&init);
    if (!init) throw std::logic_error("seisph::mpi::Comm: MPI is not initialised");
    check(MPI_Comm_dup(MPI_COMM_WORLD, &impl_->comm), "MPI_Comm_dup");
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
