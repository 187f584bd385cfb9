// seisph sweep --scheduler slurm (issue 21 s. 2) against a real Slurm: slurmctld, slurmd and
// munged started on localhost by tests/cli/slurm_cluster.sh with a generated slurm.conf. The
// quick slope study (two of its angles) runs through one job array; its study.csv must equal
// the local sweep's apart from the wall times; one task cancelled mid-run with scancel is all
// that the rerun submits (resumed from its checkpoint). Where the daemons cannot start the test
// fails and says why.
#include <doctest/doctest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "../test_util.hpp"

namespace fs = std::filesystem;
using namespace seisph;

namespace {
using Result = test::CliResult;

Result sh(const std::string& cmd) {
    return test::shell(cmd);
}

Result sweep_cli(const std::string& args) {
    return test::seisph_cli("sweep " + args);
}

using Table = std::vector<std::vector<std::string>>;  // the header first

Table read_csv(const fs::path& f) {
    std::ifstream in(f);
    REQUIRE_MESSAGE(in.good(), "no " << f);
    Table t;
    std::string line;
    while (std::getline(in, line)) {
        std::vector<std::string> v;
        std::stringstream ss(line);
        std::string cell;
        while (std::getline(ss, cell, ',')) v.push_back(cell);
        if (!line.empty() && line.back() == ',') v.emplace_back();
        t.push_back(v);
    }
    return t;
}

/// The job id: the one line of digits the submission prints on stdout.
std::string job_id(const std::string& output) {
    std::stringstream ss(output);
    std::string line, id;
    while (std::getline(ss, line))
        if (!line.empty() && line.find_first_not_of("0123456789") == std::string::npos) id = line;
    return id;
}

/// squeue's lines for one job (its array tasks), "" when none is queued or running.
std::string queued(const std::string& job) {
    return sh("squeue -h -r -j " + job + " -o '%i %T'").output;
}

/// Wait until no task of the job is in the queue.
bool wait_done(const std::string& job, double seconds) {
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds) {
        const Result q = sh("squeue -h -r -j " + job + " -o %i");
        if (q.code == 0 && q.output.find_first_not_of(" \n") == std::string::npos) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
    return false;
}

/// The private cluster: started in the constructor (REQUIRE fails with the script's reason),
/// stopped in the destructor (and by the script's watchdog should this process be killed).
struct Cluster {
    fs::path dir;
    bool up = false;
    std::string script = (test::source_dir() / "tests/cli/slurm_cluster.sh").string();
    Cluster() {
        // short: munge's socket path must fit in 108 bytes
        dir = fs::path("/tmp") / ("seisph-slurm-" + std::to_string(getpid()));
        fs::remove_all(dir);
        const Result r = sh(script + " start " + dir.string() + " " + std::to_string(getpid()));
        INFO(r.output);
        REQUIRE_MESSAGE(r.code == 0,
                        "the Slurm daemons could not be started on localhost, so the Slurm "
                        "scheduler is untested:\n"
                            << r.output);
        up = true;
        setenv("SLURM_CONF", (dir / "slurm.conf").c_str(), 1);
    }
    ~Cluster() {
        if (!fs::exists(dir)) return;
        sh(script + " stop " + dir.string());
        unsetenv("SLURM_CONF");
        fs::remove_all(dir);
    }
};
// A stand-in for a Slurm command: an executable shell script `bin/name`.
void stand_in(const fs::path& bin, const std::string& name, const std::string& body) {
    fs::create_directories(bin);
    std::ofstream(bin / name) << "#!/bin/sh\n" << body;
    fs::permissions(bin / name, fs::perms::owner_all);
}

// A study of three tiny cases a, b, c (the Young's modulus as its axis), DIR/s.toml.
fs::path three_case_study(const fs::path& dir) {
    const fs::path study = dir / "s.toml";
    std::ofstream(study) << "[study]\nbase = \""
                         << (test::source_dir() / "tests/data/tiny.toml").string()
                         << "\"\n[[axes]]\nname = \"e\"\nkey = \"materials.soil.young_modulus\"\n"
                            "values = [1.0e7, 2.0e7, 3.0e7]\nlabels = [\"a\", \"b\", \"c\"]\n";
    return study;
}

}  // namespace

