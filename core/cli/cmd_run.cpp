// seisph run (DESIGN.md section 4).
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <new>
#include <optional>
#include <set>
#include <sstream>

#include "cli.hpp"
#include "mpi_run.hpp"
#include "seisph/bench.hpp"
#include "seisph/case.hpp"
#include "seisph/checkpoint.hpp"
#include "seisph/engine.hpp"
#include "seisph/errors.hpp"
#include "seisph/json.hpp"
#include "seisph/memory.hpp"
#include "seisph/output.hpp"
#include "seisph/registry.hpp"

namespace fs = std::filesystem;

namespace seisph::cli {
namespace {
struct Common {
    std::vector<std::string> sets, plugin_paths;
    std::string case_file;
};

// SIGINT/SIGTERM: the run loop sees the flag between steps, checkpoints and stops. The handler
// is one-shot (SA_RESETHAND): a second Ctrl-C ends the process at once.
std::atomic<int> g_signal{0};
extern "C" void on_stop_signal(int sig) {
    g_signal.store(sig);
}

void install_stop_handlers() {
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
}

// The writer plus checkpoints: RUN_DIR/checkpoint.bin holds the engine's and the writer's state.
class CheckpointingWriter final : public RunObserver {
  public:
    CheckpointingWriter(RunWriter& w, fs::path file, const Case& cs,
                        const std::vector<std::uint8_t>* resume_state)
        : w_(w),
          file_(std::move(file)),
          cs_(cs),
          hash_(case_hash(cs.resolved_toml)),
          resume_(resume_state) {}
    void on_start(const Engine& e) override {
        w_.on_start(e);
        if (resume_) w_.load_state(*resume_);
        keep_good(e);
    }
    void on_monitor_sample(const Engine& e) override {
        w_.on_monitor_sample(e);
        if (e.stats().steps >= last_copy_steps_ + kGoodEvery) keep_good(e);
    }
    void on_snapshot(const Engine& e) override { w_.on_snapshot(e); }
    void on_stage_end(const Engine& e, int s) override { w_.on_stage_end(e, s); }
    void on_progress(const Engine& e, double f) override { w_.on_progress(e, f); }
    void on_checkpoint(const Engine& e) override {
        Checkpoint ck;
        ck.case_hash = hash_;
        ck.resolved_toml = cs_.resolved_toml;
        ck.time = e.time();
        ck.steps = e.stats().steps;
        e.save_state(ck.engine);
        w_.save_state(ck.writer);
        try {
            write_checkpoint(file_, ck);
            ++written_;
        } catch (const std::exception& ex) {
            // The run goes on; the previous checkpoint, if any, is still whole.
            std::cerr << "seisph: warning: checkpoint at t = " << e.time()
                      << " s not written: " << ex.what() << "\n";
        }
    }
    int written() const { return written_; }

    /// The state to write after a numerical failure: a copy, at a monitor sample, of a state
    /// every step up to which passed the health checks. Two copies are kept at least kGoodEvery
    /// steps apart and the older one is returned, so the state written lies 200 to 400 steps
    /// (and a monitor interval) before the failure, not in the blow-up's own growth.
    struct GoodState {
        std::vector<std::uint8_t> engine, writer;
        double t = -1;
        std::uint64_t steps = 0;
    };
    const GoodState* restore_point() const {
        if (newest_ < 0) return nullptr;
        if (slots_ == 1) return &good_[0];
        const GoodState& older = good_[1 - newest_];
        return older.t >= 0 ? &older : &good_[newest_];
    }

