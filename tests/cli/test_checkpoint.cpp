// Checkpoints and restart, interruption by signals, early stop at rest (issue 7 items 1-2,
// issue 6 item 3), through the command line as a user meets them.
#include <doctest/doctest.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <thread>

#include "../test_util.hpp"
#include "seisph/engine.hpp"
#include "seisph/errors.hpp"

extern char** environ;

namespace fs = std::filesystem;
using namespace seisph;

namespace {
using Result = test::CliResult;

Result cli(const std::string& args) {
    return test::seisph_cli(args);
}

std::string ck_case() {
    return (test::source_dir() / "tests/data/checkpoint_case.toml").string();
}

bool same_file(const fs::path& a, const fs::path& b) {
    const std::string x = test::read_file(a), y = test::read_file(b);
    return !x.empty() && x == y;
}

// Outputs that must not depend on whether the run was interrupted.
void check_same_outputs(const fs::path& a, const fs::path& b) {
    for (const char* f : {"particles/final.csv", "monitors.csv", "vtk/final.vtu",
                          "vtk/snap_00000.vtu", "vtk/snap_00004.vtu", "case.pvd"}) {
        INFO(f);
        CHECK(same_file(a / f, b / f));
    }
}

std::string summary(const fs::path& dir) {
    return test::read_file(dir / "summary.json");
}
}  // namespace

TEST_CASE(
    "a run stopped and resumed from its checkpoint reproduces the uninterrupted run bit for bit") {
    // Two stages (K0 + critical damping + reset_displacement, then shaking with Drucker-Prager,
    // MLS regularisation, XSPH), fixity base, free-field sides, 14 neighbour-list rebuilds.
    const fs::path tmp = test::temp_dir("ckpt");
    const std::string common = " --quiet --threads 1 --out ";
    REQUIRE(cli("run " + ck_case() + common + (tmp / "straight").string()).code == 0);
    const std::string straight = summary(tmp / "straight");
    REQUIRE(straight.find("\"status\": \"ok\"") != std::string::npos);

    // Each variant below resumes into its own directory and must give the straight run's files.
    {
        INFO("stopped after a step in the shaking stage (as by SIGINT), resumed");
        const fs::path dir = tmp / "stopped";
        const Result stop =
            cli("run " + ck_case() + common + dir.string() + " --stop-after-steps 777");
        CHECK(stop.code == 130);
        CHECK(summary(dir).find("\"status\": \"interrupted\"") != std::string::npos);
        CHECK(summary(dir).find("\"steps\": 777") != std::string::npos);
        REQUIRE(fs::exists(dir / "checkpoint.bin"));
        const Result res = cli("run --resume " + dir.string() + " --quiet --threads 1");
        INFO(res.output);
        REQUIRE(res.code == 0);
        CHECK(summary(dir).find("\"status\": \"ok\"") != std::string::npos);
        check_same_outputs(tmp / "straight", dir);
    }
    {
        INFO(
            "crashed without warning after a periodic checkpoint (simulated time), resumed from "
            "it");
        const fs::path dir = tmp / "crashed";
        const Result crash = cli("run " + ck_case() + common + dir.string() +
                                 " --set output.checkpoint_interval=0.1 --crash-after-steps 1300");
        CHECK(crash.code == 99);  // the test hook's _Exit: no summary, no final files
        CHECK(!fs::exists(dir / "summary.json"));
        REQUIRE(fs::exists(dir / "checkpoint.bin"));
        const Result res = cli("run --resume " + dir.string() + " --quiet --threads 1");
        INFO(res.output);
        REQUIRE(res.code == 0);
        check_same_outputs(tmp / "straight", dir);
    }
    {
        INFO("crashed after wall-clock checkpoints (every step here), resumed from the last");
        const fs::path dir = tmp / "crashed_wall";
        CHECK(cli("run " + ck_case() + common + dir.string() +
                  " --set output.checkpoint_wall_s=1e-6 --crash-after-steps 60")
                  .code == 99);
        REQUIRE(fs::exists(dir / "checkpoint.bin"));
        CHECK(!fs::exists(dir / "checkpoint.bin.tmp"));
        REQUIRE(cli("run --resume " + dir.string() +
                    " --quiet --threads 1 --set output.checkpoint_wall_s=0")
                    .code == 0);
        check_same_outputs(tmp / "straight", dir);
    }
    {
        INFO(
            "stopped in the first stage on 2 threads, resumed on 1: the 1-thread bits (order-free "
            "sums)");
        const fs::path dir = tmp / "stopped2";
        CHECK(cli("run " + ck_case() + " --quiet --threads 2 --out " + dir.string() +
                  " --stop-after-steps 100")
                  .code == 130);
        REQUIRE(cli("run --resume " + dir.string() + " --quiet --threads 1").code == 0);
        check_same_outputs(tmp / "straight", dir);
    }
}

