// seisph sweep: parametric studies (see seisph/sweep.hpp).
#include "seisph/sweep.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <toml++/toml.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <future>
#include <iostream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <thread>

#include "seisph/errors.hpp"
#include "seisph/json.hpp"
#include "seisph/limit_equilibrium.hpp"
#include "seisph/output.hpp"
#include "seisph/params.hpp"
#include "seisph/plot.hpp"
#include "seisph/registry.hpp"

extern char** environ;

namespace fs = std::filesystem;

namespace seisph {
namespace {

std::string read_text(const fs::path& p) {
    std::ifstream in(p);
    if (!in) return {};
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

/// The summary of a finished case, or nullopt when there is none (or it does not parse).
std::optional<Json> read_summary(const fs::path& dir) {
    const std::string text = read_text(dir / "summary.json");
    if (text.empty()) return std::nullopt;
    try {
        return parse_json_text(text, (dir / "summary.json").string());
    } catch (const std::exception&) {
        return std::nullopt;
    }
}

// ---- strict study file -------------------------------------------------------------------

std::string where(const fs::path& file, const toml::node* n) {
    std::string w = file.string();
    if (n && n->source().begin.line > 0)
        w.append(":")
            .append(std::to_string(n->source().begin.line))
            .append(":")
            .append(std::to_string(n->source().begin.column));
    return w;
}

[[noreturn]] void fail(const fs::path& file, const toml::node* n, const std::string& path,
                       const std::string& msg) {
    throw InputError(where(file, n) + ": " + path + ": " + msg);
}

void check_keys(const fs::path& file, const toml::table& t, const std::string& path,
                const std::vector<std::string>& valid) {
    for (const auto& [k, v] : t) {
        const std::string key(k.str());
        if (std::find(valid.begin(), valid.end(), key) != valid.end()) continue;
        std::string msg = "unknown key";
        if (auto near = nearest_name(key, valid); !near.empty())
            msg.append(" (did you mean '").append(near).append("'?)");
        std::string list;
        for (const auto& s : valid) list.append(list.empty() ? "" : ", ").append(s);
        msg.append("; valid keys here: ").append(list);
        fail(file, &v, path.empty() ? key : path + "." + key, msg);
    }
}

/// A TOML value as the text --set takes (strings quoted, reals with a decimal point).
std::string toml_text(const toml::node& n) {
    if (auto s = n.as_string()) {
        std::string out = "\"";
        for (char c : s->get()) {
            if (c == '"' || c == '\\') out += '\\';
            if (c == '\n') {
                out += "\\n";
                continue;
            }
            out += c;
        }
        return out + "\"";
    }
    if (auto i = n.as_integer()) return std::to_string(i->get());
    if (auto d = n.as_floating_point()) {
        const double v = d->get();
        if (std::isnan(v)) return "nan";
        if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
        char buf[40];
        std::snprintf(buf, sizeof buf, "%.17g", v);
        std::string out = buf;
        if (out.find_first_of(".e") == std::string::npos) out += ".0";
        return out;
    }
    if (auto b = n.as_boolean()) return b->get() ? "true" : "false";
    if (auto a = n.as_array()) {
        std::string out = "[";
        for (std::size_t i = 0; i < a->size(); ++i)
            out.append(i ? ", " : "").append(toml_text(*a->get(i)));
        return out + "]";
    }
    throw InputError("unsupported value (tables cannot be set as one value; set their keys)");
}

/// Column text of a values-axis entry: numbers without trailing zeros.
std::string column_text(const toml::node& n) {
    if (auto s = n.as_string()) return s->get();
    if (auto d = n.as_floating_point()) return format_value(ParamValue(d->get()));
    if (auto a = n.as_array()) {  // space-separated: the cell stays one CSV field
        std::string out;
        for (std::size_t i = 0; i < a->size(); ++i)
            out.append(i ? " " : "").append(column_text(*a->get(i)));
        return out;
    }
    return toml_text(n);
}

std::vector<Override> read_overrides(const fs::path& file, const toml::node* n,
                                     const std::string& path) {
    std::vector<Override> out;
    if (!n) return out;
    const auto* t = n->as_table();
    if (!t)
        fail(file, n, path,
             "expected a table of KEY = VALUE overrides, e.g. \"discretisation.spacing\" = 0.4");
    for (const auto& [k, v] : *t) {
        const std::string key(k.str());
        if (v.is_table())
            fail(file, &v, path + "." + key,
                 "a whole table cannot be set; quote the dotted key instead, e.g. \"" + key +
                     ".name\" = value");
        try {
            out.push_back({key, toml_text(v)});
        } catch (const InputError& e) {
            fail(file, &v, path + ".\"" + key + "\"", e.what());
        }
    }
    return out;
}

bool valid_case_name(const std::string& s) {
    if (s.empty() || s == "." || s == "..") return false;
    return std::all_of(s.begin(), s.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' ||
               c == '+';
    });
}

}  // namespace

Study load_study(const fs::path& file, bool quick, const std::vector<Override>& extra) {
    toml::table root;
    {
        std::ifstream in(file);
        if (!in) throw InputError(file.string() + ": cannot open the study file");
        try {
            root = toml::parse(in, file.string());
        } catch (const toml::parse_error& e) {
            throw InputError(file.string() + ":" + std::to_string(e.source().begin.line) + ":" +
                             std::to_string(e.source().begin.column) +
                             ": TOML syntax error: " + std::string(e.description()));
        }
    }
    check_keys(file, root, "", {"study", "axes", "quick"});
    Study s;
    s.file = file;
    const auto* st = root.get("study") ? root.get("study")->as_table() : nullptr;
    if (!st)
        fail(file, root.get("study"), "study",
             "missing required table [study] (with at least base = \"CASE.toml\")");
    check_keys(file, *st, "study",
               {"name", "description", "base", "change", "x_axis", "series_axis", "set"});
    auto str = [&](const char* key, std::string def) {
        const toml::node* n = st->get(key);
        if (!n) return def;
        if (!n->is_string()) fail(file, n, std::string("study.") + key, "expected a string");
        return n->as_string()->get();
    };
    s.name = str("name", file.stem().string());
    if (!valid_case_name(s.name))
        fail(file, st->get("name"), "study.name",
             "\"" + s.name + "\": letters, digits, '_', '-', '.' and '+' only");
    s.description = str("description", "");
    s.change = str("change", "");
    const std::string base = str("base", "");
    if (base.empty())
        fail(file, st, "study.base", "missing: the base case file, relative to the study file");
    s.base = fs::absolute(file.parent_path() / base).lexically_normal();
    if (!fs::is_regular_file(s.base))
        fail(file, st->get("base"), "study.base",
             "\"" + base + "\": no such file (" + s.base.string() + ")");
    const std::vector<Override> common = read_overrides(file, st->get("set"), "study.set");

    // axes
    struct Level {
        std::string column, label;
        std::vector<Override> set;
    };
    std::vector<std::vector<Level>> axes;
    const toml::node* an = root.get("axes");
    if (!an)
        fail(file, &root, "axes",
             "missing: at least one [[axes]] table (name, key and values, or name and levels)");
    const auto* aa = an->as_array();
    if (!aa || aa->empty() || !aa->is_homogeneous(toml::node_type::table))
        fail(file, an, "axes", "expected an array of tables [[axes]]");
    for (std::size_t i = 0; i < aa->size(); ++i) {
        const auto& t = *aa->get(i)->as_table();
        const std::string path = "axes[" + std::to_string(i) + "]";
        check_keys(file, t, path, {"name", "key", "values", "labels", "levels"});
        const toml::node* nn = t.get("name");
        if (!nn || !nn->is_string() || !valid_case_name(nn->as_string()->get()))
            fail(file, nn ? nn : &t, path + ".name",
                 "required: the study.csv column (letters, digits, '_', '-')");
        const std::string name = nn->as_string()->get();
        for (const auto& other : s.axis_names)
            if (other == name)
                fail(file, nn, path + ".name", "\"" + name + "\": another axis has this name");
        if (name == "case" || name == "status")
            fail(file, nn, path + ".name", "\"" + name + "\" is a column of its own in study.csv");
        std::vector<Level> levels;
        const toml::node* vals = t.get("values");
        const toml::node* lev = t.get("levels");
        if ((vals != nullptr) == (lev != nullptr))
            fail(file, &t, path,
                 "give either key and values (one key over several values) or levels (named sets "
                 "of overrides)");
        if (vals) {
            const toml::node* kn = t.get("key");
            if (!kn || !kn->is_string() || kn->as_string()->get().empty())
                fail(file, kn ? kn : &t, path + ".key",
                     "required with values: the config key, e.g. \"bodies.slope.angle\"");
            const auto* va = vals->as_array();
            if (!va || va->empty())
                fail(file, vals, path + ".values", "expected a non-empty array of values");
            const toml::node* ln = t.get("labels");
            const toml::array* la = ln ? ln->as_array() : nullptr;
            if (ln &&
                (!la || la->size() != va->size() || !la->is_homogeneous(toml::node_type::string)))
                fail(file, ln, path + ".labels",
                     "expected " + std::to_string(va->size()) + " strings, one per value");
            for (std::size_t j = 0; j < va->size(); ++j) {
                Level l;
                try {
                    l.set.push_back({kn->as_string()->get(), toml_text(*va->get(j))});
                } catch (const InputError& e) {
                    fail(file, va->get(j), path + ".values[" + std::to_string(j) + "]", e.what());
                }
                l.column = column_text(*va->get(j));
                l.label = la ? la->get(j)->as_string()->get() : name + "-" + l.column;
                levels.push_back(std::move(l));
            }
            s.axis_numeric.push_back(va->is_homogeneous(toml::node_type::floating_point) ||
                                     va->is_homogeneous(toml::node_type::integer));
        } else {
            if (t.get("key"))
                fail(file, t.get("key"), path + ".key",
                     "not used with levels (each level has its own set)");
            if (t.get("labels"))
                fail(file, t.get("labels"), path + ".labels",
                     "not used with levels (each level has its label)");
            const auto* la = lev->as_array();
            if (!la || la->empty() || !la->is_homogeneous(toml::node_type::table))
                fail(file, lev, path + ".levels",
                     "expected a non-empty array of tables { name, label, set }");
            for (std::size_t j = 0; j < la->size(); ++j) {
                const auto& lt = *la->get(j)->as_table();
                const std::string lpath = path + ".levels[" + std::to_string(j) + "]";
                check_keys(file, lt, lpath, {"name", "label", "set"});
                const toml::node* ln = lt.get("name");
                if (!ln || !ln->is_string() || ln->as_string()->get().empty())
                    fail(file, ln ? ln : &lt, lpath + ".name",
                         "required: the level's value in study.csv");
                Level l;
                l.column = ln->as_string()->get();
                const toml::node* lb = lt.get("label");
                if (lb && !lb->is_string()) fail(file, lb, lpath + ".label", "expected a string");
                l.label = lb ? lb->as_string()->get() : name + "-" + l.column;
                l.set = read_overrides(file, lt.get("set"), lpath + ".set");
                levels.push_back(std::move(l));
            }
            // Levels named by numbers ("30", "40") plot over a numeric x axis too.
            s.axis_numeric.push_back(std::all_of(levels.begin(), levels.end(), [](const Level& l) {
                char* end = nullptr;
                std::strtod(l.column.c_str(), &end);
                return end != l.column.c_str() && *end == '\0';
            }));
        }
        std::set<std::string> seen;
        for (const auto& l : levels) {
            if (!valid_case_name(l.label))
                fail(file, &t, path,
                     "label \"" + l.label +
                         "\": letters, digits, '_', '-', '.' and '+' only (it names a folder)");
            if (!seen.insert(l.label).second)
                fail(file, &t, path, "label \"" + l.label + "\" appears twice");
        }
        s.axis_names.push_back(name);
        axes.push_back(std::move(levels));
    }
    std::vector<Override> quick_set;
    if (quick) {
        if (!root.get("quick"))
            fail(file, &root, "quick", "--quick given but the study has no [quick] table");
        quick_set = read_overrides(file, root.get("quick"), "quick");
    } else {
        read_overrides(file, root.get("quick"), "quick");  // checked all the same
    }
    auto axis_ref = [&](const char* key, std::size_t def) -> std::string {
        const toml::node* n = st->get(key);
        if (!n) return def < s.axis_names.size() ? s.axis_names[def] : "";
        if (!n->is_string())
            fail(file, n, std::string("study.") + key, "expected the name of an axis (a string)");
        const std::string v = n->as_string()->get();
        if (std::find(s.axis_names.begin(), s.axis_names.end(), v) == s.axis_names.end()) {
            std::string msg = "\"" + v + "\": no axis of that name";
            if (auto near = nearest_name(v, s.axis_names); !near.empty())
                msg.append(" (did you mean '").append(near).append("'?)");
            fail(file, n, std::string("study.") + key, msg);
        }
        return v;
    };
    s.x_axis = axis_ref("x_axis", 0);
    s.series_axis = axis_ref("series_axis", s.x_axis == s.axis_names[0] ? 1 : 0);
    if (s.series_axis == s.x_axis) s.series_axis.clear();

    // the product of the axes, first axis outermost
    std::vector<std::size_t> idx(axes.size(), 0);
    for (;;) {
        StudyCase c;
        for (std::size_t a = 0; a < axes.size(); ++a)
            c.name.append(a ? "_" : "").append(axes[a][idx[a]].label);
        // Each case's run is named after the study and the case (its pictures' titles).
        c.overrides.push_back({"case.name", "\"" + s.name + "_" + c.name + "\""});
        c.overrides.insert(c.overrides.end(), common.begin(), common.end());
        for (std::size_t a = 0; a < axes.size(); ++a) {
            const Level& l = axes[a][idx[a]];
            c.columns.emplace_back(s.axis_names[a], l.column);
            c.overrides.insert(c.overrides.end(), l.set.begin(), l.set.end());
        }
        c.overrides.insert(c.overrides.end(), quick_set.begin(), quick_set.end());
        c.overrides.insert(c.overrides.end(), extra.begin(), extra.end());
        s.cases.push_back(std::move(c));
        std::size_t a = axes.size();
        while (a > 0 && ++idx[a - 1] == axes[a - 1].size()) idx[--a] = 0;
        if (a == 0) break;
    }
    return s;
}

namespace {

// ---- limit equilibrium of a generated slope ----------------------------------------------

struct Bishop {
    bool ok = false;
    double fs = NAN, k_y = NAN, height = NAN;
};

struct SlopeKey {
    double H, beta, crest, toe, base, c, phi, gamma;
    auto operator<=>(const SlopeKey&) const = default;
};

/// The slope section of a case whose first soil body is shape = "slope" with a
/// drucker_prager (or any c-phi) material, read from its resolved case.
std::optional<SlopeKey> slope_of(const Case& cs) {
    toml::table t;
    try {
        const std::string text = cs.resolved_toml;
        t = toml::parse(text);
    } catch (const toml::parse_error&) {
        return std::nullopt;
    }
    const auto* bodies = t["bodies"].as_table();
    if (!bodies) return std::nullopt;
    for (const auto& [name, node] : *bodies) {
        const auto* b = node.as_table();
        if (!b || b->get_as<std::string>("shape") == nullptr ||
            b->get_as<std::string>("shape")->get() != "slope")
            continue;
        auto num = [](const toml::table& tt, const char* k) -> double {
            const toml::node* n = tt.get(k);
            if (!n) return NAN;
            if (auto d = n->as_floating_point()) return d->get();
            if (auto i = n->as_integer()) return static_cast<double>(i->get());
            return NAN;
        };
        const auto* mat = b->get_as<std::string>("material");
        const auto* m = mat ? t["materials"][mat->get()].as_table() : nullptr;
        if (!m) return std::nullopt;
        SlopeKey k{};
        k.H = num(*b, "height");
        k.beta = num(*b, "angle") * std::numbers::pi / 180;
        k.crest = num(*b, "crest_length");
        k.toe = num(*b, "toe_length");
        k.base = num(*b, "base_thickness");
        k.c = num(*m, "cohesion");
        k.phi = num(*m, "friction_angle") * std::numbers::pi / 180;
        double g = 0;
        for (int d = 0; d < kDim; ++d) g += cs.gravity[d] * cs.gravity[d];
        k.gamma = num(*m, "density") * std::sqrt(g);
        if (!std::isfinite(k.H + k.beta + k.crest + k.toe + k.base + k.c + k.phi + k.gamma) ||
            k.gamma <= 0)
            return std::nullopt;
        return k;
    }
    return std::nullopt;
}

Bishop bishop_of(const SlopeKey& k) {
    Bishop b;
    b.height = k.H;
    try {
        // SlopeSection::simple reads lengths <= 0 as "3 H": a slope with no level ground in
        // front of the toe gets a sliver instead.
        const auto sec = SlopeSection::simple(k.H, k.beta, k.gamma, k.c, k.phi, k.base,
                                              k.toe > 0 ? k.toe : 1e-3 * k.H,
                                              k.crest > 0 ? k.crest : 1e-3 * k.H);
        const BishopResult r = bishop_search(sec);
        if (!r.ok()) return b;
        b.ok = true;
        b.fs = r.fs;
        b.k_y = yield_coefficient(sec);
    } catch (const std::exception&) {
        b.ok = false;
    }
    return b;
}

// ---- running the cases -------------------------------------------------------------------

std::string overrides_text(const StudyCase& c) {
    std::string s;
    for (const auto& o : c.overrides) s.append(o.key).append("=").append(o.value).append("\n");
    return s;
}

struct Running {
    pid_t pid;
    std::size_t index;
    std::chrono::steady_clock::time_point start;
};

pid_t spawn_case(const SweepOptions& opt, const Study& s, const StudyCase& c, const fs::path& dir) {
    std::vector<std::string> args = {"seisph",
                                     "run",
                                     s.base.string(),
                                     "--out",
                                     dir.string(),
                                     "--threads",
                                     std::to_string(opt.threads),
                                     "--quiet",
                                     "--force"};
    for (const auto& p : opt.plugin_paths) args.insert(args.end(), {"--plugin-path", p});
    for (const auto& o : c.overrides) args.insert(args.end(), {"--set", o.key + "=" + o.value});
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    const std::string log = (dir.parent_path() / (c.name + ".log")).string();
    posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                     0644);
    posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
    posix_spawn_file_actions_addclose(&fa, STDIN_FILENO);
    pid_t pid = -1;
    const std::string exe = opt.exe.string();
    const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) return -1;
    return pid;
}

