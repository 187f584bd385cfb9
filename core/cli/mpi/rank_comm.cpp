// The engine's RankComm over MPI_COMM_WORLD (seisph::mpi::Comm, plus the gathers the outputs
// need), for `mpirun -np N seisph run CASE.toml`.
#include <cstdlib>
#include <iostream>

#include "../mpi_run.hpp"
#include "seisph/mpi_comm.hpp"

#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>

namespace seisph::cli {

namespace {

class WorldComm final : public RankComm {
  public:
    int rank() const override { return rank_; }
    int size() const override { return size_; }
    double min(double v) const override { return comm_.min(v); }
    double max(double v) const override { return comm_.max(v); }
    std::uint64_t sum(std::uint64_t v) const override { return comm_.sum(v); }
    bool any(bool v) const override { return comm_.any(v); }
    void exchange(const decomp::RankPlan& plan, std::span<double* const> c) const override {
        comm_.exchange(plan, c);
    }
    void migrate(RankParticles& p, std::span<const std::int32_t> dest) const override {
        mpi::Particles q;
        q.id.swap(p.id), q.column.swap(p.column);
        comm_.migrate(q, dest);
        p.id.swap(q.id), p.column.swap(q.column);
    }
    decomp::RankPlan halo_plan(int dim, std::span<const double* const> x, std::size_t n,
                               std::span<const std::uint32_t> id, double w) const override {
        return comm_.halo_plan(dim, x, n, id, w);
    }
    decomp::Decomposition rcb(int dim, std::span<const double* const> x, std::size_t n,
                              int parts) const override {
        return comm_.rcb(dim, x, n, nullptr, parts);
    }
    std::vector<double> gather(std::span<const double> v) const override {
        const int n = static_cast<int>(v.size());
        std::vector<int> counts(rank_ == 0 ? size_ : 0), disp(counts.size());
        MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
        std::vector<double> out;
        if (rank_ == 0) {
            int total = 0;
            for (int r = 0; r < size_; ++r) disp[r] = total, total += counts[r];
            out.resize(static_cast<std::size_t>(total));
        }
        MPI_Gatherv(v.data(), n, MPI_DOUBLE, out.data(), counts.data(), disp.data(), MPI_DOUBLE, 0,
                    MPI_COMM_WORLD);
        return out;
    }
    void broadcast(std::vector<double>& v) const override {
        unsigned long long n = v.size();
        MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
        v.resize(n);
        MPI_Bcast(v.data(), static_cast<int>(n), MPI_DOUBLE, 0, MPI_COMM_WORLD);
    }
    std::pair<int, std::string> first_error(int code, const std::string& msg) const override {
        std::vector<int> codes(size_);
        MPI_Allgather(&code, 1, MPI_INT, codes.data(), 1, MPI_INT, MPI_COMM_WORLD);
        int from = -1;
        for (int r = 0; r < size_ && from < 0; ++r)
            if (codes[r] != 0) from = r;
        if (from < 0) return {0, {}};
        int len = rank_ == from ? static_cast<int>(msg.size()) : 0;
        MPI_Bcast(&len, 1, MPI_INT, from, MPI_COMM_WORLD);
        std::string text(static_cast<std::size_t>(len), '\0');
        if (rank_ == from) text = msg;
        MPI_Bcast(text.data(), len, MPI_CHAR, from, MPI_COMM_WORLD);
        return {codes[from], text};
    }

  private:
    mpi::Comm comm_;
    int rank_ = comm_.rank(), size_ = comm_.size();
};

class Session final : public MpiSession {
  public:
    Session() : env_(argc_, argv_) { comm_ = std::make_unique<WorldComm>(); }
    ~Session() override { comm_.reset(); }
    RankComm& comm() override { return *comm_; }
    [[noreturn]] void abort(int code) override {
        std::cerr.flush();
        MPI_Abort(MPI_COMM_WORLD, code);
        std::_Exit(code);
    }

  private:
    int argc_ = 0;
    char** argv_ = nullptr;
    mpi::Environment env_;
    std::unique_ptr<WorldComm> comm_;
};

}  // namespace

std::unique_ptr<MpiSession> start_mpi() {
    return std::make_unique<Session>();
}

}  // namespace seisph::cli