TEST_CASE("[post] primary_slip, read during the run, survives a stop and resume on either side") {
    // Stopped after 777 steps (t = 0.152 s): read before the stop (t = 0.06 s, it travels in
    // the checkpoint) and after it (t = 0.25 s, read by the resumed run).
    const fs::path tmp = test::temp_dir("ckslip");
    for (const char* t : {"0.06", "0.25"}) {
        INFO("primary_slip at t = " << std::string(t) << " s");
        const std::string set =
            std::string(" --set 'post.primary_slip={ time = ") + t + ", thresholds = [0.5] }'";
        const std::string common = " --quiet --threads 1" + set + " --out ";
        const fs::path straight = tmp / (std::string("straight_") + t),
                       dir = tmp / (std::string("stopped_") + t);
        REQUIRE(cli("run " + ck_case() + common + straight.string()).code == 0);
        REQUIRE(cli("run " + ck_case() + common + dir.string() + " --stop-after-steps 777").code ==
                130);
        REQUIRE(cli("run --resume " + dir.string() + " --quiet --threads 1").code == 0);
        const std::string a = summary(straight), b = summary(dir);
        const auto at = a.find("\"primary_slip\"");
        REQUIRE(at != std::string::npos);
        const std::string slip = a.substr(at, a.find('}', a.find("angle_deg", at)) - at);
        MESSAGE(slip);
        CHECK(b.find(slip) != std::string::npos);
    }
}

TEST_CASE(
    "resume refuses a changed case, a missing or corrupted checkpoint, and accepts a new end time "
    "and cadence") {
    const fs::path tmp = test::temp_dir("ckresume");
    const fs::path dir = tmp / "run";
    REQUIRE(cli("run " + ck_case() + " --quiet --threads 1 --out " + dir.string() +
                " --stop-after-steps 300")
                .code == 130);
    REQUIRE(fs::exists(dir / "checkpoint.bin"));

    // Physics changed: exit 2, naming the key.
    Result r = cli("run --resume " + dir.string() + " --quiet --set stages[0].damping=5.0");
    CHECK(r.code == 2);
    CHECK(r.output.find("stages[0].damping") != std::string::npos);
    r = cli("run --resume " + dir.string() + " --quiet --set materials.soil.cohesion=1000");
    CHECK(r.code == 2);
    CHECK(r.output.find("materials.soil.cohesion") != std::string::npos);
    // The first stage's duration is not the end time: refused.
    r = cli("run --resume " + dir.string() + " --quiet --set stages[0].duration=0.06");
    CHECK(r.code == 2);
    CHECK(r.output.find("stages[0].duration") != std::string::npos);
    // Nothing was written by the refusals: the checkpoint still resumes.
    CHECK(summary(dir).find("\"status\": \"interrupted\"") != std::string::npos);

    // A corrupted checkpoint (one payload byte flipped) is refused by its checksum.
    const fs::path bad = tmp / "bad";
    fs::create_directories(bad);
    fs::copy_file(dir / "checkpoint.bin", bad / "checkpoint.bin");
    fs::copy_file(dir / "resolved.toml", bad / "resolved.toml");
    {
        std::fstream f(bad / "checkpoint.bin", std::ios::in | std::ios::out | std::ios::binary);
        f.seekp(1000);
        char c = 0;
        f.read(&c, 1);
        f.seekp(1000);
        c = static_cast<char>(c ^ 0x5a);
        f.write(&c, 1);
    }
    r = cli("run --resume " + bad.string() + " --quiet");
    CHECK(r.code == 2);
    CHECK(r.output.find("checksum") != std::string::npos);
    // The header is covered too: a bit flipped in the case hash (offset 20) or in the reserved
    // word (offset 36) was accepted by format version 2, whose CRC covered the payload only.
    auto poke = [&](std::streamoff at, std::uint8_t x) {
        fs::copy_file(dir / "checkpoint.bin", bad / "checkpoint.bin",
                      fs::copy_options::overwrite_existing);
        std::fstream f(bad / "checkpoint.bin", std::ios::in | std::ios::out | std::ios::binary);
        f.seekg(at);
        char c = 0;
        f.read(&c, 1);
        f.seekp(at);
        c = static_cast<char>(c ^ x);
        f.write(&c, 1);
    };
    for (const std::streamoff at : {20, 36}) {
        poke(at, 0x01);
        r = cli("run --resume " + bad.string() + " --quiet");
        INFO("offset " << at << ": " << r.output);
        CHECK(r.code == 2);
        CHECK(r.output.find("checksum does not match") != std::string::npos);
    }
    // A checkpoint of the previous format (version 3 -> 2) says what to do.
    poke(8, 0x01);
    r = cli("run --resume " + bad.string() + " --quiet");
    INFO(r.output);
    CHECK(r.code == 2);
    CHECK(r.output.find("format version 2, this seisph reads version 3 (it was written by an "
                        "older seisph") != std::string::npos);
    // A truncated one is refused by its size.
    poke(0, 0x00);  // a whole copy again
    fs::resize_file(bad / "checkpoint.bin", 500);
    r = cli("run --resume " + bad.string() + " --quiet");
    CHECK(r.code == 2);
    CHECK(r.output.find("truncated") != std::string::npos);
    // No checkpoint at all.
    fs::remove(bad / "checkpoint.bin");
    r = cli("run --resume " + bad.string() + " --quiet");
    CHECK(r.code == 2);
    CHECK(r.output.find("no checkpoint") != std::string::npos);
    // A directory in its place (was a basic_filebuf exception, exit 1).
    fs::create_directory(bad / "checkpoint.bin");
    r = cli("run --resume " + bad.string() + " --quiet");
    CHECK(r.code == 2);
    CHECK(r.output.find("checkpoint.bin: is a directory") != std::string::npos);
    fs::remove(bad / "checkpoint.bin");
    r = cli("run --resume " + (tmp / "nowhere").string() + " --quiet");
    CHECK(r.code == 2);
    CHECK(r.output.find("no such run directory") != std::string::npos);

    // A later end time (the last stage's duration) and another output cadence are accepted.
    r = cli("run --resume " + dir.string() +
            " --quiet --threads 1 --set stages[1].duration=0.3 --set output.monitor_interval=0.005"
            " --set output.snapshot_interval=0.1");
    INFO(r.output);
    CHECK(r.code == 0);
    const std::string s = summary(dir);
    CHECK(s.find("\"status\": \"ok\"") != std::string::npos);
    CHECK(s.find("\"sim_time_s\": 0.35") != std::string::npos);
}

