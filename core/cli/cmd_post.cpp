// seisph post RUN_DIR: recompute the metrics, slip surfaces and pictures of a finished run
// from its files (resolved.toml, particles/final.csv, monitors.csv), and rewrite the metrics
// of summary.json, keeping its other fields.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli.hpp"
#include "seisph/case.hpp"
#include "seisph/csv.hpp"
#include "seisph/errors.hpp"
#include "seisph/output.hpp"
#include "seisph/post.hpp"
#include "seisph/registry.hpp"

namespace fs = std::filesystem;

namespace seisph::cli {
namespace {

std::string read_text(const fs::path& f) {
    std::ifstream in(f, std::ios::binary);
    if (!in) throw InputError(f.string() + ": cannot open");
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// particles/final.csv with the slip-surface columns replaced (or added after eps_p).
std::string with_post_columns(const std::string& csv, const PostResult& r, const fs::path& file) {
    csv::Writer w;
    w.reserve(csv.size() + r.moved.size() * 8);
    std::size_t start = 0, row = 0, keep = 0;
    bool header = true;
    while (start < csv.size()) {
        auto end = csv.find('\n', start);
        if (end == std::string::npos) end = csv.size();
        const std::string line = csv.substr(start, end - start);
        start = end + 1;
        if (line.empty()) continue;
        // The first `keep` fields: everything up to eps_p.
        std::size_t pos = 0, n = 0;
        if (header) {
            for (std::size_t f = 0;; ++f) {
                const auto c = line.find(',', pos);
                const std::string name =
                    line.substr(pos, c == std::string::npos ? std::string::npos : c - pos);
                if (name == "eps_p") {
                    keep = f + 1;
                    break;
                }
                if (c == std::string::npos)
                    throw InputError(file.string() + ": the header has no column 'eps_p'");
                pos = c + 1;
            }
        }
        pos = 0;
        for (n = 0; n < keep; ++n) {
            const auto c = line.find(',', pos);
            pos = c == std::string::npos ? line.size() + 1 : c + 1;
        }
        w.text(std::string_view(line).substr(0, std::min(line.size(), pos - 1)));
        if (header) {
            w.text("shear_strain").text("sheared").text("moved").end();
            header = false;
            continue;
        }
        if (row >= r.moved.size())
            throw InputError(file.string() + ": more rows than particles read");
        write_post_columns(w, r.shear_strain[row], r.sheared[row], r.moved[row]);
        ++row;
    }
    return w.str();
}

int cmd_post(const std::vector<std::string>& args) {
    std::string run_dir;
    std::vector<std::string> sets, plugin_paths;
    po::options_description opts("post");
    opts.add_options()("run-dir", po::value(&run_dir)->required(), "run directory")(
        "set", po::value(&sets)->composing(),
        "override a [post] key, e.g. post.slip_threshold=0.3")(
        "plugin-path", po::value(&plugin_paths)->composing(), "plugin directory");
    po::positional_options_description pos;
    pos.add("run-dir", 1);
    parse(args, opts, pos);
    const fs::path dir(run_dir);
    if (!fs::is_directory(dir)) throw InputError("post " + run_dir + ": no such directory");
    for (const char* f : {"summary.json", "resolved.toml", "particles/final.csv", "monitors.csv"})
        if (!fs::is_regular_file(dir / f))
            throw InputError(
                "post " + run_dir + ": not a finished run directory (" + (dir / f).string() +
                " is missing; a run writes it, unless [output] particles_csv = false)");
    const auto overrides = parse_overrides(sets);
    for (const auto& o : overrides)
        if (o.key.rfind("post.", 0) != 0)
            throw InputError("--set " + o.key +
                             ": seisph post recomputes from the files and takes [post] keys "
                             "only (post.slip_threshold, post.thresholds, ...)");

    const std::string summary_text = read_text(dir / "summary.json");
    Json summary = parse_json_text(summary_text, (dir / "summary.json").string());
    const Json* metrics_old = summary.find("metrics");
    if (!metrics_old) throw InputError((dir / "summary.json").string() + ": no \"metrics\"");
    Registry registry;
    registry.set_search_path({plugin_paths.begin(), plugin_paths.end()});
    for (const auto& w : registry.warnings()) std::cerr << "seisph: warning: " << w << "\n";
    const Case c = load_case(dir / "resolved.toml", overrides, registry);

    PostParticles p = read_particles_csv(dir / "particles/final.csv", c);
    if (const Json* t = summary.find("sim_time_s")) p.time = t->number();
    MonitorSeries base, sliding;
    const auto monitors = read_monitors_csv(dir / "monitors.csv", c, base, &sliding);
    motion::InputMotion input;
    if (fs::is_regular_file(dir / "input_motion.csv"))
        input = read_input_motion_csv(dir / "input_motion.csv");
    const PostResult r =
        post_process(c, p, monitors, base, slope_limit_equilibrium(c), sliding, &input);
    Json metrics = r.metrics;
    // The primary slip surface was read from the state at its time during the run, and the
    // closed-form verification needs the engine's state (stresses, moduli): both kept as run,
    // in the run's order.
    if (const Json* v = metrics_old->get("primary_slip")) metrics["primary_slip"] = *v;
    if (const Json* v = metrics_old->find("verification")) metrics["verification"] = *v;

    const std::string status = json_top_string(summary_text, "status");
    write_file_atomic(
        dir / "particles/final.csv",
        with_post_columns(read_text(dir / "particles/final.csv"), r, dir / "particles/final.csv"));
    write_post_files(dir, c, p, monitors, base, r, status.empty() ? "unknown" : status);
    summary["metrics"] = metrics;
    write_file_atomic(dir / "summary.json", summary.dump() + "\n");

    const Json& m = r.metrics;
    std::cout << "seisph post: " << dir.string() << ": max displacement "
              << m.find("max_displacement_m")->number() << " m, influence range "
              << m.find("influence_range_m")->number() << " m";
    if (r.le.applicable) std::cout << ", Bishop FS " << r.le.critical.fs << ", k_y " << r.le.k_y;
    std::cout << "\nresults: " << (dir / "summary.json").string() << ", "
              << (dir / "report.md").string() << "\n";
    return kExitOk;
}

}  // namespace
SEISPH_COMMAND("post", 15,
               "post RUN_DIR [--set post.KEY=VALUE]...   recompute metrics, slip surfaces and "
               "pictures of a finished run",
               cmd_post);
}  // namespace seisph::cli