TEST_CASE("sweep --scheduler slurm: bad scheduler options exit 2 before anything is written") {
    const fs::path dir = test::temp_dir("slurm-bad");
    const std::string study = (test::source_dir() / "configs/studies/slope_angles.toml").string() +
                              " --quick --out " + (dir / "out").string();
    const struct {
        std::string args, expect;
    } bad[] = {
        {"--partition debug", "--partition debug: only with --scheduler slurm"},
        {"--time 10", "--time 10: only with --scheduler slurm"},
        {"--account a --collect", "--account a: only with --scheduler slurm"},
        {"--scheduler pbs", "--scheduler pbs: must be local or slurm"},
        {"--scheduler slurm --time 1h", "--time 1h: not a Slurm time limit"},
        {"--scheduler slurm --partition ''", "--partition '': must be a non-empty word"},
    };
    for (const auto& b : bad) {
        INFO(b.args);
        const Result r = sweep_cli(study + " " + b.args);
        INFO(r.output);
        CHECK(r.code == 2);
        CHECK(r.output.find(b.expect) != std::string::npos);
        CHECK(!fs::exists(dir / "out"));
    }
    // No sbatch on PATH: said so, exit 2.
    const Result r = sh("PATH=/nonexistent " + std::string(SEISPH_EXE) + " sweep " + study +
                        " --scheduler slurm");
    INFO(r.output);
    CHECK(r.code == 2);
    CHECK(r.output.find("--scheduler slurm: sbatch is not on PATH") != std::string::npos);
    CHECK(!fs::exists(dir / "out"));
}

// More cases than Slurm's MaxArraySize (scontrol stood in for): the study goes out as several
// arrays, each within the limit, and with --jobs each array waits for the one before it.
TEST_CASE("sweep --scheduler slurm: a study larger than MaxArraySize is split into arrays") {
    const fs::path dir = test::temp_dir("slurm-split");
    const fs::path bin = dir / "bin";
    const auto script = [&](const std::string& name, const std::string& body) {
        stand_in(bin, name, body);
    };
    const std::string d = dir.string();
    // each call's arguments into sbatch_args_<job id>; job ids 77, 78, ...
    script("sbatch", "n=$(cat " + d + "/n 2>/dev/null || echo 76); n=$((n + 1)); echo $n > " + d +
                         "/n; printf '%s\\n' \"$@\" > " + d + "/sbatch_args_$n; echo \"$n;c\"\n");
    script("squeue", "exit 0\n");
    script("scontrol", "printf 'Configuration data as of 2026-12-18T10:00:00\\nMaxArraySize            "
                       "= 2\\nMaxJobCount             = 10000\\n'\n");
    const std::string path = "PATH=" + bin.string() + ":$PATH ";
    const fs::path study = three_case_study(dir);
    const fs::path out = dir / "out";
    const Result sub = sh(path + SEISPH_EXE + " sweep " + study.string() + " --out " +
                          out.string() + " --scheduler slurm --jobs 1");
    INFO(sub.output);
    REQUIRE(sub.code == 0);
    CHECK(sub.output.find("77\n78\n") != std::string::npos);  // one job id a line
    CHECK(sub.output.find("3 tasks, more than a job array holds here (MaxArraySize 2): 2 arrays, "
                          "each after the one before (--jobs)") != std::string::npos);
    const std::string first = test::read_file(dir / "sbatch_args_77"),
                      second = test::read_file(dir / "sbatch_args_78");
    CHECK(first.find("--array=0-1%1\n") != std::string::npos);
    CHECK(first.find("--dependency") == std::string::npos);
    CHECK(second.find("--array=0-0%1\n") != std::string::npos);
    CHECK(second.find("--dependency=afterany:77\n") != std::string::npos);
    CHECK(test::read_file(out / "cases/a/slurm_job.txt") == "77_0\n");
    CHECK(test::read_file(out / "cases/b/slurm_job.txt") == "77_1\n");
    CHECK(test::read_file(out / "cases/c/slurm_job.txt") == "78_0\n");
    CHECK(test::read_file(out / "slurm/array-2.toml").find("name = 'c'") != std::string::npos);
    CHECK(!fs::exists(dir / "sbatch_args_79"));
}