TEST_CASE(
    "with Rayleigh damping a resumed run and a 2-thread run reproduce the straight run bit for "
    "bit") {
    // The shaking stage with rayleigh (the viscous stress saved and restored around the forces,
    // the free-field columns' viscous stress rebuilt from their velocities after a resume).
    const fs::path tmp = test::temp_dir("ckpt-rayleigh");
    const std::string common = " --set stages[1].rayleigh.ratio=0.05 --quiet --out ";
    REQUIRE(cli("run " + ck_case() + common + (tmp / "straight").string() + " --threads 1").code ==
            0);
    const fs::path stopped = tmp / "stopped";
    CHECK(
        cli("run " + ck_case() + common + stopped.string() + " --threads 1 --stop-after-steps 777")
            .code == 130);
    REQUIRE(cli("run --resume " + stopped.string() + " --quiet --threads 1").code == 0);
    REQUIRE(cli("run " + ck_case() + common + (tmp / "two").string() + " --threads 2").code == 0);
    for (const char* f : {"particles/final.csv", "monitors.csv"}) {
        INFO(f);
        CHECK(same_file(tmp / "straight" / f, stopped / f));
        CHECK(same_file(tmp / "straight" / f, tmp / "two" / f));
    }
}

// Issue 20 (smaller): --resume of a run that already finished used to rerun its last part from
// the stale checkpoint and rewrite the outputs; it is refused (exit 2, outputs untouched), and
// resuming with a later end (the last stage longer) extends the run.
TEST_CASE("--resume of a finished run is refused, a longer last stage extends it") {
    const fs::path dir = test::temp_dir("resume-finished") / "run";
    REQUIRE(cli("run " + ck_case() + " --quiet --threads 1 --out " + dir.string() +
                " --stop-after-steps 300")
                .code == 130);
    REQUIRE(cli("run --resume " + dir.string() + " --quiet --threads 1").code == 0);
    const std::string finished = summary(dir), csv = test::read_file(dir / "particles/final.csv");
    const Result again = cli("run --resume " + dir.string() + " --quiet --threads 1");
    INFO(again.output);
    CHECK(again.code == 2);
    CHECK(again.output.find("this run finished at t = 0.3 s") != std::string::npos);
    CHECK(summary(dir) == finished);
    CHECK(test::read_file(dir / "particles/final.csv") == csv);
    const Result longer =
        cli("run --resume " + dir.string() + " --quiet --threads 1 --set stages[1].duration=0.3");
    INFO(longer.output);
    CHECK(longer.code == 0);
    CHECK(summary(dir).find("\"sim_time_s\": 0.35") != std::string::npos);
}

