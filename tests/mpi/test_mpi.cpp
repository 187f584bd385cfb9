// The MPI layer under a real mpirun (issue 21 section 1): tests/mpi/mpi_check.cpp on 1, 2 and
// 4 ranks (--oversubscribe: more ranks than cores), and on 2 ranks of 2 OpenMP threads each.
// As root Open MPI's mpirun refuses to start without OMPI_ALLOW_RUN_AS_ROOT(_CONFIRM); they are
// set for every user (ignored when not root). A machine where mpirun cannot start fails here,
// saying why.
#include <doctest/doctest.h>

#include <filesystem>
#include <string>

#include "../test_util.hpp"

namespace {

void run_ranks(int ranks, int threads) {
    const std::string mpiexec = SEISPH_MPIEXEC;
    if (mpiexec.empty() || !std::filesystem::exists(mpiexec))
        FAIL("mpirun not found (CMake's MPIEXEC_EXECUTABLE is '" << mpiexec
                                                                 << "'): install openmpi-bin");
    const std::string cmd =
        "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
        "OMP_NUM_THREADS=" +
        std::to_string(threads) + " timeout 120 " + mpiexec + " --oversubscribe -np " +
        std::to_string(ranks) + " " + SEISPH_MPI_CHECK;
    const auto r = seisph::test::shell(cmd);
    INFO(cmd);
    INFO(r.output);
    if (r.code == 124) FAIL("mpirun did not finish within 120 s");
    REQUIRE(r.code == 0);
    CHECK(r.output.find("mpi_check: " + std::to_string(ranks) + " ranks (" +
                        std::to_string(threads) + " threads each): all checks passed") !=
          std::string::npos);
}

}  // namespace

TEST_CASE("mpirun -np 1: ghosts, migration and reductions equal the serial ones") {
    run_ranks(1, 1);
}
TEST_CASE("mpirun -np 2: ghosts, migration and reductions equal the serial ones") {
    run_ranks(2, 1);
}
TEST_CASE("mpirun -np 4 --oversubscribe: ghosts, migration and reductions equal the serial ones") {
    run_ranks(4, 1);
}
TEST_CASE("mpirun -np 2 with 2 OpenMP threads per rank (hybrid)") {
    run_ranks(2, 2);
}