struct Row {
    std::string status = "not_run";
    int exit_code = -1;
    double wall_s = NAN, sim_time = NAN;
    double steps = NAN, particles = NAN, soil_area = NAN;
    double max_disp = NAN, influence = NAN, runout = NAN, toe_runout = NAN;
    std::map<double, double> volumes;  ///< threshold -> m^3
    std::map<double, double> fronts;   ///< deposit thickness -> front_at_thickness_m
    double fs = NAN, k_y = NAN, height = NAN;
    double run_fs = NAN, run_k_y = NAN, newmark = NAN, slip_iou = NAN, slip_bishop_iou = NAN;
    bool resumed = false;
};

std::string csv_number(double v) {
    if (!std::isfinite(v)) return "";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

std::string threshold_text(double t) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", t);
    return buf;
}

// ---- trends for the report ---------------------------------------------------------------

struct Fit {
    double slope = NAN, intercept = NAN, r2 = NAN;
};
Fit linear_fit(const std::vector<double>& x, const std::vector<double>& y) {
    Fit f;
    const std::size_t n = x.size();
    if (n < 2) return f;
    double mx = 0, my = 0;
    for (std::size_t i = 0; i < n; ++i) mx += x[i], my += y[i];
    mx /= n, my /= n;
    double sxx = 0, sxy = 0, syy = 0;
    for (std::size_t i = 0; i < n; ++i)
        sxx += (x[i] - mx) * (x[i] - mx), sxy += (x[i] - mx) * (y[i] - my),
            syy += (y[i] - my) * (y[i] - my);
    if (sxx <= 0) return f;
    f.slope = sxy / sxx;
    f.intercept = my - f.slope * mx;
    f.r2 = syy > 0 ? sxy * sxy / (sxx * syy) : 1.0;
    return f;
}