  private:
    static constexpr std::uint64_t kGoodEvery = 200;
    // The copies cost memory (about 230 bytes per 2D particle each): two while they fit in an
    // eighth of the machine's memory, then one (0-200 steps before a failure), then none (the
    // failing state is written, and the diagnosis says so).
    void keep_good(const Engine& e) {
        if (slots_ == 0) return;
        const int slot = newest_ < 0 || slots_ == 1 ? 0 : 1 - newest_;
        GoodState& g = good_[slot];
        g.engine.clear(), g.writer.clear();
        e.save_state(g.engine);
        w_.save_state(g.writer);
        g.t = e.time(), g.steps = e.stats().steps;
        newest_ = slot;
        last_copy_steps_ = g.steps;
        if (slot == 0 && good_[1].t < 0) {  // the first copy: size the rest
            const double bytes = static_cast<double>(g.engine.size() + g.writer.size());
            const double budget = static_cast<double>(sysconf(_SC_PHYS_PAGES)) *
                                  static_cast<double>(sysconf(_SC_PAGESIZE)) / 8;
            slots_ = 2 * bytes <= budget ? 2 : bytes <= budget ? 1 : 0;
            if (slots_ == 0) good_[0] = GoodState{}, newest_ = -1;
        }
    }
    int slots_ = 2;
    GoodState good_[2];
    int newest_ = -1;
    std::uint64_t last_copy_steps_ = 0;
    RunWriter& w_;
    fs::path file_;
    const Case& cs_;
    std::uint64_t hash_;
    const std::vector<std::uint8_t>* resume_;
    int written_ = 0;
};

// The files a run writes, and only those, so that a new run into a directory (--force over a
// finished run, or over one that crashed) leaves nothing of the old one: its vtk/snap_NNNNN.vtu
// beyond this run's count, pictures of thresholds no longer asked for. Anything else there (a
// user's notes, other files in vtk/) stays.
void clear_run_outputs(const fs::path& dir) {
    static const std::set<std::string> top = {
        "summary.json",  "report.md",        "case.pvd",
        "monitors.csv",  "input_motion.csv", "slip_surface.csv",
        "resolved.toml", "summary.json.tmp", "checkpoint.bin.tmp"};
    // The pictures, each a PNG and the PDF beside it.
    static const std::set<std::string> pictures = {"monitors", "spectra", "arias", "sliding_mass",
                                                   "slip_surfaces"};
    const auto digits = [](const std::string& s) {
        return !s.empty() &&
               std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
    };
    const auto ours = [&](const fs::path& sub, const std::string& f) {
        if (sub.empty()) {
            if (top.count(f)) return true;
            if (!f.ends_with(".png") && !f.ends_with(".pdf")) return false;
            const std::string stem = f.substr(0, f.size() - 4);
            return pictures.count(stem) > 0 || (stem.size() > 6 && stem.rfind("final_", 0) == 0) ||
                   (stem.rfind("sliding_mass_", 0) == 0 && stem.ends_with("m"));
        }
        if (sub == "vtk")
            return f == "final.vtu" || (f.rfind("snap_", 0) == 0 && f.ends_with(".vtu") &&
                                        digits(f.substr(5, f.size() - 9)));
        return sub == "particles" && f == "final.csv";
    };
    for (const fs::path& sub : {fs::path(), fs::path("vtk"), fs::path("particles")}) {
        std::error_code ec;
        const fs::path d = dir / sub;
        if (!fs::is_directory(d, ec)) continue;
        std::vector<fs::path> doomed;
        for (const auto& entry : fs::directory_iterator(d, ec))
            if (entry.is_regular_file(ec) && ours(sub, entry.path().filename().string()))
                doomed.push_back(entry.path());
        for (const auto& f : doomed) fs::remove(f, ec);
    }
}

// The run could not write its outputs: say which file and why, and leave a minimal
// summary.json ("status": "failed", the reason) if it can still be written.
int run_failed(const fs::path& dir, const std::string& name, const Engine& e,
               const std::string& why) {
    Json j = Json::object();
    j["case"] = name;
    j["status"] = "failed";
    j["diagnosis"] = why;
    j["exit_code"] = kExitOther;
    j["sim_time_s"] = e.time();
    j["steps"] = e.stats().steps;
    std::string summary;
    try {
        write_file_atomic(dir / "summary.json", j.dump() + "\n");
        summary = "; " + (dir / "summary.json").string() + " says \"failed\" and why";
    } catch (const std::exception& e2) {
        summary = "; no summary.json either (" + std::string(e2.what()) + ")";
    }
    std::cerr << "seisph: error: the run stopped at t = " << e.time() << " s: " << why << summary
              << "\n";
    return kExitOther;
}

std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s.append(s.empty() ? "" : ", ").append(x);
    return s;
}

int cmd_run(const std::vector<std::string>& args) {
    Common c;
    std::string out, resume;
    int threads = 0;
    bool quiet = false, force = false, verify = false, allow_long = false;
    std::size_t stop_after = 0, crash_after = 0, oom_after = 0;
    std::string max_memory;
    po::options_description opts("run");
    opts.add_options()("case", po::value(&c.case_file), "case file")(
        "out", po::value(&out), "output directory (default runs/<case name>)")(
        "set", po::value(&c.sets)->composing(), "override KEY=VALUE")(
        "threads", po::value(&threads), "threads")(
        "plugin-path", po::value(&c.plugin_paths)->composing(), "plugin directory")(
        "quiet", po::bool_switch(&quiet), "no progress")(
        "force", po::bool_switch(&force),
        "overwrite an output directory that holds a finished run")(
        "resume", po::value(&resume), "continue the run in RUN_DIR from its checkpoint.bin")(
        "verify", po::bool_switch(&verify),
        "exit 4 when the case's [verification] fails or cannot be evaluated")(
        "allow-long", po::bool_switch(&allow_long), "run a case that plans more than 1e9 steps")(
        "max-memory", po::value(&max_memory),
        "refuse a case estimated above SIZE (e.g. 4G; default: what the machine has free)")(
        "oom-after-steps", po::value(&oom_after),
        "testing: throw std::bad_alloc after N steps in all")(
        "stop-after-steps", po::value(&stop_after),
        "testing: act as interrupted after N steps in all")(
        "crash-after-steps", po::value(&crash_after),
        "testing: exit at once (no files) after N steps in all");
    po::positional_options_description pos;
    pos.add("case", 1);
    check_out(parse(args, opts, pos));
    set_threads(threads);
    if (c.case_file.empty() && resume.empty())
        throw InputError(
            "run: a case file is required (seisph run CASE.toml), or --resume RUN_DIR\n" + usage());

    Registry registry;
    registry.set_search_path({c.plugin_paths.begin(), c.plugin_paths.end()});

    std::optional<Checkpoint> ck;
    fs::path dir;
    bool embedded = false;
    if (!resume.empty()) {
        dir = resume;
        if (!out.empty() && fs::weakly_canonical(out) != fs::weakly_canonical(dir))
            throw InputError(
                "--out " + out + " and --resume " + resume +
                " name different directories; a resumed run writes into its own directory");
        if (!fs::is_directory(dir))
            throw InputError("--resume " + resume + ": no such run directory");
        // before its checkpoint is read (under mpirun by rank 0, which writes there)
        if (mpirun_world_rank() == 0) lock_run_dir("--resume", dir.string());
        ck = read_checkpoint(dir / "checkpoint.bin");
        if (c.case_file.empty()) {
            c.case_file = (dir / "resolved.toml").string();
            embedded =
                !fs::exists(c.case_file);  // a crash before resolved.toml: the checkpoint's copy
        }
    }
    const Case cs = embedded ? parse_case(ck->resolved_toml, (dir / "checkpoint.bin").string(),
                                          parse_overrides(c.sets), registry)
                             : load_case(c.case_file, parse_overrides(c.sets), registry);
    // Under mpirun: MPI from here on (after the case, which may have sent this run to the 3D
    // command line in a restarted process), every rank building the same engine and keeping
    // its part of it (Engine::distribute); rank 0 writes the files.
    std::unique_ptr<MpiSession> mpi;
    if (const int world = mpirun_world_size(); world > 0) {
        mpi = start_mpi();
        if (!mpi && world > 1)
            throw InputError("run: started by mpirun as one of " + std::to_string(world) +
                             " ranks, and this seisph was built without MPI (configure with "
                             "-DSEISPH_MPI=ON; Debian: libopenmpi-dev openmpi-bin)");
    }
    const bool root = !mpi || mpi->comm().rank() == 0;
    if (mpi) {
        if (cs.output.checkpoint_wall_s > 0)
            throw InputError(
                "output.checkpoint_wall_s = " + std::to_string(cs.output.checkpoint_wall_s) +
                ": a wall-clock checkpoint is not supported across MPI ranks yet (each rank's "
                "clock would decide on its own); use output.checkpoint_interval (simulated "
                "seconds) under mpirun");
        if (!root) quiet = true;
    }
    // after the case, which may send the run to the other dimension's core (and its plugins)
    if (root) {
        for (const auto& w : registry.warnings()) std::cerr << "seisph: warning: " << w << "\n";
        for (const auto& w : cs.warnings) std::cerr << "seisph: warning: " << w << "\n";
    }
    if (verify && cs.verification.kind == "none")
        throw InputError("--verify: case " + cs.name +
                         " has no [verification] (verification.kind = \"none\"); valid with "
                         "--verify: a case whose [verification] kind is geostatic, p_wave, "
                         "cantilever_period, harmonic_amplification or resonance");
    if (ck) {
        std::vector<std::string> unsafe;
        for (const auto& k : case_differences(ck->resolved_toml, cs.resolved_toml))
            if (!safe_resume_change(k, cs.stages.size())) unsafe.push_back(k);
        if (!unsafe.empty())
            throw InputError(
                "--resume " + resume + ": the case differs from the checkpointed run in " +
                join(unsafe) +
                "; a resume may change only the end time (the last stage's duration), [output] and "
                "[post]; start a new run for other changes");
    }
    // The memory the case needs, from its lattice, before a particle is allocated.
    const std::string memory = check_memory(cs, max_memory_option(max_memory));
    const std::string estimate = format_bytes(estimate_memory(cs).bytes);
    set_oom_context("building case " + cs.name + " (estimated at " + estimate + ")");
    Engine engine(cs, registry);  // all validation happens before anything is written
    if (root)
        for (const auto& w : engine.warnings()) std::cerr << "seisph: warning: " << w << "\n";
    const std::size_t total_particles = engine.particles().size();
    const std::string length = run_length(engine, allow_long);
    if (ck) {
        // A run that already finished is not rerun from a stale checkpoint (it would rewrite
        // its outputs from an earlier state): only an extension, a later end time, resumes.
        const fs::path sp = dir / "summary.json";
        if (fs::is_regular_file(sp)) {
            std::ifstream in(sp, std::ios::binary);
            std::ostringstream text;
            text << in.rdbuf();
            std::optional<Json> s;
            try {
                s = parse_json_text(text.str(), sp.string());
            } catch (const std::exception&) {
                // an unreadable summary says nothing about the run's end: resume
            }
            const Json* status = s ? s->find("status") : nullptr;
            const Json* t = s ? s->find("sim_time_s") : nullptr;
            const double end = engine.end_time();
            if (status && status->string() && *status->string() == "ok" && t &&
                t->number() >= end - 1e-9 * std::max(1.0, end)) {
                std::ostringstream os;
                os << "--resume " << resume << ": this run finished at t = " << t->number()
                   << " s (summary.json status \"ok\"); to extend it, resume with a later end, "
                      "e.g. --set stages["
                   << cs.stages.size() - 1
                   << "].duration=... (the last stage's duration), or start a new run";
                throw InputError(os.str());
            }
        }
        engine.load_state(ck->engine);
    }
    if (!ck) {
        dir = out.empty() ? fs::path("runs") / cs.name : fs::path(out);
        if (fs::exists(dir / "summary.json") && !force)
            throw InputError("--out " + dir.string() +
                             " already holds a finished run (summary.json); pass --force to "
                             "overwrite it, or choose "
                             "another --out");
    }
    const std::string dir_option = ck ? "--resume" : "--out";
    const auto cannot_write = [&](const std::exception& e) {
        return InputError(std::string(dir_option)
                              .append(" ")
                              .append(dir.string())
                              .append(": cannot write there: ")
                              .append(e.what()));
    };
    try {
        fs::create_directories(dir);
    } catch (const std::exception& e) {
        throw cannot_write(e);
    }
    // One run at a time in a directory, held until this process ends (a crash included);
    // a resume took it above.
    if (!ck && root) lock_run_dir(dir_option, dir.string());
    if (root) try {
            write_file_atomic(dir / ".seisph-write-test", "");
            fs::remove(dir / ".seisph-write-test");
        } catch (const std::exception& e) {
            throw cannot_write(e);
        }
    // from here on a signal ends the run with a checkpoint (one process; under mpirun a signal
    // ends every rank at once)
    if (!mpi) install_stop_handlers();
    if (!ck && root) {
        // A checkpoint of an earlier run there must not be resumed into this one, nor its other
        // outputs mistaken for this run's (an older, longer run's extra snapshots).
        // Only where a run was (its summary.json or resolved.toml): a user's own report.md in
        // another folder given as --out stays.
        if (fs::exists(dir / "summary.json") || fs::exists(dir / "resolved.toml"))
            clear_run_outputs(dir);
        fs::remove(dir / "checkpoint.bin");
        write_file_atomic(dir / "resolved.toml", cs.resolved_toml);  // for --resume after a crash
    }
    if (!quiet) {
        std::cerr << "seisph: " << cs.name << ": " << engine.particles().size() << " particles, "
                  << omp_get_max_threads() << " threads"
                  << (mpi ? " x " + std::to_string(mpi->comm().size()) + " MPI ranks" : "") << ", "
                  << engine.end_time() << " s simulated -> " << dir.string();
        if (ck)
            std::cerr << " (resumed at t = " << engine.time() << " s, step " << engine.stats().steps
                      << ")";
        std::cerr << "\nseisph: " << length << "\nseisph: " << memory << "\n";
    }
    // A write that fails (a full disk, a file-size limit) ends the run with exit 1 naming the
    // file; its temporary is removed, and a minimal summary.json says "failed" and why, where
    // there is still room for it.
    if (mpi) engine.distribute(mpi->comm());
    try {
        // Under mpirun rank 0 writes, checkpoints included (one process's checkpoint.bin, from
        // every particle: resumable on any number of ranks), and the others observe nothing
        // (Engine::run shows rank 0 every particle).
        RunWriter writer(dir, isatty(STDERR_FILENO) != 0, quiet);
        CheckpointingWriter checkpointing(writer, dir / "checkpoint.bin", cs,
                                          ck ? &ck->writer : nullptr);
        RunObserver nobody;
        CheckpointingWriter& observer = checkpointing;
        RunObserver& watcher = root ? static_cast<RunObserver&>(checkpointing) : nobody;
        // writer.finish across the ranks: every particle on rank 0
        const auto finish = [&](const std::string& status, const std::string& why,
                                double failure_time) {
            Json j;
            engine.with_global_view([&] { j = writer.finish(engine, status, why, failure_time); });
            return j;
        };
        RunControl control;
        control.stop = mpi ? nullptr : &g_signal;
        control.stop_after_steps = stop_after;
        if (crash_after > 0)
            control.after_step = [crash_after](const Engine& e) {
                if (e.stats().steps >= crash_after) std::_Exit(99);
            };
        if (oom_after > 0)
            control.after_step = [oom_after](const Engine& e) {
                if (e.stats().steps >= oom_after) throw std::bad_alloc();
            };
        set_oom_context("running case " + cs.name + " (" +
                        std::to_string(engine.particles().size()) + " particles, estimated at " +
                        estimate + ")");
        RunEnd end;
        try {
            end = engine.run(watcher, control);
        } catch (const DomainExitError& e) {
            // Soil that left [domain] at a plausible speed: the state is sound (every step passed
            // the health checks), only the model's ground ended. Write it as it is, under a status
            // of its own.
            finish("left_domain", e.what(), engine.time());
            if (!root) return kExitNumerical;
            std::cerr << "seisph: soil left the domain: " << e.what() << "\n"
                      << "seisph: the state at t = " << engine.time() << " s is in " << dir.string()
                      << " (summary.json status \"left_domain\"; exit " << kExitNumerical << ")\n";
            return kExitNumerical;
        } catch (const NumericalError& e) {
            // The state at the failure is the blow-up itself (velocities of 1e6 m/s, particles far
            // outside): metrics from it would be garbage. Write the last state that passed the
            // health checks instead, and say its time.
            const double t_fail = engine.time();
            std::ostringstream why;
            why << e.what();
            double state_t = t_fail;
            const auto* g = mpi ? nullptr : observer.restore_point();
            if (!g)
                why << "; no earlier state was kept in memory (too large: more than an eighth of "
                       "the "
                       "machine's memory), so the files hold the failing state";
            if (g) {
                engine.load_state(g->engine);
                writer.load_state(g->writer);
                state_t = engine.time();
                why << "; the files and metrics are those of the last state that passed the health "
                       "checks, t = "
                    << state_t << " s (step " << g->steps << ")";
            }
            finish("unstable", why.str(), t_fail);
            if (!root) return kExitNumerical;
            std::cerr << "seisph: numerical failure: " << e.what() << "\n"
                      << "seisph: the last good state (t = " << state_t << " s) is in "
                      << dir.string() << " (summary.json status \"unstable\")\n";
            return kExitNumerical;
        }
        if (end == RunEnd::interrupted) {
            const int sig = g_signal.load();
            std::ostringstream why;
            why << (sig == SIGTERM  ? "SIGTERM"
                    : sig == SIGINT ? "SIGINT"
                                    : "--stop-after-steps")
                << " at t = " << engine.time() << " s, step " << engine.stats().steps << "; "
                << (observer.written() > 0 ? "resume with: seisph run --resume " + dir.string()
                                           : std::string("the checkpoint could not be written"));
            finish("interrupted", why.str(), NAN);
            if (!root) return sig == SIGTERM ? 128 + SIGTERM : 128 + SIGINT;
            std::cerr << "seisph: interrupted: " << why.str() << "\n";
            return sig == SIGTERM ? 128 + SIGTERM : 128 + SIGINT;
        }
        const Json summary = finish("ok", "", NAN);
        if (!root) return kExitOk;
        const RunStats& st = engine.stats();
        std::cout << "seisph: " << cs.name << " done: " << st.steps << " steps, " << st.sim_time
                  << " s simulated in " << st.wall_s << " s wall, "
                  << (st.wall_s > 0 ? total_particles * double(st.steps) / st.wall_s / 1e6 : 0.0)
                  << " M particle-steps/s on " << omp_get_max_threads() << " threads\n";
        for (const auto& r : engine.stage_reports())
            if (r.stopped_at_rest)
                std::cout << "stage '" << r.name << "' stopped at rest at t = " << r.t_end
                          << " s\n";
        for (const auto& l : writer.verification().lines) std::cout << l << "\n";
        std::cout << "results: " << dir.string() << "/summary.json\n";
        if (verify && !writer.verification().passed) {
            std::cerr << "seisph: verification failed: " << writer.verification().kind
                      << " (see the line above and summary.json metrics.verification); exit "
                      << kExitVerificationFailed << " (--verify)\n";
            return kExitVerificationFailed;
        }
        return kExitOk;
    } catch (const std::bad_alloc&) {
        throw;
    } catch (const InputError&) {
        throw;
    } catch (const NumericalError&) {
        throw;
    } catch (const std::exception& e) {
        // A write that failed on rank 0 alone: the other ranks wait in the next exchange, so
        // the whole run ends with it.
        const int rc = root ? run_failed(dir, cs.name, engine, e.what()) : kExitOther;
        if (mpi) mpi->abort(rc);
        return rc;
    }
}

}  // namespace
SEISPH_COMMAND("run", 10,
               "run CASE.toml [--out DIR] [--set KEY=VALUE]... [--threads N] [--plugin-path "
               "DIR]... [--quiet] [--force] [--verify] [--max-memory SIZE]\n"
               "run --resume RUN_DIR [CASE.toml] [--set KEY=VALUE]...   (continue from "
               "RUN_DIR/checkpoint.bin)",
               cmd_run);
}  // namespace seisph::cli