TEST_CASE("an unwritable output location is reported before the run starts") {
    const fs::path tmp = test::temp_dir("unwritable");
    {
        std::ofstream f(tmp / "a_file");
        f << "x";
    }
    const std::string tiny = (test::source_dir() / "tests/data/tiny.toml").string();
    const Result r = cli("run " + tiny + " --quiet --out " + (tmp / "a_file" / "run").string());
    CHECK(r.code == 2);
    CHECK(r.output.find("cannot write there") != std::string::npos);
    CHECK(r.output.find("a_file") != std::string::npos);
}

namespace {
// Start `seisph run ...` as a child process (stdout/stderr to a log file).
pid_t spawn_run(const std::vector<std::string>& args, const fs::path& log) {
    std::vector<std::string> all = {SEISPH_EXE};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    pid_t pid = -1;
    const int rc = posix_spawn(&pid, SEISPH_EXE, &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    REQUIRE(rc == 0);
    return pid;
}

// Send `sig` once the child is stepping (its first monitor sample is on disk only at the end,
// so wait for resolved.toml, written just before the time loop, and a little more).
int signal_and_wait(pid_t pid, const fs::path& dir, int sig) {
    for (int k = 0; k < 400 && !fs::exists(dir / "resolved.toml"); ++k)
        std::this_thread::sleep_for(std::chrono::milliseconds(25));
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    kill(pid, sig);
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}
}  // namespace

TEST_CASE(
    "SIGINT and SIGTERM checkpoint, mark the run interrupted, exit 130 or 143, and --resume "
    "completes it") {
    const fs::path tmp = test::temp_dir("signal");
    // Long enough (about 3 s of stepping) that the signal lands mid-run.
    const std::vector<std::string> base = {
        "run", ck_case(), "--quiet", "--threads", "1", "--set", "stages[1].duration=2.0"};
    for (const int sig : {SIGINT, SIGTERM}) {
        const fs::path dir = tmp / (sig == SIGINT ? "int" : "term");
        auto args = base;
        args.insert(args.end(), {"--out", dir.string()});
        const pid_t pid = spawn_run(args, tmp / "log.txt");
        const int code = signal_and_wait(pid, dir, sig);
        INFO(test::read_file(tmp / "log.txt"));
        CHECK(code == 128 + sig);
        const std::string s = summary(dir);
        CHECK(s.find("\"status\": \"interrupted\"") != std::string::npos);
        CHECK(s.find(sig == SIGINT ? "SIGINT" : "SIGTERM") != std::string::npos);
        CHECK(fs::exists(dir / "checkpoint.bin"));
        CHECK(fs::exists(dir / "particles" / "final.csv"));
        if (sig == SIGINT) {
            const Result r = cli("run --resume " + dir.string() + " --quiet --threads 1");
            INFO(r.output);
            CHECK(r.code == 0);
            CHECK(summary(dir).find("\"status\": \"ok\"") != std::string::npos);
            CHECK(summary(dir).find("\"sim_time_s\": 2.05") != std::string::npos);
        }
    }
}

TEST_CASE(
    "two runs into one --out at once: the second is refused with exit 2 naming the holder, the "
    "first's files are whole (and --resume takes the same lock)") {
    const fs::path tmp = test::temp_dir("lock");
    const fs::path dir = tmp / "run";
    // The first run steps for about 3 s (2.05 s simulated).
    const pid_t pid = spawn_run({"run", ck_case(), "--quiet", "--threads", "1", "--set",
                                 "stages[1].duration=2.0", "--out", dir.string()},
                                tmp / "log.txt");
    for (int k = 0; k < 400 && !fs::exists(dir / ".seisph.lock"); ++k)
        std::this_thread::sleep_for(std::chrono::milliseconds(25));
    REQUIRE(fs::exists(dir / ".seisph.lock"));
    // A second, shorter run into the same directory (on main it ran, exited 0 and its files
    // replaced the first's), and a --resume of it, are refused while the first runs.
    const Result second = cli("run " + ck_case() + " --quiet --threads 1 --set " +
                              "stages[1].duration=0.05 --out " + dir.string());
    const Result resume = cli("run --resume " + dir.string() + " --quiet --threads 1");
    int status = 0;
    waitpid(pid, &status, 0);
    INFO("second: " << second.output);
    INFO("resume: " << resume.output);
    INFO("first: " << test::read_file(tmp / "log.txt"));
    CHECK(second.code == 2);
    CHECK(second.output.find("is in use by another seisph run") != std::string::npos);
    CHECK(second.output.find("PID " + std::to_string(pid)) != std::string::npos);
    CHECK(second.output.find("started 20") != std::string::npos);
    CHECK(second.output.find(dir.string()) != std::string::npos);
    CHECK(resume.code == 2);
    CHECK(resume.output.find("PID " + std::to_string(pid)) != std::string::npos);
    REQUIRE(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 0);
    const std::string s = summary(dir);
    CHECK(s.find("\"status\": \"ok\"") != std::string::npos);
    CHECK(s.find("\"sim_time_s\": 2.05") != std::string::npos);  // the first run's, whole
    CHECK(test::read_file(dir / "resolved.toml").find("duration = 2.0") != std::string::npos);
    for (const char* f : {"particles/final.csv", "monitors.csv", "vtk/final.vtu", "case.pvd"})
        CHECK_MESSAGE(fs::file_size(dir / f) > 0, f);
    // The lock ends with its process: a later run into the directory goes ahead.
    const Result later = cli("run " + ck_case() + " --quiet --threads 1 --force --set " +
                             "stages[1].duration=0.05 --out " + dir.string());
    INFO(later.output);
    CHECK(later.code == 0);
}

TEST_CASE("stop_at_rest ends a settling stage early once the kinetic energy has died away") {
    // tiny.toml: a 1 m x 0.5 m elastic block settling under gravity with critical damping.
    const fs::path tmp = test::temp_dir("rest");
    const std::string tiny = (test::source_dir() / "tests/data/tiny.toml").string();
    const std::string args =
        " --quiet --threads 1 --set stages[0].duration=1.0 --set output.snapshot_interval=0";
    REQUIRE(cli("run " + tiny + args + " --out " + (tmp / "full").string()).code == 0);
    const Result r = cli("run " + tiny + args + " --set stages[0].stop_at_rest=0.001 --out " +
                         (tmp / "rest").string());
    INFO(r.output);
    REQUIRE(r.code == 0);
    CHECK(r.output.find("stopped at rest") != std::string::npos);
    const std::string s = summary(tmp / "rest");
    CHECK(s.find("\"stopped_at_rest\": true") != std::string::npos);
    // When: t_end_s and the energies from summary.json.
    auto number_after = [&](const std::string& key) {
        const auto at = s.find("\"" + key + "\": ");
        REQUIRE(at != std::string::npos);
        return std::stod(s.substr(at + key.size() + 4));
    };
    const double t_end = number_after("t_end_s"), peak = number_after("peak_kinetic_energy_J"),
                 end = number_after("end_kinetic_energy_J");
    CHECK(t_end > 0.05);
    CHECK(t_end < 0.8);  // well before the 1 s the stage was given
    CHECK(end < 0.001 * peak);
    // At rest means the settlement is done: the monitor's vertical displacement at the early
    // stop is that of the full second to within 2 %.
    auto uy_of = [](const fs::path& f) {
        const std::string text = test::read_file(f);
        const auto line0 = text.rfind('\n', text.size() - 2) + 1;
        const std::string line = text.substr(line0);
        // time_s,monitor,x_m,y_m,ux_m,uy_m,...
        std::size_t p = 0;
        for (int k = 0; k < 5; ++k) p = line.find(',', p) + 1;
        return std::stod(line.substr(p));
    };
    const double uy_rest = uy_of(tmp / "rest" / "monitors.csv"),
                 uy_full = uy_of(tmp / "full" / "monitors.csv");
    INFO("uy at rest " << uy_rest << ", after 1 s " << uy_full);
    CHECK(uy_full < 0);
    CHECK(std::abs(uy_rest - uy_full) < 0.02 * std::abs(uy_full));
}

// "an engine state with foreign particles is refused, not trusted" (Engine::load_state alone)
// moved to tests/unit/test_checkpoint.cpp.