std::string fmt(double v, int prec = 3) {
    if (!std::isfinite(v)) return "n/a";
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    return buf;
}

}  // namespace

int run_sweep(const SweepOptions& opt, Registry& registry) {
    const Study s = load_study(opt.study_file, opt.quick, opt.extra);
    if (opt.threads < 1)
        throw InputError("--threads " + std::to_string(opt.threads) + ": must be >= 1");
    if (opt.jobs < 0)
        throw InputError("--jobs " + std::to_string(opt.jobs) +
                         ": must be >= 1 (0 = cores / threads)");
    const int cores = std::max(1u, std::thread::hardware_concurrency());
    const int jobs = opt.jobs > 0 ? opt.jobs : std::max(1, cores / opt.threads);

    // Every case is parsed with its overrides before anything runs or is written.
    std::vector<Case> cases;
    for (const auto& c : s.cases) {
        try {
            cases.push_back(parse_case(read_text(s.base), s.base.string(), c.overrides, registry));
        } catch (const InputError& e) {
            throw InputError(opt.study_file.string() + ": case " + c.name + " (" + s.base.string() +
                             " with the study's overrides): " + e.what());
        }
    }
    const fs::path dir =
        opt.out.empty() ? fs::path("runs") / (s.name + (opt.quick ? "_quick" : "")) : opt.out;
    try {
        fs::create_directories(dir / "cases");
        write_file_atomic(dir / ".seisph-write-test", "");
        fs::remove(dir / ".seisph-write-test");
    } catch (const std::exception& e) {
        throw InputError("--out " + dir.string() + ": cannot write there: " + e.what());
    }

    // Limit equilibrium of each distinct slope, alongside the runs.
    std::map<SlopeKey, std::shared_future<Bishop>> bishop;
    std::vector<std::optional<SlopeKey>> slope_keys;
    for (const auto& cs : cases) {
        slope_keys.push_back(slope_of(cs));
        if (slope_keys.back() && !bishop.count(*slope_keys.back())) {
            const SlopeKey k = *slope_keys.back();
            bishop[k] = std::async(std::launch::deferred, [k] { return bishop_of(k); }).share();
        }
    }
    auto bishop_thread = std::async(std::launch::async, [&] {
        for (auto& [k, f] : bishop) f.wait();
    });

    std::vector<Row> rows(s.cases.size());
    std::vector<std::size_t> todo;
    for (std::size_t i = 0; i < s.cases.size(); ++i) {
        const fs::path cdir = dir / "cases" / s.cases[i].name;
        const auto sum = read_summary(cdir);
        const bool ok = sum && sum->get("status") && sum->get("status")->string() &&
                        *sum->get("status")->string() == "ok";
        if (ok && read_text(cdir / "sweep_overrides.txt") == overrides_text(s.cases[i])) {
            rows[i].resumed = true;
            continue;
        }
        todo.push_back(i);
    }
    if (!opt.quiet)
        std::cerr << "seisph sweep: " << s.name << ": " << s.cases.size() << " cases ("
                  << todo.size() << " to run, " << s.cases.size() - todo.size()
                  << " finished before), " << jobs << " at a time, " << opt.threads
                  << " thread(s) each -> " << dir.string() << "\n";
    const auto t_start = std::chrono::steady_clock::now();
    std::vector<Running> running;
    std::size_t next = 0, done = 0;
    bool spawn_failed = false;
    while (next < todo.size() || !running.empty()) {
        while (next < todo.size() && static_cast<int>(running.size()) < jobs) {
            const std::size_t i = todo[next++];
            const fs::path cdir = dir / "cases" / s.cases[i].name;
            fs::create_directories(cdir);
            fs::remove(cdir / "sweep_overrides.txt");
            fs::remove(cdir / "summary.json");  // a result left from an earlier, failed try
            const pid_t pid = spawn_case(opt, s, s.cases[i], cdir);
            if (pid < 0) {
                rows[i].status = "not_started";
                spawn_failed = true;
                std::cerr << "seisph sweep: " << s.cases[i].name << ": cannot start "
                          << opt.exe.string() << "\n";
                continue;
            }
            running.push_back({pid, i, std::chrono::steady_clock::now()});
        }
        if (running.empty()) break;
        int wstatus = 0;
        const pid_t pid = waitpid(-1, &wstatus, 0);
        if (pid < 0) {
            if (errno == EINTR) continue;
            break;
        }
        auto it = std::find_if(running.begin(), running.end(),
                               [&](const Running& r) { return r.pid == pid; });
        if (it == running.end()) continue;
        const std::size_t i = it->index;
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - it->start).count();
        running.erase(it);
        Row& r = rows[i];
        r.exit_code = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : 128 + WTERMSIG(wstatus);
        const fs::path cdir = dir / "cases" / s.cases[i].name;
        if (r.exit_code == 0)
            write_file_atomic(cdir / "sweep_overrides.txt", overrides_text(s.cases[i]));
        ++done;
        if (!opt.quiet)
            std::cerr << "seisph sweep: [" << done << "/" << todo.size() << "] " << s.cases[i].name
                      << ": exit " << r.exit_code << " after " << fmt(wall, 4)
                      << " s (log: " << (dir / "cases").string() << "/" << s.cases[i].name
                      << ".log)\n";
    }
    bishop_thread.wait();

    // Collect the results.
    std::set<double> thresholds, thicknesses;
    for (std::size_t i = 0; i < s.cases.size(); ++i) {
        Row& r = rows[i];
        const fs::path cdir = dir / "cases" / s.cases[i].name;
        if (slope_keys[i]) {
            const Bishop b = bishop.at(*slope_keys[i]).get();
            r.height = b.height;
            if (b.ok) r.fs = b.fs, r.k_y = b.k_y;
        }
        if (r.status == "not_started") continue;
        const auto sum = read_summary(cdir);
        if (!sum) {
            r.status = r.exit_code == 2 ? "bad_input" : "failed";
            continue;
        }
        if (r.resumed) r.exit_code = 0;
        const Json* st = sum->get("status");
        r.status = st && st->string() ? *st->string() : "failed";
        if (r.exit_code != 0 && r.status == "ok")
            r.status = "failed";  // summary left over from before
        r.wall_s = sum->number_at("wall_s");
        r.sim_time = sum->number_at("sim_time_s");
        r.steps = sum->number_at("steps");
        r.particles = sum->number_at("particles.total");
        r.soil_area = sum->number_at("particles.soil") * std::pow(cases[i].dx, kDim);
        r.max_disp = sum->number_at("metrics.max_displacement_m");
        r.influence = sum->number_at("metrics.influence_range_m");
        r.runout = sum->number_at("metrics.runout_m");
        r.toe_runout = sum->number_at("metrics.toe_runout_m");
        if (const Json* v = sum->at("metrics.sliding_volume_m3"); v && v->members())
            for (const auto& [k, val] : *v->members()) {
                const double t = std::strtod(k.c_str(), nullptr);
                r.volumes[t] = val.number();
                thresholds.insert(t);
            }
        if (const Json* v = sum->at("metrics.front_at_thickness_m"); v && v->members())
            for (const auto& [k, val] : *v->members()) {
                const double t = std::strtod(k.c_str(), nullptr);
                r.fronts[t] = val.number();
                thicknesses.insert(t);
            }
        // Limit equilibrium from the run itself where it reports one (it sees the same slope).
        // What the run itself reports, where it does (limit equilibrium, Newmark, slip surface).
        r.run_fs = sum->number_at("metrics.limit_equilibrium.fs_static");
        r.run_k_y = sum->number_at("metrics.limit_equilibrium.k_y");
        r.newmark = sum->number_at("metrics.newmark_displacement_m");
        r.slip_iou = sum->number_at("metrics.slip_surface.iou");
        r.slip_bishop_iou = sum->number_at("metrics.slip_surface.bishop_iou");
    }

    // study.csv
    {
        std::ostringstream os;
        os << "case";
        for (const auto& a : s.axis_names) os << "," << a;
        os << ",status,exit_code,wall_s,steps,particles,sim_time_s,max_displacement_m,influence_"
              "range_m,runout_m,toe_runout_m";
        for (double t : thresholds) os << ",sliding_volume_m3_" << threshold_text(t);
        for (double t : thicknesses) os << ",front_at_thickness_m_" << threshold_text(t);
        os << ",soil_volume_m3,slope_height_m,max_displacement_over_height,bishop_fs,bishop_k_y,"
              "run_fs_static,run_"
              "k_y,"
              "newmark_displacement_m,slip_surface_iou,slip_surface_bishop_iou\n";
        for (std::size_t i = 0; i < s.cases.size(); ++i) {
            const Row& r = rows[i];
            os << s.cases[i].name;
            for (const auto& [k, v] : s.cases[i].columns) os << "," << v;
            os << "," << r.status << "," << r.exit_code << "," << csv_number(r.wall_s) << ","
               << csv_number(r.steps) << "," << csv_number(r.particles) << ","
               << csv_number(r.sim_time) << "," << csv_number(r.max_disp) << ","
               << csv_number(r.influence) << "," << csv_number(r.runout) << ","
               << csv_number(r.toe_runout);
            for (double t : thresholds) {
                auto it = r.volumes.find(t);
                os << "," << (it == r.volumes.end() ? "" : csv_number(it->second));
            }
            for (double t : thicknesses) {
                auto it = r.fronts.find(t);
                os << "," << (it == r.fronts.end() ? "" : csv_number(it->second));
            }
            os << "," << csv_number(r.soil_area) << "," << csv_number(r.height) << ","
               << csv_number(r.max_disp / r.height) << "," << csv_number(r.fs) << ","
               << csv_number(r.k_y) << "," << csv_number(r.run_fs) << "," << csv_number(r.run_k_y)
               << "," << csv_number(r.newmark) << "," << csv_number(r.slip_iou) << ","
               << csv_number(r.slip_bishop_iou) << "\n";
        }
        write_file_atomic(dir / "study.csv", os.str());
    }

    // Plots over the x axis, one line per level of the series axis.
    const auto xi = static_cast<std::size_t>(
        std::find(s.axis_names.begin(), s.axis_names.end(), s.x_axis) - s.axis_names.begin());
    const bool x_numeric = s.axis_numeric[xi];
    std::vector<std::string> levels;  // of the series axis, in order of appearance
    auto column = [&](std::size_t i, const std::string& axis) {
        for (const auto& [k, v] : s.cases[i].columns)
            if (k == axis) return v;
        return std::string();
    };
    for (std::size_t i = 0; i < s.cases.size(); ++i) {
        const std::string l = s.series_axis.empty() ? "" : column(i, s.series_axis);
        if (std::find(levels.begin(), levels.end(), l) == levels.end()) levels.push_back(l);
    }
    // Points (x, row) of one level, in x order; only finished cases.
    auto points = [&](const std::string& level) {
        std::vector<std::pair<double, std::size_t>> p;
        for (std::size_t i = 0; i < s.cases.size(); ++i) {
            if (rows[i].status != "ok") continue;
            if (!s.series_axis.empty() && column(i, s.series_axis) != level) continue;
            p.emplace_back(std::strtod(column(i, s.x_axis).c_str(), nullptr), i);
        }
        std::sort(p.begin(), p.end());
        return p;
    };
    std::vector<std::string> pictures;
    if (x_numeric) {
        auto label = [&](const std::string& level) {
            return s.series_axis.empty() ? std::string() : s.series_axis + " = " + level;
        };
        std::vector<plot::Series> vol, infl;
        std::size_t colour = 0;
        for (const auto& level : levels) {
            const auto p = points(level);
            plot::Series f{label(level), {}, {}, plot::palette(colour++), true};
            for (const auto& [x, i] : p) f.x.push_back(x), f.y.push_back(rows[i].influence);
            infl.push_back(f);
        }
        std::size_t k = 0;
        for (double t : thresholds) {
            std::size_t li = 0;
            for (const auto& level : levels) {
                plot::Series v{
                    threshold_text(t) + " m" + (s.series_axis.empty() ? "" : ", " + label(level)),
                    {},
                    {},
                    plot::palette(k),
                    true};
                // every level but the last (shaking = true here) in a lighter tint of the same
                // colour
                if (++li < levels.size())
                    v.colour = {static_cast<std::uint8_t>((v.colour.r + 2 * 255) / 3),
                                static_cast<std::uint8_t>((v.colour.g + 2 * 255) / 3),
                                static_cast<std::uint8_t>((v.colour.b + 2 * 255) / 3)};
                for (const auto& [x, i] : points(level)) {
                    auto it = rows[i].volumes.find(t);
                    v.x.push_back(x), v.y.push_back(it == rows[i].volumes.end() ? NAN : it->second);
                }
                vol.push_back(v);
            }
            ++k;
        }
        try {
            const std::string fv = "sliding_volume_vs_" + s.x_axis + ".png",
                              fi = "influence_range_vs_" + s.x_axis + ".png";
            plot::line_png((dir / fv).string(), vol,
                           {"Sliding volume per displacement threshold (as the paper's Fig. 9; 1 m "
                            "of slope length)",
                            s.x_axis, "sliding volume (m³)"});
            plot::line_png(
                (dir / fi).string(), infl,
                {"Influence range: maximum horizontal displacement (as the paper's Fig. 10)",
                 s.x_axis, "influence range (m)"});
            pictures = {fv, fi};
        } catch (const std::exception& e) {
            std::cerr << "seisph sweep: warning: plots not written: " << e.what() << "\n";
        }
    }

    // report.md
    std::ostringstream md;
    md << "# Study " << s.name << (opt.quick ? " (quick)" : "") << "\n\n";
    if (!s.description.empty()) md << s.description << "\n\n";
    md << "Base case: `" << s.base.string() << "`; " << s.cases.size() << " cases over ";
    for (std::size_t a = 0; a < s.axis_names.size(); ++a)
        md << (a ? " x " : "") << "`" << s.axis_names[a] << "`";
    md << ". Displacements are measured from the end of the geostatic stage.\n\n";
    if (!s.change.empty()) md << "**Change against the base case:** " << s.change << "\n\n";
    if (opt.quick) {
        md << "**Quick run** (`--quick`): coarser and shorter than the study proper; its numbers "
              "test the "
              "machinery and the trends, not the paper's values.\n\n";
    }
    bool any_override = false;
    for (const auto& o : s.cases.front().overrides) {
        bool everywhere = true;  // the same key and value in every case
        for (const auto& c : s.cases)
            everywhere =
                everywhere &&
                std::any_of(c.overrides.begin(), c.overrides.end(), [&](const Override& o2) {
                    return o2.key == o.key && o2.value == o.value;
                });
        if (!everywhere) continue;
        if (!any_override) md << "Overrides common to every case: ";
        md << (any_override ? ", " : "") << "`" << o.key << " = " << o.value << "`";
        any_override = true;
    }
    if (any_override) md << ".\n\n";

    md << "| case |";
    for (const auto& a : s.axis_names) md << " " << a << " |";
    md << " status | wall (s) | steps | max displacement (m) | u_max / H | influence range (m) |";
    for (double t : thresholds) md << " V(" << threshold_text(t) << " m) (m³) |";
    md << " Bishop FS | k_y |\n|---|";
    for (std::size_t a = 0; a < s.axis_names.size() + 7 + thresholds.size(); ++a) md << "---|";
    md << "\n";
    for (std::size_t i = 0; i < s.cases.size(); ++i) {
        const Row& r = rows[i];
        md << "| " << s.cases[i].name << " |";
        for (const auto& [k, v] : s.cases[i].columns) md << " " << v << " |";
        md << " " << r.status << (r.resumed ? " (earlier run)" : "") << " | " << fmt(r.wall_s, 4)
           << " | " << fmt(r.steps, 7) << " | " << fmt(r.max_disp) << " | "
           << fmt(r.max_disp / r.height, 2) << " | " << fmt(r.influence) << " |";
        for (double t : thresholds) {
            auto it = r.volumes.find(t);
            md << " " << (it == r.volumes.end() ? "n/a" : fmt(it->second)) << " |";
        }
        md << " " << fmt(r.fs) << " | " << fmt(r.k_y) << " |\n";
    }
    md << "\nBishop FS: Bishop's simplified method, critical circle of a grid search over the "
          "generated "
          "slope, computed by the sweep from each case's resolved slope and soil "
          "(seisph/limit_equilibrium.hpp); k_y: the pseudo-static horizontal coefficient at which "
          "it "
          "reaches 1 (0 where the slope does not stand).";
    for (std::size_t i = 0; i < s.cases.size(); ++i)
        if (std::isfinite(rows[i].run_fs) && std::isfinite(rows[i].fs) &&
            std::abs(rows[i].run_fs - rows[i].fs) > 0.02 * rows[i].fs) {
            md << " **Note:** the runs' own summaries report a different static FS ("
               << s.cases[i].name << ": " << fmt(rows[i].run_fs) << " against " << fmt(rows[i].fs)
               << "; study.csv column run_fs_static): one of the two is wrong.";
            break;
        }
    md << "\n\n";
    bool newmark = false, slip = false;
    for (const auto& r : rows)
        newmark = newmark || std::isfinite(r.newmark), slip = slip || std::isfinite(r.slip_iou);
    if (newmark || slip) {
        md << "| case | Newmark displacement (m) | SPH max displacement (m) | slip surfaces IoU "
              "(shear strain vs "
              "displacement) | IoU with the Bishop circle |\n|---|---|---|---|---|\n";
        for (std::size_t i = 0; i < s.cases.size(); ++i)
            md << "| " << s.cases[i].name << " | " << fmt(rows[i].newmark) << " | "
               << fmt(rows[i].max_disp) << " | " << fmt(rows[i].slip_iou, 2) << " | "
               << fmt(rows[i].slip_bishop_iou, 2) << " |\n";
        md << "\n";
    }
    double total_wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    md << "Wall time of this invocation: " << fmt(total_wall, 4) << " s for " << todo.size()
       << " case(s) run, " << jobs << " at a time with " << opt.threads << " thread(s) each.\n\n";
    for (const auto& p : pictures) md << "![" << p << "](" << p << ")\n\n";

    // Stability: the paper's claim and the criterion (u_max < 1 % of H without shaking).
    const bool paper_axes =
        std::find(s.axis_names.begin(), s.axis_names.end(), "angle_deg") != s.axis_names.end() &&
        std::find(s.axis_names.begin(), s.axis_names.end(), "shaking") != s.axis_names.end();
    if (paper_axes) {
        md << "## Stability under gravity and failure under shaking\n\n";
        for (std::size_t i = 0; i < s.cases.size(); ++i) {
            const Row& r = rows[i];
            if (r.status != "ok") {
                md << "- " << s.cases[i].name << ": no result (" << r.status << ").\n";
                continue;
            }
            const bool shaken = column(i, "shaking") == "true";
            const double ratio = r.max_disp / r.height;
            md << "- " << s.cases[i].name << " (Bishop FS " << fmt(r.fs)
               << "): maximum displacement " << fmt(r.max_disp) << " m = " << fmt(100 * ratio, 3)
               << " % of H; ";
            if (!shaken)
                md << (ratio < 0.01 ? "**stable** (below 1 % of H)"
                                    : "**not stable** (1 % of H or more)")
                   << (std::isfinite(r.fs) ? (r.fs > 1 ? ", as Bishop FS > 1 predicts"
                                                       : ", as Bishop FS <= 1 predicts")
                                           : "")
                   << ".\n";
            else
                md << (ratio >= 0.01 ? "**moves** (1 % of H or more)"
                                     : "**does not fail** (below 1 % of H)")
                   << (std::isfinite(r.k_y) ? "; k_y = " + fmt(r.k_y) : std::string()) << ".\n";
        }
        md << "\n";

        // The paper's conclusions 3) and 4), on the shaken cases.
        std::vector<std::pair<double, std::size_t>> p;
        for (std::size_t i = 0; i < s.cases.size(); ++i)
            if (rows[i].status == "ok" && column(i, "shaking") == "true")
                p.emplace_back(std::strtod(column(i, "angle_deg").c_str(), nullptr), i);
        std::sort(p.begin(), p.end());
        md << "## The paper's conclusions\n\n";
        if (p.size() < 3 || thresholds.size() < 2) {
            md << "Too few finished shaken cases (" << p.size()
               << ") to judge trends over the angle.\n";
        } else {
            std::vector<double> x;
            for (const auto& [a, i] : p) x.push_back(a);
            auto series = [&](double t) {
                std::vector<double> y;
                for (const auto& [a, i] : p)
                    y.push_back(rows[i].volumes.count(t) ? rows[i].volumes.at(t) : NAN);
                return y;
            };
            const double t_lo = *thresholds.begin(), t_hi = *thresholds.rbegin();
            const auto ylo = series(t_lo), yhi = series(t_hi);
            const Fit flo = linear_fit(x, ylo), fhi = linear_fit(x, yhi);
            const auto [mn, mx] = std::minmax_element(ylo.begin(), ylo.end());
            double mean = 0;
            for (double v : ylo) mean += v / ylo.size();
            const double spread = mean > 0 ? (*mx - *mn) / mean : NAN;
            const double range_x = x.back() - x.front();
            const double rel_hi = fhi.slope * range_x /
                                  std::max(1e-30, std::abs(fhi.intercept + fhi.slope * x.front()));
            const bool a1 = flo.slope < 0;
            const bool a2 = spread < 0.25;
            const bool b1 = fhi.slope > 0;
            const bool b2 = b1 && rel_hi < 1.0;
            md << "**3)** *\"In the analysis of sliding material volume under different slope "
                  "angles, the sliding "
                  "volume of the slope will decrease with the increase of slope angles at a small "
                  "displacement "
                  "threshold, but the sliding material volume of each slope is very similar. At "
                  "the larger "
                  "displacement threshold, the sliding material volume will increase with the "
                  "increase of slope "
                  "angles, but the increase is very slow.\"*\n\n";
            md << "- At the smallest threshold (" << threshold_text(t_lo)
               << " m) the least-squares slope of volume "
               << "against angle is " << fmt(flo.slope)
               << " m³/deg: " << (a1 ? "decreasing" : "not decreasing")
               << "; the volumes spread by " << fmt(100 * spread, 2) << " % of their mean ("
               << (a2 ? "very similar: below 25 %" : "not very similar: 25 % or more") << ").\n";
            {
                double fmin = INFINITY, fmax = -INFINITY;
                for (const auto& [a, i] : p) {
                    const double f = rows[i].volumes.count(t_lo)
                                         ? rows[i].volumes.at(t_lo) / rows[i].soil_area
                                         : NAN;
                    fmin = std::min(fmin, f), fmax = std::max(fmax, f);
                }
                md << "- For scale: at " << threshold_text(t_lo) << " m the sliding volume is "
                   << fmt(100 * fmin, 2) << "-" << fmt(100 * fmax, 2)
                   << " % of all the soil of the model (base layer included; study.csv column "
                      "soil_volume_m3).\n";
            }
            md << "- At the largest threshold (" << threshold_text(t_hi) << " m) the slope is "
               << fmt(fhi.slope) << " m³/deg: " << (b1 ? "increasing" : "not increasing");
            if (b1)
                md << ", by " << fmt(100 * rel_hi, 2) << " % of the fitted " << fmt(x.front())
                   << " deg value over the " << fmt(range_x) << " deg range ("
                   << (b2 ? "slowly: below 100 %" : "not slowly: 100 % or more") << ")";
            md << ".\n";
            const int parts = a1 + a2 + b1 + b2;
            md << "- **"
               << (parts == 4   ? "Supported"
                   : parts == 0 ? "Not supported"
                                : "Partly supported")
               << "** by this run (" << parts << " of its 4 parts hold).\n\n";

            std::vector<double> ir;
            for (const auto& [a, i] : p) ir.push_back(rows[i].influence);
            bool increasing = true;
            double dmin = INFINITY, dmax = -INFINITY;
            for (std::size_t k = 1; k < ir.size(); ++k) {
                const double d = (ir[k] - ir[k - 1]) / (x[k] - x[k - 1]);
                increasing = increasing && d > 0;
                dmin = std::min(dmin, d), dmax = std::max(dmax, d);
            }
            const Fit fi = linear_fit(x, ir);
            const bool nonlinear = increasing && dmax > 1.5 * dmin;
            md << "**4)** *\"In the analysis of influence range with different slope angles, the "
                  "maximum horizontal "
                  "displacement of slope under earthquakes presents a trend of nonlinear increase "
                  "with the increase "
                  "of slope angles.\"* (Its discussion section says \"increases linearly\" "
                  "instead.)\n\n";
            md << "- Influence range at";
            for (std::size_t k = 0; k < x.size(); ++k)
                md << (k ? "," : "") << " " << fmt(x[k]) << " deg: " << fmt(ir[k]) << " m";
            md << ". It "
               << (increasing ? "increases at every step" : "does not increase at every step")
               << "; the steepest step is " << fmt(dmax / std::max(dmin, 1e-30), 3)
               << " times the shallowest (nonlinear here means above 1.5), straight-line R² = "
               << fmt(fi.r2, 3) << ".\n";
            md << "- **"
               << (increasing && nonlinear ? "Supported"
                   : increasing            ? "Partly supported (it increases, but "
                                             "about linearly)"
                                           : "Not supported")
               << "** by this run.\n\n";
        }
    }
    write_file_atomic(dir / "report.md", md.str());

    int failed = 0, unstable = 0;
    for (const auto& r : rows) {
        if (r.status == "ok") continue;
        (r.status == "unstable" ? unstable : failed)++;
    }
    if (!opt.quiet)
        std::cerr << "seisph sweep: " << s.name << ": " << s.cases.size() - failed - unstable
                  << " ok, " << unstable << " unstable, " << failed << " failed; "
                  << (dir / "study.csv").string() << ", " << (dir / "report.md").string() << "\n";
    std::cout << "results: " << (dir / "study.csv").string() << "\n";
    if (failed > 0 || spawn_failed) return kExitOther;
    return unstable > 0 ? kExitNumerical : kExitOk;
}

}  // namespace seisph