// sbatch and squeue stood in for by scripts: the sbatch command line, the queue's view of each
// case, the local scheduler leaving queued cases to Slurm, sweep-task by hand, a failing sbatch.
TEST_CASE(
    "sweep --scheduler slurm with stand-in sbatch and squeue: the command line and the queue and "
    "sweep-task") {
    const fs::path dir = test::temp_dir("slurm-fake");
    const fs::path bin = dir / "bin";
    const auto script = [&](const std::string& name, const std::string& body) {
        stand_in(bin, name, body);
    };
    const std::string d = dir.string();
    script("sbatch", "printf '%s\\n' \"$@\" > " + d + "/sbatch_args\n" + "if [ -f " + d +
                         "/sbatch_fail ]; then echo 'sbatch: error: invalid partition specified: "
                         "nope' >&2; exit 1; fi\n"
                         "n=$(cat " +
                         d + "/n 2>/dev/null || echo 76); n=$((n + 1)); echo $n > " + d +
                         "/n; echo \"$n;cluster\"\n");
    script("squeue", "if [ -f " + d +
                         "/squeue_fail ]; then echo 'slurm_load_jobs error: Unable to contact "
                         "slurm controller' >&2; exit 1; fi\ncat " +
                         d + "/queue 2>/dev/null\n");
    const std::string path = "PATH=" + bin.string() + ":$PATH ";
    const fs::path study = three_case_study(dir);
    const fs::path out = dir / "out";
    const std::string sweep =
        path + SEISPH_EXE + " sweep " + study.string() + " --out " + out.string() + " ";

    // The command line: the array of all three, --jobs as its task limit, --threads as
    // --cpus-per-task, the Slurm options as given.
    const Result sub = sh(sweep +
                          "--scheduler slurm --partition short --time 1:00:00 "
                          "--account geo --threads 2 --jobs 1");
    INFO(sub.output);
    REQUIRE(sub.code == 0);
    CHECK(job_id(sub.output) == "77");
    const std::string args = test::read_file(dir / "sbatch_args");
    INFO(args);
    for (const char* a :
         {"--parsable\n", "--array=0-2%1\n", "--ntasks=1\n", "--cpus-per-task=2\n",
          "--partition=short\n", "--time=1:00:00\n", "--account=geo\n", "--job-name=seisph-s\n"})
        CHECK(args.find(a) != std::string::npos);
    CHECK(args.find((out / "slurm/array-1.sbatch").string()) != std::string::npos);
    CHECK(test::read_file(out / "cases/a/slurm_job.txt") == "77_0\n");
    CHECK(test::read_file(out / "cases/c/slurm_job.txt") == "77_2\n");
    const std::string batch = test::read_file(out / "slurm/array-1.sbatch");
    CHECK(batch.find(" sweep-task '" + (out / "slurm/array-1.toml").string() + "'") !=
          std::string::npos);

    // a running, b pending, c gone from the queue (cancelled while pending): only c again.
    std::ofstream(dir / "queue") << "77_0|RUNNING\n77_1|PENDING\n";
    const Result again = sh(sweep + "--scheduler slurm");
    INFO(again.output);
    REQUIRE(again.code == 0);
    CHECK(job_id(again.output) == "78");
    CHECK(again.output.find("1 task(s), 1 CPU(s) each (c); 0 finished before, still queued: "
                            "job 77: a (running), b (pending)") != std::string::npos);
    CHECK(test::read_file(dir / "sbatch_args").find("--array=0-0\n") != std::string::npos);
    CHECK(test::read_file(out / "cases/c/slurm_job.txt") == "78_0\n");

    // --collect: the queue's states in study.csv; nothing submitted.
    fs::remove(dir / "sbatch_args");
    const Result col = sh(sweep + "--collect");
    INFO(col.output);
    CHECK(col.code == 0);
    CHECK(!fs::exists(dir / "sbatch_args"));
    {
        const Table t = read_csv(out / "study.csv");
        REQUIRE(t.size() == 4);
        CHECK(t[1][2] == "running");  // case, e, status
        CHECK(t[2][2] == "pending");
        CHECK(t[3][2] == "not_run");  // 78_0 is not in the stand-in's queue: ended
    }
    CHECK(col.output.find("2 not finished yet (queued)") != std::string::npos);

    // The local scheduler leaves a and b to Slurm and runs c itself.
    const Result loc = sh(sweep + "--jobs 1");
    INFO(loc.output);
    CHECK(loc.code == 0);
    CHECK(loc.output.find("a: running in Slurm (task 77_0): left to it, not run here") !=
          std::string::npos);
    CHECK(loc.output.find("b: pending in Slurm (task 77_1)") != std::string::npos);
    {
        const Table t = read_csv(out / "study.csv");
        REQUIRE(t.size() == 4);
        CHECK(t[1][2] == "running");
        CHECK(t[2][2] == "pending");
        CHECK(t[3][2] == "ok");
    }
    CHECK(!fs::exists(out / "cases/a/summary.json"));

    // A task by hand: case b of array 1, as its Slurm task would run it; then once more (it
    // finished: not run again); an index the array does not have is bad input.
    const Result task =
        sh(path + SEISPH_EXE + " sweep-task " + (out / "slurm/array-1.toml").string() + " 1");
    INFO(task.output);
    CHECK(task.code == 0);
    CHECK(task.output.find("b: exit 0 after") != std::string::npos);
    CHECK(test::read_file(out / "cases/b/sweep_exit.txt") == "0\n");
    CHECK(fs::exists(out / "cases/b.log"));
    const Result task2 =
        sh(std::string(SEISPH_EXE) + " sweep-task " + (out / "slurm/array-1.toml").string() + " 1");
    CHECK(task2.code == 0);
    CHECK(task2.output.find("finished before with these overrides: not run again") !=
          std::string::npos);
    const Result task3 =
        sh(std::string(SEISPH_EXE) + " sweep-task " + (out / "slurm/array-1.toml").string() + " 3");
    CHECK(task3.code == 2);
    CHECK(task3.output.find("no case at array index 3 (it has 3)") != std::string::npos);

    // squeue fails: the folders say what they can (a is "submitted", state unknown), with a
    // warning, and nothing submitted before is submitted again.
    std::ofstream(dir / "squeue_fail") << "";
    const Result blind = sh(sweep + "--scheduler slurm");
    INFO(blind.output);
    CHECK(blind.code == 0);
    CHECK(job_id(blind.output).empty());
    CHECK(blind.output.find("warning: squeue failed (exit 1): slurm_load_jobs error") !=
          std::string::npos);
    CHECK(blind.output.find("job 77: a (submitted)") != std::string::npos);
    CHECK(read_csv(out / "study.csv")[1][2] == "submitted");
    fs::remove(dir / "squeue_fail");

    // sbatch refuses: exit 1 with its message.
    std::ofstream(dir / "sbatch_fail") << "";
    const Result fail = sh(path + SEISPH_EXE + " sweep " + study.string() + " --out " +
                           (dir / "out2").string() + " --scheduler slurm --partition nope");
    INFO(fail.output);
    CHECK(fail.code == 1);
    CHECK(fail.output.find("failed (exit 1): sbatch: error: invalid partition specified: nope") !=
          std::string::npos);
}

