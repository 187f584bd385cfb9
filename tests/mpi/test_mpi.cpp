// The MPI layer under a real mpirun (issue 21 section 1): tests/mpi/mpi_check.cpp on 1, 2 and
// 4 ranks (--oversubscribe: more ranks than cores), and on 2 ranks of 2 OpenMP threads each;
// then `mpirun -np N seisph run CASE.toml` against the same case run by one process (no
// mpirun): particles/final.csv and monitors.csv must be the same bytes, and the run must have
// rebuilt its neighbour lists (migrated particles between ranks) on the way.
// As root Open MPI's mpirun refuses to start without OMPI_ALLOW_RUN_AS_ROOT(_CONFIRM); they are
// set for every user (ignored when not root). A machine where mpirun cannot start fails here,
// saying why.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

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

// `seisph run ARGS` by one process (ranks 0) or under mpirun -np ranks; its exit code.
int seisph_run(const std::string& args, int ranks, int threads = 1, const std::string& env = "") {
    const std::string mpiexec = SEISPH_MPIEXEC;
    std::string cmd =
        env + " OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=" +
        std::to_string(threads) + " timeout 300 ";
    if (ranks > 0) cmd += mpiexec + " --oversubscribe -np " + std::to_string(ranks) + " ";
    cmd +=
        std::string(SEISPH_EXE) + " run " + args + " --quiet --threads " + std::to_string(threads);
    const auto r = seisph::test::shell(cmd);
    INFO(cmd);
    INFO(r.output);
    if (r.code == 124) FAIL("the run did not finish within 300 s");
    return r.code;
}

void run_case(const std::string& config, const std::string& sets, int ranks,
              const std::filesystem::path& dir, int threads = 1, const std::string& env = "") {
    REQUIRE(seisph_run((seisph::test::source_dir() / config).string() + " --out " + dir.string() +
                           " --force " + sets,
                       ranks, threads, env) == 0);
}

std::size_t summary_number(const std::filesystem::path& dir, const std::string& key) {
    const std::string s = seisph::test::read_file(dir / "summary.json");
    const auto at = s.find("\"" + key + "\":");
    REQUIRE(at != std::string::npos);
    return std::stoul(s.substr(at + key.size() + 3));
}

// The case on one process, then on each rank count: the same files, byte for byte.
void same_as_one_process(const std::string& name, const std::string& config,
                         const std::string& sets, std::vector<int> ranks, std::size_t min_rebuilds,
                         int threads = 1, const std::string& env = "") {
    const auto base = seisph::test::temp_dir("mpirun-" + name);
    run_case(config, sets, 0, base / "serial");
    const std::size_t rebuilds = summary_number(base / "serial", "neighbour_rebuilds");
    CHECK(rebuilds >= min_rebuilds);  // particles moved between ranks on the way
    const std::string final_csv = seisph::test::read_file(base / "serial/particles/final.csv");
    const std::string monitors = seisph::test::read_file(base / "serial/monitors.csv");
    REQUIRE(final_csv.size() > 1000);
    REQUIRE(monitors.size() > 100);
    CHECK(seisph::test::read_file(base / "serial/summary.json").find("\"mpi\"") ==
          std::string::npos);
    for (int n : ranks) {
        const auto dir = base / ("ranks" + std::to_string(n));
        run_case(config, sets, n, dir, threads, env);
        INFO(n << " ranks of " << threads << " threads, " << dir);
        CHECK(summary_number(dir, "steps") == summary_number(base / "serial", "steps"));
        CHECK(summary_number(dir, "neighbour_rebuilds") == rebuilds);
        CHECK(seisph::test::read_file(dir / "particles/final.csv") == final_csv);
        CHECK(seisph::test::read_file(dir / "monitors.csv") == monitors);
        // the communication of the run in summary.json "mpi" (one process has none)
        CHECK(summary_number(dir, "ranks") == static_cast<std::size_t>(n));
        CHECK((summary_number(dir, "ghosts") > 0) == (n > 1));
        if (!env.empty()) CHECK((summary_number(dir, "rebalances") > 0) == (n > 1));
    }
    std::filesystem::remove_all(base);
}

}  // namespace