TEST_CASE(
    "slurm: the quick slope study through a real Slurm (slurmctld + slurmd + munged on "
    "localhost) gives the local sweep's study.csv and a task cancelled with scancel is all the "
    "rerun submits") {
    const auto t_test = std::chrono::steady_clock::now();
    const fs::path dir = test::temp_dir("slurm");
    // The quick slope study at two of its four angles (4 cases): the real study file with its
    // angle axis cut down, the base path made absolute.
    std::string text = test::read_file(test::source_dir() / "configs/studies/slope_angles.toml");
    auto replace = [&](const std::string& from, const std::string& to) {
        const auto at = text.find(from);
        REQUIRE_MESSAGE(at != std::string::npos, "slope_angles.toml has no " << from);
        text.replace(at, from.size(), to);
    };
    replace("values = [30.0, 40.0, 50.0, 60.0]", "values = [40.0, 60.0]");
    replace("labels = [\"30deg\", \"40deg\", \"50deg\", \"60deg\"]",
            "labels = [\"40deg\", \"60deg\"]");
    replace("base = \"../slope/case_1-2.toml\"",
            "base = \"" + (test::source_dir() / "configs/slope/case_1-2.toml").string() + "\"");
    const fs::path study = dir / "slope_quick.toml";
    std::ofstream(study) << text;
    const std::vector<std::string> names = {"40deg_static", "40deg_shaken", "60deg_static",
                                            "60deg_shaken"};

    Cluster cluster;

    // The local sweep, the reference.
    const fs::path local = dir / "local", out = dir / "slurm";
    const Result lr =
        sweep_cli(study.string() + " --quick --jobs 2 --quiet --out " + local.string());
    INFO(lr.output);
    REQUIRE(lr.code == 0);

    // Submitted: one array of 4 tasks; the command returns at once with the job id.
    const auto t0 = std::chrono::steady_clock::now();
    const Result sub =
        sweep_cli(study.string() + " --quick --scheduler slurm --out " + out.string());
    const double submit_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    INFO(sub.output);
    REQUIRE(sub.code == 0);
    const std::string job = job_id(sub.output);
    REQUIRE(!job.empty());
    CHECK(submit_s < 20.0);
    CHECK(sub.output.find("submitted Slurm job array " + job + ": 4 task(s), 1 CPU(s) each") !=
          std::string::npos);
    CHECK(fs::exists(out / "slurm/array-1.sbatch"));
    const std::string tasks1 = test::read_file(out / "slurm/array-1.toml");
    for (const auto& n : names) CHECK(tasks1.find("name = '" + n + "'") != std::string::npos);
    CHECK(!fs::exists(out / "study.csv"));  // nothing collected yet

    // Task 1 (40deg_shaken, 7-17 s on one core) cancelled mid-run: once its `seisph run` holds
    // its folder's lock (its signal handlers are set up right after), scancel it.
    const std::string victim = names[1];
    bool running = false;
    for (int k = 0; k < 1200 && !running; ++k) {
        running = fs::exists(out / "cases" / victim / ".seisph.lock") &&
                  queued(job).find(job + "_1 RUNNING") != std::string::npos;
        if (!running) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    REQUIRE_MESSAGE(running, "task " << job << "_1 never ran: " << queued(job));
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    REQUIRE_MESSAGE(!fs::exists(out / "cases" / victim / "summary.json"),
                    victim << " finished before it could be cancelled");
    REQUIRE(sh("scancel " + job + "_1").code == 0);
    {
        // While the array runs: --collect lists what is still queued (task 3 cannot have
        // finished yet: it starts once two of the tasks before it have ended).
        const Result c = sweep_cli(study.string() + " --quick --collect --out " + out.string());
        INFO(c.output);
        CHECK(c.code == 0);
        CHECK(c.output.find("not finished yet") != std::string::npos);
        const Table t = read_csv(out / "study.csv");
        REQUIRE(t.size() == 5);
        CHECK(t[4][0] == names[3]);
        CHECK((t[4][3] == "pending" || t[4][3] == "running"));  // case, angle_deg, shaking, status
        CHECK(c.output.find(names[3] + " (" + t[4][3] + ")") != std::string::npos);
    }
    REQUIRE_MESSAGE(wait_done(job, 200), "job " << job << " still queued: " << queued(job));
    {
        INFO(test::read_file(out / "slurm/array-1_1.out"));
        CHECK(test::read_file(out / "cases" / victim / "sweep_exit.txt") == "143\n");
        CHECK(test::read_file(out / "cases" / victim / "summary.json")
                  .find("\"status\": \"interrupted\"") != std::string::npos);
        CHECK(fs::exists(out / "cases" / victim / "checkpoint.bin"));
    }
    std::map<std::string, fs::file_time_type> stamp;
    for (const auto& n : names)
        if (n != victim) {
            REQUIRE(fs::exists(out / "cases" / n / "summary.json"));
            stamp[n] = fs::last_write_time(out / "cases" / n / "summary.json");
        }

    // The rerun: only the cancelled case is submitted, and it resumes from its checkpoint.
    const Result again =
        sweep_cli(study.string() + " --quick --scheduler slurm --out " + out.string());
    INFO(again.output);
    REQUIRE(again.code == 0);
    const std::string job2 = job_id(again.output);
    REQUIRE(!job2.empty());
    CHECK(job2 != job);
    CHECK(again.output.find("submitted Slurm job array " + job2 + ": 1 task(s), 1 CPU(s) each (" +
                            victim + "); 3 finished before") != std::string::npos);
    const std::string tasks2 = test::read_file(out / "slurm/array-2.toml");
    CHECK(tasks2.find("name = '" + victim + "'") != std::string::npos);
    for (const auto& n : names)
        if (n != victim) CHECK(tasks2.find("name = '" + n + "'") == std::string::npos);
    REQUIRE_MESSAGE(wait_done(job2, 200), "job " << job2 << " still queued: " << queued(job2));
    CHECK(test::read_file(out / "slurm/array-2_0.out").find("resuming from its checkpoint") !=
          std::string::npos);
    const std::string vlog = test::read_file(out / "cases" / (victim + ".log"));
    const auto stop = vlog.find("interrupted: SIGTERM at t = ");
    CHECK(stop != std::string::npos);
    CHECK(vlog.find(" done: ", stop) != std::string::npos);

    // Once the array is done the plain command collects: nothing submitted, nothing rerun.
    const Result fin =
        sweep_cli(study.string() + " --quick --scheduler slurm --out " + out.string());
    INFO(fin.output);
    CHECK(fin.code == 0);
    CHECK(job_id(fin.output).empty());
    CHECK(fin.output.find("4 ok, 0 unstable, 0 failed") != std::string::npos);
    CHECK(!fs::exists(out / "slurm/array-3.sbatch"));
    for (const auto& [n, t] : stamp)
        CHECK(fs::last_write_time(out / "cases" / n / "summary.json") == t);
    const Result col = sweep_cli(study.string() + " --quick --collect --out " + out.string());
    CHECK(col.code == 0);

    // study.csv: the local sweep's, apart from the wall times.
    const Table a = read_csv(local / "study.csv"), b = read_csv(out / "study.csv");
    REQUIRE(a.size() == 5);
    REQUIRE(b.size() == a.size());
    REQUIRE(a[0] == b[0]);
    std::size_t wall = a[0].size();
    for (std::size_t j = 0; j < a[0].size(); ++j)
        if (a[0][j] == "wall_s") wall = j;
    REQUIRE(wall < a[0].size());
    for (std::size_t i = 1; i < a.size(); ++i) {
        REQUIRE(a[i].size() == b[i].size());
        CHECK(b[i][3] == "ok");
        for (std::size_t j = 0; j < a[i].size(); ++j) {
            if (j == wall) continue;
            INFO("case " << a[i][0] << ", column " << a[0][j]);
            CHECK(a[i][j] == b[i][j]);
        }
    }
    MESSAGE("Slurm test: "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - t_test).count()
            << " s");
}