TEST_CASE("mpirun -np 1, 2, 4 seisph run: a 2D elastic wave equals one process bit for bit") {
    // a strong pulse (2 m/s) so that particles move past the skin and migrate
    same_as_one_process("elastic", "configs/verification/elastic_wave.toml",
                        "--set stages[0].duration=0.01 --set initial.velocity_pulse.amplitude=2 "
                        "--set output.monitor_interval=0.0005",
                        {1, 2, 4}, 3);
}

TEST_CASE(
    "mpirun -np 2, 4 seisph run: the shaken demo slope (fixity, free field, Drucker-Prager) "
    "equals one process bit for bit") {
    // geostatic 0.1 s, shaking 0.25 s with the record moved to start at 0.1 s, rest 0.05 s:
    // about 430 steps, 12 neighbour rebuilds
    same_as_one_process("slope", "configs/demo/slope_shaken.toml",
                        "--set stages[0].duration=0.1 --set stages[1].duration=0.25 "
                        "--set stages[2].duration=0.05 --set ground_motions.kobe.start_time=0.1",
                        {2, 4}, 5);
}

TEST_CASE(
    "mpirun -np 2 seisph run --threads 2 (hybrid): the shaken slope equals one process of one "
    "thread bit for bit") {
    same_as_one_process("hybrid", "configs/demo/slope_shaken.toml",
                        "--set stages[0].duration=0.1 --set stages[1].duration=0.25 "
                        "--set stages[2].duration=0.05 --set ground_motions.kobe.start_time=0.1",
                        {2}, 5, 2);
}

TEST_CASE(
    "mpirun -np 2, 4 seisph run, rebalancing at every rebuild (SEISPH_REBALANCE_THRESHOLD=0): "
    "the shaken slope equals one process bit for bit") {
    same_as_one_process("rebalance", "configs/demo/slope_shaken.toml",
                        "--set stages[0].duration=0.1 --set stages[1].duration=0.25 "
                        "--set stages[2].duration=0.05 --set ground_motions.kobe.start_time=0.1",
                        {2, 4}, 5, 1, "SEISPH_REBALANCE_THRESHOLD=0");
}

TEST_CASE(
    "mpirun seisph run: a checkpoint resumes on another rank count (2 -> 4, 2 -> one "
    "process, one process -> 2) and ends as the uninterrupted run, bit for bit") {
    const std::string config =
        (seisph::test::source_dir() / "configs/demo/slope_shaken.toml").string();
    const std::string sets =
        " --set stages[0].duration=0.1 --set stages[1].duration=0.25 "
        "--set stages[2].duration=0.05 --set ground_motions.kobe.start_time=0.1";
    const auto base = seisph::test::temp_dir("mpirun-resume");
    run_case("configs/demo/slope_shaken.toml", sets, 0, base / "whole");
    const std::string final_csv = seisph::test::read_file(base / "whole/particles/final.csv");
    const std::string monitors = seisph::test::read_file(base / "whole/monitors.csv");
    struct Leg {
        const char* name;
        int first, second;  // ranks before and after the interruption (0: one process)
    };
    for (const Leg leg : {Leg{"2to4", 2, 4}, Leg{"2to1", 2, 0}, Leg{"1to2", 0, 2}}) {
        INFO(leg.name);
        const auto dir = base / leg.name;
        // --stop-after-steps: checkpoint at step 200 (of 430), exit 130 as after SIGINT
        CHECK(seisph_run(config + " --out " + dir.string() + sets + " --stop-after-steps 200",
                         leg.first) == 130);
        REQUIRE(std::filesystem::exists(dir / "checkpoint.bin"));
        REQUIRE(seisph_run("--resume " + dir.string() + sets, leg.second) == 0);
        CHECK(seisph::test::read_file(dir / "particles/final.csv") == final_csv);
        CHECK(seisph::test::read_file(dir / "monitors.csv") == monitors);
    }
    std::filesystem::remove_all(base);
}

#ifdef SEISPH_TEST_3D
TEST_CASE(
    "mpirun -np 2, 4 seisph run: a 3D P wave with momentum_correction equals one process "
    "bit for bit") {
    same_as_one_process("p_wave_3d", "configs/verification/3d/p_wave.toml",
                        "--set stages[0].duration=0.006 --set initial.velocity_pulse.amplitude=2 "
                        "--set discretisation.momentum_correction=true "
                        "--set output.monitor_interval=0.0005",
                        {2, 4}, 2);
}
#endif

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
