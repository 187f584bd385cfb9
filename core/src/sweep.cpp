// seisph sweep: parametric studies (see seisph/sweep.hpp).
#include "seisph/sweep.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pwd.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <toml++/toml.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <future>
#include <iostream>
#include <map>
#include <numbers>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "seisph/convergence.hpp"
#include "seisph/csv.hpp"
#include "seisph/errors.hpp"
#include "seisph/intensity.hpp"
#include "seisph/json.hpp"
#include "seisph/limit_equilibrium.hpp"
#include "seisph/output.hpp"
#include "seisph/params.hpp"
#include "seisph/plot.hpp"
#include "seisph/registry.hpp"
#include "seisph/suite_stats.hpp"

extern char** environ;

namespace fs = std::filesystem;

namespace seisph {
namespace {

/// A study column or case key as a figure's axis label with its unit: "angle_deg" reads
/// "angle (°)", "discretisation.spacing" "discretisation.spacing (m)"; anything else as is.
std::string axis_label(const std::string& name) {
    static const std::pair<const char*, const char*> kSuffix[] = {
        {"_deg", "°"}, {"_m", "m"}, {"_s", "s"}, {"_kpa", "kPa"}, {"_m_s2", "m/s²"}};
    for (const auto& [suffix, unit] : kSuffix)
        if (name.size() > std::strlen(suffix) && name.ends_with(suffix))
            return name.substr(0, name.size() - std::strlen(suffix)) + " (" + unit + ")";
    if (name.ends_with("spacing") || name.ends_with(".dx")) return name + " (m)";
    return name;
}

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

// ---- record suites -----------------------------------------------------------------------

double number_of(const fs::path& file, const toml::node* n, const std::string& path,
                 double lo = -INFINITY, bool lo_open = false) {
    double v = NAN;
    if (n && n->as_floating_point()) v = n->as_floating_point()->get();
    if (n && n->as_integer()) v = static_cast<double>(n->as_integer()->get());
    if (!std::isfinite(v)) fail(file, n, path, "expected a number");
    if (lo_open ? !(v > lo) : !(v >= lo))
        fail(file, n, path,
             format_value(ParamValue(v)) + ": must be " + (lo_open ? "> " : ">= ") +
                 format_value(ParamValue(lo)));
    return v;
}

SuiteScale read_scale(const fs::path& file, const toml::node* n, const std::string& path) {
    SuiteScale sc;
    if (!n) return sc;
    const auto* t = n->as_table();
    if (!t)
        fail(file, n, path,
             "expected a table, e.g. { target = \"pga\", value = 2.5 } or { target = "
             "\"spectrum\", ec8 = { ag = 2.5, S = 1.2, TB = 0.15, TC = 0.5, TD = 2.0 }, "
             "periods = [0.1, 1.0] }");
    const toml::node* tn = t->get("target");
    if (!tn || !tn->is_string())
        fail(file, tn ? tn : n, path + ".target", "required: \"pga\", \"sa\" or \"spectrum\"");
    sc.target = tn->as_string()->get();
    if (sc.target == "pga") {
        check_keys(file, *t, path, {"target", "value"});
        sc.value = number_of(file, t->get("value"), path + ".value", 0, true);
    } else if (sc.target == "sa") {
        check_keys(file, *t, path, {"target", "value", "period"});
        sc.value = number_of(file, t->get("value"), path + ".value", 0, true);
        sc.period = number_of(file, t->get("period"), path + ".period", 0, true);
    } else if (sc.target == "spectrum") {
        check_keys(file, *t, path,
                   {"target", "ec8", "table", "periods", "t1", "n_periods", "suite_floor"});
        const toml::node* en = t->get("ec8");
        const auto* et = en ? en->as_table() : nullptr;
        if (const toml::node* tab = t->get("table")) {
            // A target spectrum of the user's: [[T, Sa], ...], periods increasing, Sa > 0.
            if (en) fail(file, tab, path + ".table", "give ec8 or table, not both");
            const auto* a = tab->as_array();
            if (!a || a->size() < 2)
                fail(file, tab, path + ".table",
                     "expected [[T (s), Sa (m/s^2)], ...] with at least two points");
            for (std::size_t k = 0; k < a->size(); ++k) {
                const std::string pk = path + ".table[" + std::to_string(k) + "]";
                const auto* pt = a->get(k)->as_array();
                if (!pt || pt->size() != 2)
                    fail(file, a->get(k), pk, "expected [T (s), Sa (m/s^2)]");
                const double T = number_of(file, pt->get(0), pk + "[0]", 0, true);
                const double sa = number_of(file, pt->get(1), pk + "[1]", 0, true);
                if (!sc.table.empty() && !(T > sc.table.back().first))
                    fail(file, a->get(k), pk, "periods must increase");
                sc.table.emplace_back(T, sa);
            }
        } else if (!et) {
            fail(file, en ? en : n, path + ".ec8",
                 "required: the EC8 elastic spectrum { ag (m/s^2), S, TB, TC, TD (s), eta }, or "
                 "table = [[T, Sa], ...]");
        }
        if (et) {
            check_keys(file, *et, path + ".ec8", {"ag", "S", "TB", "TC", "TD", "eta"});
            sc.ec8_ag = number_of(file, et->get("ag"), path + ".ec8.ag", 0, true);
            auto opt = [&](const char* k, double def, double lo, bool open) {
                return et->get(k) ? number_of(file, et->get(k), path + ".ec8." + k, lo, open) : def;
            };
            sc.ec8_S = opt("S", 1.0, 0, true);
            sc.ec8_TB = opt("TB", 0.15, 0, false);
            sc.ec8_TC = opt("TC", 0.4, 0, true);
            sc.ec8_TD = opt("TD", 2.0, 0, true);
            sc.ec8_eta = opt("eta", 1.0, 0.55, false);
            if (!(sc.ec8_TB <= sc.ec8_TC && sc.ec8_TC <= sc.ec8_TD))
                fail(file, en, path + ".ec8", "needs TB <= TC <= TD");
        }
        const toml::node* pn = t->get("periods");
        const toml::node* t1n = t->get("t1");
        if ((pn != nullptr) == (t1n != nullptr))
            fail(file, n, path,
                 "give either periods = [lo, hi] (s) or t1 = T1 (s; ASCE 7-16 16.2.3.1: 0.2 T1 "
                 "to 2.0 T1)");
        if (pn) {
            const auto* pa = pn->as_array();
            if (!pa || pa->size() != 2) fail(file, pn, path + ".periods", "expected [lo, hi] in s");
            sc.t_lo = number_of(file, pa->get(0), path + ".periods[0]", 0, true);
            sc.t_hi = number_of(file, pa->get(1), path + ".periods[1]", 0, true);
            if (!(sc.t_hi > sc.t_lo)) fail(file, pn, path + ".periods", "needs lo < hi");
        } else {
            sc.t1 = number_of(file, t1n, path + ".t1", 0, true);
            const auto [lo, hi] = motion::asce7_16_period_range(sc.t1);
            sc.t_lo = lo, sc.t_hi = hi;
        }
        if (!sc.table.empty() &&
            (sc.t_lo < sc.table.front().first || sc.t_hi > sc.table.back().first))
            fail(file, t->get("table"), path + ".table",
                 "covers " + std::to_string(sc.table.front().first) + "-" +
                     std::to_string(sc.table.back().first) + " s, not the fit range " +
                     std::to_string(sc.t_lo) + "-" + std::to_string(sc.t_hi) + " s");
        if (const toml::node* nn = t->get("n_periods")) {
            if (!nn->as_integer() || nn->as_integer()->get() < 2 || nn->as_integer()->get() > 200)
                fail(file, nn, path + ".n_periods", "expected an integer from 2 to 200");
            sc.n_periods = static_cast<int>(nn->as_integer()->get());
        }
        if (const toml::node* fn = t->get("suite_floor")) {
            sc.floor = number_of(file, fn, path + ".suite_floor", 0, true);
            if (sc.floor > 2)
                fail(file, fn, path + ".suite_floor", "expected above 0, at most 2 (0.9 = 90 %)");
        }
    } else {
        fail(file, tn, path + ".target",
             "\"" + sc.target + "\": expected \"pga\", \"sa\" or \"spectrum\"");
    }
    return sc;
}

std::string suite_label(std::string s) {
    for (char& c : s)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' ||
              c == '+'))
            c = '_';
    return s;
}

SuiteAxis read_suite(const fs::path& file, const toml::table& t, const std::string& path,
                     const std::string& name) {
    SuiteAxis ax;
    ax.name = name;
    const toml::node* mn = t.get("motion");
    if (!mn || !mn->is_string() || mn->as_string()->get().empty())
        fail(file, mn ? mn : &t, path + ".motion",
             "required: the [ground_motions.NAME] entry the records replace, e.g. \"kobe\"");
    ax.motion = mn->as_string()->get();
    ax.scale = read_scale(file, t.get("scale"), path + ".scale");
    if (const toml::node* fn = t.get("fragility_im")) {
        if (!fn->is_string())
            fail(file, fn, path + ".fragility_im", "expected \"pga\", \"pgv\" or \"arias\"");
        ax.fragility_im = fn->as_string()->get();
        if (ax.fragility_im != "pga" && ax.fragility_im != "pgv" && ax.fragility_im != "arias")
            fail(file, fn, path + ".fragility_im",
                 "\"" + ax.fragility_im + "\": expected \"pga\", \"pgv\" or \"arias\"");
    }
    const fs::path here = fs::absolute(file).parent_path();
    const char* scale_key_record = "scale_to_pga";
    if (const toml::node* rn = t.get("records")) {
        const auto* ra = rn->as_array();
        if (!ra || ra->empty() || !ra->is_homogeneous(toml::node_type::table))
            fail(file, rn, path + ".records",
                 "expected a non-empty array of tables { label, type, file | seed, ... }");
        for (std::size_t j = 0; j < ra->size(); ++j) {
            const auto& rt = *ra->get(j)->as_table();
            const std::string rpath = path + ".records[" + std::to_string(j) + "]";
            SuiteRecord r;
            const toml::node* ty = rt.get("type");
            if (ty && !ty->is_string()) fail(file, ty, rpath + ".type", "expected a string");
            r.type = ty ? ty->as_string()->get() : (rt.get("file") ? "record" : "");
            if (r.type != "record" && r.type != "synthetic")
                fail(file, ty ? ty : &rt, rpath + ".type",
                     "\"" + r.type +
                         "\": a suite takes type = \"record\" (a file) or \"synthetic\" "
                         "(Kanai-Tajimi), whose PGA parameter the sweep scales");
            bool optional = false;
            if (const toml::node* on = rt.get("optional")) {
                if (!on->is_boolean())
                    fail(file, on, rpath + ".optional", "expected true or false");
                optional = on->as_boolean()->get();
            }
            bool absent = false;
            for (const auto& [k, v] : rt) {
                const std::string key(k.str());
                if (key == "label" || key == "type" || key == "optional") continue;
                if (key == "quick") {
                    const auto* qt = v.as_table();
                    if (!qt)
                        fail(file, &v, rpath + ".quick", "expected a table of the plugin's keys");
                    for (const auto& [qk, qv] : *qt) {
                        try {
                            r.quick_params.emplace_back(std::string(qk.str()), toml_text(qv));
                        } catch (const InputError& e) {
                            fail(file, &qv, rpath + ".quick." + std::string(qk.str()), e.what());
                        }
                    }
                    continue;
                }
                if (ax.scale.target != "none" && key == scale_key_record)
                    fail(file, &v, rpath + "." + key,
                         "set by the sweep from axes.scale (leave it out, or leave out scale)");
                if (key == "file") {
                    if (!v.is_string()) fail(file, &v, rpath + ".file", "expected a path");
                    const fs::path f = (here / v.as_string()->get()).lexically_normal();
                    if (!fs::is_regular_file(f)) {
                        if (!optional)
                            fail(file, &v, rpath + ".file",
                                 "\"" + v.as_string()->get() + "\": no such file (" + f.string() +
                                     "; optional = true skips an absent record)");
                        absent = true;
                    }
                    r.params.emplace_back("file", toml_text(toml::value<std::string>(f.string())));
                    continue;
                }
                if (v.is_table())
                    fail(file, &v, rpath + "." + key, "expected a value, not a table");
                try {
                    r.params.emplace_back(key, toml_text(v));
                } catch (const InputError& e) {
                    fail(file, &v, rpath + "." + key, e.what());
                }
            }
            if (r.type == "record" && !rt.get("file"))
                fail(file, &rt, rpath + ".file", "required with type = \"record\"");
            const toml::node* ln = rt.get("label");
            if (ln && !ln->is_string()) fail(file, ln, rpath + ".label", "expected a string");
            if (ln) {
                r.label = ln->as_string()->get();
            } else if (r.type == "record") {
                r.label = suite_label(fs::path(rt.get("file")->as_string()->get()).stem().string());
            } else {
                r.label = "synthetic" + std::to_string(j + 1);
            }
            if (!valid_case_name(r.label))
                fail(file, ln ? ln : &rt, rpath + ".label",
                     "\"" + r.label + "\": letters, digits, '_', '-', '.' and '+' only");
            if (r.type == "synthetic" && ax.scale.target != "none" && !rt.get("target_pga"))
                r.params.emplace_back("target_pga", "1.0");  // the unscaled reference
            if (absent) {
                ax.skipped.push_back(r.label);
                continue;
            }
            ax.records.push_back(std::move(r));
        }
    }
    if (const toml::node* fn = t.get("folder")) {
        if (!fn->is_string()) fail(file, fn, path + ".folder", "expected a folder path");
        const fs::path d = (here / fn->as_string()->get()).lexically_normal();
        if (!fs::is_directory(d))
            fail(file, fn, path + ".folder",
                 "\"" + fn->as_string()->get() + "\": no such folder (" + d.string() + ")");
        std::vector<fs::path> files;
        for (const auto& e : fs::directory_iterator(d)) {
            std::string ext = e.path().extension().string();
            for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
            if (e.is_regular_file() && (ext == ".at2" || ext == ".csv")) files.push_back(e.path());
        }
        std::sort(files.begin(), files.end());
        if (files.empty())
            fail(file, fn, path + ".folder", d.string() + ": no *.AT2 or *.csv record in it");
        for (const auto& f : files) {
            SuiteRecord r;
            r.type = "record";
            r.label = suite_label(f.stem().string());
            r.params.emplace_back("file", toml_text(toml::value<std::string>(f.string())));
            ax.records.push_back(std::move(r));
        }
    }
    if (ax.records.empty())
        fail(file, &t, path,
             "no records: give records = [ {...} ] and/or folder = \"DIR\" (every optional "
             "record's file is absent)");
    std::set<std::string> seen;
    for (const auto& r : ax.records)
        if (!seen.insert(r.label).second)
            fail(file, &t, path, "record label \"" + r.label + "\" appears twice");
    return ax;
}

}  // namespace

std::string suite_record_table(const SuiteRecord& r, bool quick, double scale_pga) {
    std::vector<std::pair<std::string, std::string>> kv = {{"type", "\"" + r.type + "\""}};
    auto put = [&](const std::string& k, const std::string& v) {
        for (auto& [k2, v2] : kv)
            if (k2 == k) {
                v2 = v;
                return;
            }
        kv.emplace_back(k, v);
    };
    for (const auto& [k, v] : r.params) put(k, v);
    if (quick)
        for (const auto& [k, v] : r.quick_params) put(k, v);
    if (scale_pga > 0) {
        char buf[40];
        std::snprintf(buf, sizeof buf, "%.17g", scale_pga);
        std::string t = buf;
        if (t.find_first_of(".e") == std::string::npos) t += ".0";
        put(r.type == "record" ? "scale_to_pga" : "target_pga", t);
    }
    std::string out = "{ ";
    for (std::size_t i = 0; i < kv.size(); ++i)
        out.append(i ? ", " : "").append(kv[i].first).append(" = ").append(kv[i].second);
    return out + " }";
}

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
    check_keys(file, root, "", {"study", "axes", "quick", "convergence"});
    Study s;
    s.file = file;
    s.quick = quick;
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
        int suite_record = -1;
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
        const bool suite_axis = t.get("motion") || t.get("records") || t.get("folder");
        if (suite_axis)
            check_keys(file, t, path,
                       {"name", "motion", "records", "folder", "scale", "fragility_im"});
        else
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
        if (suite_axis) {
            if (s.suite)
                fail(file, &t, path, "a study takes one record-suite axis (another is above)");
            s.suite = read_suite(file, t, path, name);
            {  // the entry the records replace must be the base case's own
                toml::table b;
                try {
                    b = toml::parse_file(s.base.string());
                } catch (const toml::parse_error&) {
                }
                if (!b["ground_motions"][s.suite->motion].as_table())
                    fail(file, t.get("motion"), path + ".motion",
                         "\"" + s.suite->motion + "\": the base case has no [ground_motions." +
                             s.suite->motion + "] for the records to replace");
            }
            for (std::size_t j = 0; j < s.suite->records.size(); ++j) {
                Level l;
                l.column = l.label = s.suite->records[j].label;
                l.set.push_back({"ground_motions." + s.suite->motion,
                                 suite_record_table(s.suite->records[j], quick, 0)});
                l.suite_record = static_cast<int>(j);
                levels.push_back(std::move(l));
            }
            s.axis_numeric.push_back(false);
        } else if ((vals != nullptr) == (lev != nullptr))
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
        } else if (!suite_axis) {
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
    // [convergence]: one key over a refinement sequence, an internal axis innermost.
    if (const toml::node* cn = root.get("convergence")) {
        const auto* ct = cn->as_table();
        if (!ct)
            fail(file, cn, "convergence",
                 "expected a table: key = \"discretisation.spacing\", values = [0.4, 0.2, 0.1]");
        check_keys(file, *ct, "convergence", {"key", "values", "labels", "safety_factor"});
        Convergence cv;
        const toml::node* kn = ct->get("key");
        if (!kn || !kn->is_string() || kn->as_string()->get().empty())
            fail(file, kn ? kn : ct, "convergence.key",
                 "required: the config key refined, e.g. \"discretisation.spacing\"");
        cv.key = kn->as_string()->get();
        for (const auto& a : axes)
            for (const auto& l : a)
                for (const auto& o : l.set)
                    if (o.key == cv.key)
                        fail(file, kn, "convergence.key",
                             "\"" + cv.key + "\" is also set by an axis (label \"" + l.label +
                                 "\"): the levels would not differ");
        for (const auto& o : common)
            if (o.key == cv.key)
                fail(file, kn, "convergence.key",
                     "\"" + cv.key + "\" is also set in [study.set]: remove it there");
        for (const auto& o : extra)
            if (o.key == cv.key)
                fail(file, kn, "convergence.key",
                     "\"" + cv.key + "\" is also given with --set: the levels would not differ");
        const toml::node* vn = ct->get("values");
        const toml::array* va = vn ? vn->as_array() : nullptr;
        if (!va)
            fail(file, vn ? vn : ct, "convergence.values",
                 "required: an array of at least 3 positive numbers, coarse to fine (e.g. "
                 "[0.4, 0.2, 0.1])");
        for (std::size_t j = 0; j < va->size(); ++j) {
            const toml::node* v = va->get(j);
            const std::string vp = "convergence.values[" + std::to_string(j) + "]";
            if (!v->is_number()) fail(file, v, vp, "expected a number (the key's value, > 0)");
            const double x = v->is_integer() ? static_cast<double>(v->as_integer()->get())
                                             : v->as_floating_point()->get();
            if (!(x > 0) || !std::isfinite(x))
                fail(file, v, vp, toml_text(*v) + ": must be a positive, finite number");
            if (!cv.values.empty() && !(x < cv.values.back()))
                fail(file, v, vp,
                     toml_text(*v) +
                         ": the values run from coarse to fine, each smaller than the "
                         "one before (" +
                         format_value(ParamValue(cv.values.back())) + ")");
            cv.values.push_back(x);
        }
        if (cv.values.size() < 3)
            fail(
                file, vn, "convergence.values",
                std::to_string(cv.values.size()) +
                    " value(s): the observed order needs at least 3 levels (e.g. [0.4, 0.2, 0.1])");
        const toml::node* ln = ct->get("labels");
        const toml::array* la = ln ? ln->as_array() : nullptr;
        if (ln && (!la || la->size() != va->size() || !la->is_homogeneous(toml::node_type::string)))
            fail(file, ln, "convergence.labels",
                 "expected " + std::to_string(va->size()) + " strings, one per value");
        const bool spacing =
            cv.key.size() >= 7 && cv.key.compare(cv.key.size() - 7, 7, "spacing") == 0;
        std::set<std::string> seen;
        for (std::size_t j = 0; j < cv.values.size(); ++j) {
            cv.labels.push_back(la ? la->get(j)->as_string()->get()
                                   : (spacing ? "dx" : "h") + column_text(*va->get(j)));
            if (!valid_case_name(cv.labels.back()))
                fail(file, ln ? ln : vn, "convergence.labels",
                     "\"" + cv.labels.back() + "\": letters, digits, '_', '-', '.' and '+' only");
            if (!seen.insert(cv.labels.back()).second)
                fail(file, ln ? ln : vn, "convergence.labels",
                     "\"" + cv.labels.back() + "\" appears twice");
        }
        if (const toml::node* fn = ct->get("safety_factor")) {
            if (!fn->is_number())
                fail(file, fn, "convergence.safety_factor",
                     "expected a number >= 1 (Roache: 1.25)");
            cv.safety_factor = fn->is_integer() ? static_cast<double>(fn->as_integer()->get())
                                                : fn->as_floating_point()->get();
            if (!(cv.safety_factor >= 1) || !std::isfinite(cv.safety_factor))
                fail(file, fn, "convergence.safety_factor",
                     format_value(ParamValue(cv.safety_factor)) +
                         ": must be >= 1 (Roache's GCI: 1.25 for three or more levels, 3 for two)");
        }
        s.convergence = std::move(cv);
    }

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
            c.labels.push_back(l.label);
            if (l.suite_record >= 0)
                c.suite_record = l.suite_record, c.suite_override = c.overrides.size();
            c.overrides.insert(c.overrides.end(), l.set.begin(), l.set.end());
        }
        c.overrides.insert(c.overrides.end(), quick_set.begin(), quick_set.end());
        c.base_name = c.name;
        if (s.convergence) {
            const Convergence& cv = *s.convergence;
            for (std::size_t j = 0; j < cv.values.size(); ++j) {
                StudyCase cl = c;
                cl.level = static_cast<int>(j);
                cl.name = c.name + "_" + cv.labels[j];
                cl.overrides.front().value = "\"" + s.name + "_" + cl.name + "\"";
                toml::value<double> v(cv.values[j]);
                cl.overrides.push_back({cv.key, toml_text(v)});
                cl.overrides.insert(cl.overrides.end(), extra.begin(), extra.end());
                s.cases.push_back(std::move(cl));
            }
        } else {
            c.overrides.insert(c.overrides.end(), extra.begin(), extra.end());
            s.cases.push_back(std::move(c));
        }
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

/// The slope section of a case whose first body of shape = "slope" has a drucker_prager (or
/// any c-phi) material, from the parsed case (angles in radians there).
std::optional<SlopeKey> slope_of(const Case& cs) {
    for (const BodyCase& b : cs.bodies) {
        if (!b.slope) continue;
        const int mi = cs.material_index(b.material);
        if (mi < 0) return std::nullopt;
        const MaterialCase& m = cs.materials[mi];
        const ParamValues* strength = nullptr;
        if (auto it = m.params.find("drucker_prager"); it != m.params.end()) strength = &it->second;
        for (const auto& [model, pv] : m.params)
            if (!strength && pv.has("friction_angle") && pv.has("cohesion")) strength = &pv;
        if (!strength || !strength->has("friction_angle") || !strength->has("cohesion"))
            return std::nullopt;
        SlopeKey k{};
        k.H = b.slope->height;
        k.beta = b.slope->angle;
        k.crest = b.slope->crest_length;
        k.toe = b.slope->toe_length;
        k.base = b.slope->base_thickness;
        k.c = strength->real("cohesion");
        k.phi = strength->real("friction_angle");
        double g = 0;
        for (int d = 0; d < kDim; ++d) g += cs.gravity[d] * cs.gravity[d];
        k.gamma = m.density * std::sqrt(g);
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

std::string overrides_text(const std::vector<Override>& ovs) {
    std::string s;
    for (const auto& o : ovs) s.append(o.key).append("=").append(o.value).append("\n");
    return s;
}

std::string overrides_text(const StudyCase& c) {
    return overrides_text(c.overrides);
}

struct Running {
    pid_t pid;
    std::size_t index;
    std::chrono::steady_clock::time_point start;
};

// How a case's `seisph run` is started: the executable, the base case, the threads and the
// plugin directories (the same for every case of a study).
struct CaseLaunch {
    std::string exe;
    std::string base;
    int threads = 1;
    std::vector<std::string> plugin_paths;
    /// The case in its own process group (the local sweep: a Ctrl-C at the terminal reaches
    /// the sweep only, which forwards it). A Slurm task leaves it in the task's group, so
    /// that whatever proctrack plugin the cluster uses signals it with the task.
    bool own_group = true;
    /// MPI (issue 21 s. 2, second bullet; seisph has no MPI yet): a case that asks for ranks
    /// would be started through a launcher here, e.g. {"srun", "--ntasks=R",
    /// "--cpus-per-task=T"} inside its Slurm task; empty: `seisph run` is started directly.
    std::vector<std::string> launcher;
};

// A case runs as `seisph run BASE --out DIR --set ...`, or, when it was interrupted with a
// checkpoint, as `seisph run --resume DIR` (its resolved.toml holds the overrides). Each case is
// its own process group: a Ctrl-C at the terminal reaches the sweep only, which forwards it once
// (the case's handler is one-shot: a second SIGINT would end it without its checkpoint).
pid_t spawn_case(const CaseLaunch& L, const std::string& name, const std::vector<Override>& ovs,
                 const fs::path& dir, bool resume) {
    std::vector<std::string> args = L.launcher;
    args.insert(args.end(), {L.launcher.empty() ? std::string("seisph") : L.exe, "run"});
    if (resume)
        args.insert(args.end(), {"--resume", dir.string()});
    else
        args.insert(args.end(), {L.base, "--out", dir.string()});
    args.insert(args.end(), {"--threads", std::to_string(L.threads), "--quiet"});
    if (!resume) args.push_back("--force");
    for (const auto& p : L.plugin_paths) args.insert(args.end(), {"--plugin-path", p});
    if (!resume)
        for (const auto& o : ovs) args.insert(args.end(), {"--set", o.key + "=" + o.value});
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    const std::string log = (dir.parent_path() / (name + ".log")).string();
    posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(),
                                     O_WRONLY | O_CREAT | (resume ? O_APPEND : O_TRUNC), 0644);
    posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
    posix_spawn_file_actions_addclose(&fa, STDIN_FILENO);
    pid_t pid = -1;
    const std::string exe = L.launcher.empty() ? L.exe : L.launcher.front();
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    posix_spawnattr_setflags(&attr, (L.own_group ? POSIX_SPAWN_SETPGROUP : 0) |
                                        POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
    posix_spawnattr_setpgroup(&attr, 0);
    sigset_t none, stop;
    sigemptyset(&none);
    posix_spawnattr_setsigmask(&attr, &none);
    sigemptyset(&stop);
    sigaddset(&stop, SIGINT);
    sigaddset(&stop, SIGTERM);
    posix_spawnattr_setsigdefault(&attr, &stop);
    const int rc = L.launcher.empty()
                       ? posix_spawn(&pid, exe.c_str(), &fa, &attr, argv.data(), environ)
                       : posix_spawnp(&pid, exe.c_str(), &fa, &attr, argv.data(), environ);
    posix_spawnattr_destroy(&attr);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) return -1;
    return pid;
}

// ---- the Slurm scheduler (issue 21 s. 2) ----------------------------------------------------

/// An executable found on PATH (or the name itself when it holds a '/'), nullopt when none.
std::optional<fs::path> find_on_path(const std::string& name) {
    auto usable = [](const fs::path& f) {
        std::error_code ec;
        return fs::is_regular_file(f, ec) && access(f.c_str(), X_OK) == 0;
    };
    if (name.find('/') != std::string::npos)
        return usable(name) ? std::optional<fs::path>(name) : std::nullopt;
    const char* path = std::getenv("PATH");
    if (!path) return std::nullopt;
    std::stringstream ss(path);
    std::string d;
    while (std::getline(ss, d, ':')) {
        const fs::path f = fs::path(d.empty() ? "." : d) / name;
        if (usable(f)) return f;
    }
    return std::nullopt;
}

struct CommandResult {
    int rc = -1;  ///< exit status, 128 + signal, -1: could not be started
    std::string out, err;
};

/// Run a command (found on PATH), stdin from /dev/null, its stdout and stderr captured.
CommandResult run_command(const std::vector<std::string>& args) {
    CommandResult r;
    int po[2], pe[2];
    if (pipe2(po, O_CLOEXEC) != 0) return r;
    if (pipe2(pe, O_CLOEXEC) != 0) {
        close(po[0]), close(po[1]);
        return r;
    }
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_adddup2(&fa, po[1], STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&fa, pe[1], STDERR_FILENO);
    std::vector<std::string> a = args;
    std::vector<char*> argv;
    for (auto& s : a) argv.push_back(s.data());
    argv.push_back(nullptr);
    pid_t pid = -1;
    const int rc = posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    close(po[1]), close(pe[1]);
    if (rc != 0) {
        close(po[0]), close(pe[0]);
        r.err = std::string("cannot start ") + args[0] + ": " + std::strerror(rc);
        return r;
    }
    std::array<pollfd, 2> fds{{{po[0], POLLIN, 0}, {pe[0], POLLIN, 0}}};
    std::array<std::string*, 2> sink{&r.out, &r.err};
    int open_n = 2;
    char buf[4096];
    while (open_n > 0) {
        if (poll(fds.data(), fds.size(), -1) < 0) {
            if (errno == EINTR) continue;
            break;
        }
        for (std::size_t k = 0; k < fds.size(); ++k) {
            if (fds[k].fd < 0 || !(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
            const ssize_t n = read(fds[k].fd, buf, sizeof buf);
            if (n > 0) {
                sink[k]->append(buf, static_cast<std::size_t>(n));
            } else if (n == 0 || errno != EINTR) {
                close(fds[k].fd);
                fds[k].fd = -1;
                --open_n;
            }
        }
    }
    for (auto& f : fds)
        if (f.fd >= 0) close(f.fd);
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return r;
}

std::string trim(std::string s) {
    const auto b = s.find_first_not_of(" \t\r\n");
    if (b == std::string::npos) return {};
    return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

std::string shell_quote(const std::string& s) {
    std::string q = "'";
    for (const char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
    return q + "'";
}

/// The exit code a case's run ended with (DIR/cases/<case>/sweep_exit.txt, written by the
/// sweep or the Slurm task that ran it), -1 when there is none.
int read_exit_code(const fs::path& cdir) {
    const std::string t = trim(read_text(cdir / "sweep_exit.txt"));
    if (t.empty() || t.find_first_not_of("0123456789") != std::string::npos || t.size() > 4)
        return -1;
    return std::stoi(t);
}

/// Whether a run holds DIR/.seisph.lock now (the files' view of "running").
bool run_dir_locked(const fs::path& cdir) {
    const int fd = open((cdir / ".seisph.lock").c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return false;
    const bool held = flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
    if (!held) flock(fd, LOCK_UN);
    close(fd);
    return held;
}

/// squeue's view of this user's jobs: "JOBID_TASK" -> pending / running / another state
/// (lower case). nullopt, with the reason in why, when squeue is missing or fails.
std::optional<std::map<std::string, std::string>> queue_states(std::string& why) {
    if (!find_on_path("squeue")) {
        why = "squeue is not on PATH";
        return std::nullopt;
    }
    const passwd* pw = getpwuid(geteuid());
    const std::string user = pw && pw->pw_name ? pw->pw_name : std::to_string(geteuid());
    const CommandResult q = run_command({"squeue", "-h", "-r", "-u", user, "-o", "%i|%T"});
    if (q.rc != 0) {
        why = "squeue failed (exit " + std::to_string(q.rc) + "): " + trim(q.err);
        return std::nullopt;
    }
    std::map<std::string, std::string> m;
    std::stringstream ss(q.out);
    std::string line;
    while (std::getline(ss, line)) {
        const auto bar = line.find('|');
        if (bar == std::string::npos) continue;
        std::string st = trim(line.substr(bar + 1));
        std::transform(st.begin(), st.end(), st.begin(),
                       [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
        if (st == "requeued" || st == "requeue_hold" || st == "requeue_fed") st = "pending";
        if (st == "completing" || st == "configuring" || st == "signaling" || st == "stage_out" ||
            st == "resizing")
            st = "running";
        if (st == "completed" || st == "failed" || st == "cancelled" || st == "timeout" ||
            st == "node_fail" || st == "preempted" || st == "boot_fail" || st == "deadline" ||
            st == "out_of_memory")
            continue;  // ended: what it left is on disk
        m[trim(line.substr(0, bar))] = st;
    }
    return m;
}

bool valid_slurm_time(const std::string& t) {
    static const std::regex re(
        R"(^(\d+|\d+:\d+|\d+:\d+:\d+|\d+-\d+|\d+-\d+:\d+|\d+-\d+:\d+:\d+|UNLIMITED|INFINITE|unlimited|infinite)$)");
    return std::regex_match(t, re);
}

/// The seisph executable itself (the tasks run it on the cluster's nodes).
std::string self_exe(const fs::path& exe) {
    std::error_code ec;
    const fs::path p = exe == "/proc/self/exe" ? fs::read_symlink(exe, ec) : fs::absolute(exe, ec);
    return ec ? exe.string() : p.string();
}

/// Slurm's MaxArraySize: a job array holds at most that many tasks (indices 0 .. MaxArraySize -
/// 1). From `scontrol show config`; Slurm's default, 1001, when scontrol is missing or does not
/// say (then `why` says so).
std::size_t slurm_max_array_size(std::string& why) {
    constexpr std::size_t kSlurmDefault = 1001;
    if (!find_on_path("scontrol")) {
        why = "scontrol is not on PATH";
        return kSlurmDefault;
    }
    const CommandResult r = run_command({"scontrol", "show", "config"});
    if (r.rc != 0) {
        why = "scontrol show config failed (exit " + std::to_string(r.rc) + ")";
        return kSlurmDefault;
    }
    std::istringstream in(r.out);
    for (std::string line; std::getline(in, line);) {
        const auto eq = line.find('=');
        if (eq == std::string::npos || trim(line.substr(0, eq)) != "MaxArraySize") continue;
        const std::string v = trim(line.substr(eq + 1));
        std::size_t n = 0;
        const auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), n);
        if (ec == std::errc() && ptr == v.data() + v.size() && n >= 1) return n;
        why = "scontrol show config: MaxArraySize = '" + v + "' is not a count";
        return kSlurmDefault;
    }
    why = "scontrol show config does not give MaxArraySize";
    return kSlurmDefault;
}

/// Write DIR/slurm/array-<n>.toml (the cases of the array, index order) and array-<n>.sbatch
/// (the batch script), submit it with `sbatch --parsable --array=0-<k-1>`, and record the job
/// array task of each case in cases/<case>/slurm_job.txt. Returns the job id; throws
/// std::runtime_error when sbatch fails.
std::string submit_slurm_array(const SweepOptions& opt, const Study& s, const fs::path& dir,
                               const std::vector<std::size_t>& sub, const CaseLaunch& L,
                               const std::string& after_job = "") {
    const fs::path adir = fs::absolute(dir);
    const fs::path sdir = adir / "slurm";
    fs::create_directories(sdir);
    int seq = 1;
    while (fs::exists(sdir / ("array-" + std::to_string(seq) + ".sbatch"))) ++seq;
    const std::string stem = "array-" + std::to_string(seq);

    toml::table t;
    t.insert("study", s.name);
    t.insert("exe", L.exe);
    t.insert("base", L.base);
    t.insert("threads", L.threads);
    toml::array pp;
    for (const auto& p : L.plugin_paths) pp.push_back(fs::absolute(p).string());
    t.insert("plugin_paths", pp);
    toml::array cs;
    for (const std::size_t i : sub) {
        toml::table c;
        c.insert("name", s.cases[i].name);
        c.insert("dir", (adir / "cases" / s.cases[i].name).string());
        toml::array ov;
        for (const auto& o : s.cases[i].overrides) ov.push_back(toml::array{o.key, o.value});
        c.insert("overrides", ov);
        cs.push_back(c);
    }
    t.insert("cases", cs);
    std::ostringstream tasks;
    tasks << "# seisph sweep --scheduler slurm: the cases of Slurm job array " << stem
          << ", in array-index order;\n# each task runs `seisph sweep-task " << stem
          << ".toml $SLURM_ARRAY_TASK_ID`.\n"
          << t << "\n";
    const fs::path tasks_file = sdir / (stem + ".toml");
    write_file_atomic(tasks_file, tasks.str());

    std::vector<std::string> args = {
        "sbatch",
        "--parsable",
        "--job-name=seisph-" + s.name,
        "--array=0-" + std::to_string(sub.size() - 1) +
            (opt.jobs > 0 ? "%" + std::to_string(opt.jobs) : std::string()),
        "--ntasks=1",
        "--cpus-per-task=" + std::to_string(L.threads),
        "--output=" + (sdir / (stem + "_%a.out")).string(),
        "--chdir=" + fs::current_path().string()};
    if (opt.partition) args.push_back("--partition=" + *opt.partition);
    if (opt.time_limit) args.push_back("--time=" + *opt.time_limit);
    if (opt.account) args.push_back("--account=" + *opt.account);
    // a study split over several arrays with a --jobs limit: each array starts after the one
    // before it has ended, so that the limit holds for the study, not per array
    if (!after_job.empty()) args.push_back("--dependency=afterany:" + after_job);
    const fs::path script = sdir / (stem + ".sbatch");
    std::ostringstream sh;
    sh << "#!/bin/sh\n"
       << "# Written by `seisph sweep " << opt.study_file.string() << " --scheduler slurm` (study "
       << s.name << "): one task per unfinished case,\n"
       << "# submitted as\n#   ";
    for (const auto& a : args)
        sh << (a.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                   "0123456789-_=/.,:%+") == std::string::npos
                   ? a
                   : shell_quote(a))
           << " ";
    sh << shell_quote(script.string()) << "\n"
       << "# Task i runs case i of " << stem << ".toml exactly as the local scheduler runs it:\n"
       << "#   seisph run BASE --out DIR/cases/<case> --threads " << L.threads
       << " --quiet --force --set KEY=VALUE ...\n"
       << "# (or `seisph run --resume` for a case interrupted with a checkpoint), its log in\n"
       << "# DIR/cases/<case>.log, this task's own lines in " << stem << "_<i>.out. Slurm\n"
       << "# signals every process of a task (scancel, --time): the case writes its checkpoint\n"
       << "# and the next `seisph sweep` resumes it.\n"
       << "# MPI (not in seisph yet): a study asking for ranks would add --ntasks=R above and\n"
       << "# the task would start its case through srun (CaseLaunch::launcher, sweep.cpp).\n"
       << "# Cases:\n";
    for (std::size_t k = 0; k < sub.size(); ++k)
        sh << "#   " << k << " " << s.cases[sub[k]].name << "\n";
    sh << "exec " << shell_quote(L.exe) << " sweep-task " << shell_quote(tasks_file.string())
       << " \"${SLURM_ARRAY_TASK_ID:?not a Slurm array task}\"\n";
    write_file_atomic(script, sh.str());
    fs::permissions(script, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                    fs::perm_options::add);
    args.push_back(script.string());

    const CommandResult r = run_command(args);
    if (r.rc != 0)
        throw std::runtime_error("sbatch " + script.string() + " failed (exit " +
                                 std::to_string(r.rc) + "): " + trim(r.err + " " + r.out));
    std::string id = trim(r.out);
    if (const auto nl = id.rfind('\n'); nl != std::string::npos) id = id.substr(nl + 1);
    id = id.substr(0, id.find(';'));  // "JOBID;CLUSTER"
    if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
        throw std::runtime_error("sbatch " + script.string() +
                                 ": no job id in its output: " + trim(r.out + " " + r.err));
    for (std::size_t k = 0; k < sub.size(); ++k) {
        const fs::path cdir = adir / "cases" / s.cases[sub[k]].name;
        fs::create_directories(cdir);
        write_file_atomic(cdir / "slurm_job.txt", id + "_" + std::to_string(k) + "\n");
    }
    std::ofstream log(sdir / "jobs.txt", std::ios::app);
    log << id << " " << stem << " " << sub.size() << " task(s):";
    for (const std::size_t i : sub) log << " " << s.cases[i].name;
    log << "\n";
    return id;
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
    // the input's intensity measures, the sliding mass and the Newmark family (issue 17)
    double in_pga = NAN, in_pgv = NAN, in_arias = NAN, final_disp = NAN, decoupled = NAN;
    double jibson = NAN, saygili_rathje = NAN, bray_travasarou = NAN;
    double in_d5_95 = NAN, in_tm = NAN, share_after = NAN;
    bool resumed = false;
    bool started = false;  ///< run (or resumed from its checkpoint) by this sweep
    /// --collect / Slurm: a result on disk from an earlier run with these overrides (a Slurm
    /// task's, or a failed local one), listed with its status
    bool from_disk = false;
    std::string queued;  ///< Slurm: pending / running (squeue), "submitted" (state unknown)
    /// [convergence]: the headline metrics' estimates (metric column name -> estimate)
    std::map<std::string, ConvergenceEstimate> conv;
};

// SIGINT/SIGTERM during the runs: the sweep forwards it to its cases, waits for their
// checkpoints, writes the study's tables and exits 128 + signal (issue 20 item 5).
std::atomic<int> g_sweep_signal{0};
extern "C" void on_sweep_signal(int sig) {
    g_sweep_signal.store(sig);
}

/// study.csv and a study's other tables: numbers at 6 significant digits, an empty field for
/// a value that is not available.
constexpr int kStudyDigits = 6;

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

// ---- grid convergence ([convergence]) -----------------------------------------------------

std::string fmt_int(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f", v);
    return buf;
}

/// The headline metrics of a convergence study, in study.csv order: (column, value of a row).
std::vector<std::pair<std::string, std::function<double(const Row&)>>> convergence_metrics(
    const std::set<double>& thresholds) {
    std::vector<std::pair<std::string, std::function<double(const Row&)>>> m = {
        {"max_displacement_m", [](const Row& r) { return r.max_disp; }},
        {"influence_range_m", [](const Row& r) { return r.influence; }},
        {"toe_runout_m", [](const Row& r) { return r.toe_runout; }},
        {"final_displacement_m", [](const Row& r) { return r.final_disp; }},
    };
    for (double t : thresholds)
        m.push_back({"sliding_volume_m3_" + threshold_text(t), [t](const Row& r) {
                         auto it = r.volumes.find(t);
                         return it == r.volumes.end() ? NAN : it->second;
                     }});
    return m;
}

/// Why a metric of one case does not converge (or "" where it does): the status in words and
/// what the metric is (a threshold count, a maximum over particles, a front position).
std::string convergence_reason(const std::string& metric, const ConvergenceEstimate& e,
                               const std::vector<const Row*>& levels,
                               const std::vector<double>& h) {
    if (e.converged()) return "";
    std::string why;
    if (e.status == "incomplete")
        return "a level has no value (its run failed or did not report it)";
    if (e.status == "constant") return "";  // no change: in the table, nothing to explain
    if (e.status == "oscillatory" && e.mid == e.coarse)
        why = "no change between the two coarser levels, then " + fmt(e.fine - e.mid);
    else if (e.status == "oscillatory")
        why = "the changes alternate in sign (" + fmt(e.mid - e.coarse) + " then " +
              fmt(e.fine - e.mid) + ")";
    else if (e.status == "diverging")
        why = "the changes grow as dx falls (" + fmt(e.mid - e.coarse) + " then " +
              fmt(e.fine - e.mid) + ")";
    else if (e.status == "order_below_min")
        why =
            "the observed order " + fmt(e.order, 3) + " is below 0.5 (not in the asymptotic range)";
    else if (!std::isfinite(e.order))
        why = "no change between the two finer levels after a change of " + fmt(e.mid - e.coarse) +
              " (p -> infinity: a coincidence, not a rate)";
    else
        why = "the observed order " + fmt(e.order, 2) +
              " is above 4 (the fine change is much smaller than the coarse one: a coincidence, "
              "not a rate)";
    const std::string vol = "sliding_volume_m3_";
    if (metric.compare(0, vol.size(), vol) == 0) {
        const double t = std::strtod(metric.c_str() + vol.size(), nullptr);
        double umin = INFINITY, umax = -INFINITY;
        for (const Row* r : levels)
            if (r && std::isfinite(r->max_disp))
                umin = std::min(umin, r->max_disp), umax = std::max(umax, r->max_disp);
        std::string count;
        for (std::size_t j = 0; j < levels.size(); ++j) {
            const Row* r = levels[j];
            if (!r) continue;
            const auto it = r->volumes.find(t);
            if (it == r->volumes.end()) continue;
            count.append(count.empty() ? "" : ", ")
                .append(fmt(it->second / (h[j] * h[j]), 4))
                .append(" at dx = ")
                .append(fmt(h[j]));
        }
        why +=
            "; a threshold metric: it counts the particles that moved more than " + fmt(t) + " m";
        if (std::isfinite(umin) && umin < 3 * t)
            why += ", and the largest displacement (" + fmt(umin) + "-" + fmt(umax) +
                   " m over the levels) is within 3 times the threshold, so a small change of the "
                   "displacement field moves many particles across it";
        if (!count.empty()) why += " (particle areas counted: " + count + ")";
    } else if (metric == "max_displacement_m" || metric == "influence_range_m") {
        why +=
            "; a maximum over particles: set by a single particle (the one that moves "
            "furthest), which follows that particle's path rather than a converging field";
        const double H = levels.empty() || !levels.back() ? NAN : levels.back()->height;
        if (std::isfinite(H) && std::abs(e.fine) < 0.01 * H)
            why += "; and it is below 1 % of the slope height (" + fmt(H) +
                   " m): the slope does not move, the absolute change (" + fmt(e.error) +
                   " m) is what matters";
    } else if (metric == "toe_runout_m") {
        why +=
            "; the position of the front particle at the toe: quantised by the spacing (the "
            "changes are " +
            fmt(std::abs(e.mid - e.coarse) / h[h.size() - 2], 2) + " and " +
            fmt(std::abs(e.fine - e.mid) / h.back(), 2) + " times the finer dx)";
    } else if (metric == "final_displacement_m") {
        why +=
            "; the sliding mass is itself chosen by a displacement threshold, so its "
            "particles change with the field";
    }
    return why;
}

/// A caution for a "converged" threshold metric whose threshold is within a factor 2 of the
/// largest displacement at some level: its small GCI may be a coincidence of the few particles
/// near the threshold ("" otherwise).
std::string convergence_caution(const std::string& metric, const ConvergenceEstimate& e,
                                const std::vector<const Row*>& levels) {
    const std::string vol = "sliding_volume_m3_";
    if (!e.converged() || metric.compare(0, vol.size(), vol) != 0) return "";
    const double t = std::strtod(metric.c_str() + vol.size(), nullptr);
    double umin = INFINITY, umax = -INFINITY;
    for (const Row* r : levels)
        if (r && std::isfinite(r->max_disp))
            umin = std::min(umin, r->max_disp), umax = std::max(umax, r->max_disp);
    if (!(umin < 2 * t)) return "";
    return "converged by the rule (p = " + fmt(e.order, 3) + "), but the largest displacement (" +
           fmt(umin) + "-" + fmt(umax) + " m over the levels) is within twice the " + fmt(t) +
           " m threshold: the volume counts the few particles that just pass it, so the small "
           "error may be a coincidence";
}

// ---- a record suite before the runs ------------------------------------------------------

struct RecordEval {
    bool evaluated = false;  ///< false: no case shakes with it (its factor stays 1)
    std::string grid;
    double dt = NAN, pga0 = NAN;  ///< unscaled: pga0 of the whole corrected series
    double pga_window = NAN;      ///< unscaled, over the shaking stage(s) (the run's input)
    std::vector<double> ax;
    motion::IntensityMeasures im;  ///< unscaled
    double factor = 1, misfit = NAN;
    std::vector<double> sa_fit, sa_plot;  ///< unscaled, at SuiteEval's periods
};

struct SuiteEval {
    std::vector<RecordEval> records;
    std::vector<double> fit_periods, fit_target, plot_periods, plot_target;
    motion::SuiteScaling scaling;
    bool spectrum = false;
};

std::vector<double> log_periods(double lo, double hi, int n) {
    std::vector<double> t;
    for (int i = 0; i < n; ++i)
        t.push_back(lo * std::pow(hi / lo, n > 1 ? double(i) / double(n - 1) : 0.0));
    return t;
}

/// Build each record through its plugin in the first case that shakes with it, sample it
/// over the case's shaking stages as the run samples its input_motion (the stages start one
/// after the other from t = 0), and scale it; then write the scaled PGA into every case's
/// record table.
SuiteEval evaluate_suite(Study& s, Registry& registry, const fs::path& study_file) {
    SuiteEval ev;
    const SuiteAxis& ax = *s.suite;
    const SuiteScale& sc = ax.scale;
    ev.records.resize(ax.records.size());
    ev.plot_periods = log_periods(0.02, 5.0, 41);
    ev.spectrum = sc.target == "spectrum";
    motion::Ec8Spectrum ec8{sc.ec8_ag, sc.ec8_S, sc.ec8_TB, sc.ec8_TC, sc.ec8_TD, sc.ec8_eta};
    // The target at T: EC8, or the user's table, log-log between its points (NaN outside it).
    auto target = [&](double T) -> double {
        if (sc.table.empty()) return ec8.at(T);
        if (T < sc.table.front().first || T > sc.table.back().first) return NAN;
        std::size_t k = 1;
        while (k + 1 < sc.table.size() && sc.table[k].first < T) ++k;
        const auto [t0, s0] = sc.table[k - 1];
        const auto [t1, s1] = sc.table[k];
        const double w = std::log(T / t0) / std::log(t1 / t0);
        return std::exp((1 - w) * std::log(s0) + w * std::log(s1));
    };
    if (ev.spectrum) {
        ev.fit_periods = log_periods(sc.t_lo, sc.t_hi, sc.n_periods);
        for (double T : ev.fit_periods) ev.fit_target.push_back(target(T));
        for (double T : ev.plot_periods) ev.plot_target.push_back(target(T));
    }
    const std::string text = read_text(s.base);
    for (std::size_t j = 0; j < ax.records.size(); ++j) {
        RecordEval& r = ev.records[j];
        for (const auto& c : s.cases) {
            if (c.suite_record != static_cast<int>(j)) continue;
            Case cs;
            try {
                cs = parse_case(text, s.base.string(), c.overrides, registry);
            } catch (const DimensionError&) {
                throw;  // the study runs in its base case's dimension
            } catch (const InputError& e) {
                throw InputError(study_file.string() + ": case " + c.name + " (" + s.base.string() +
                                 " with the study's overrides): " + e.what());
            }
            const auto g =
                std::find_if(cs.ground_motions.begin(), cs.ground_motions.end(),
                             [&](const GroundMotionCase& m) { return m.name == ax.motion; });
            if (g == cs.ground_motions.end())
                throw InputError(study_file.string() + ": axes " + ax.name + ": motion = \"" +
                                 ax.motion + "\": the base case has no [ground_motions." +
                                 ax.motion + "]");
            std::shared_ptr<GroundMotion> gm;
            try {
                gm = registry.make_ground_motion(g->type, g->params);
            } catch (const InputError& e) {
                throw InputError(study_file.string() + ": record " + ax.records[j].label + ": " +
                                 e.what());
            }
            std::vector<motion::AppliedMotion> applied;
            double t = 0;
            for (const auto& st : cs.stages) {
                // With other motions on the stage too (a vertical component), the record is
                // scaled on its own.
                if (std::find(st.ground_motions.begin(), st.ground_motions.end(), ax.motion) !=
                    st.ground_motions.end())
                    applied.push_back({gm.get(), t, t + st.duration});
                t += st.duration;
            }
            const motion::InputMotion in = motion::sample_input(applied);
            if (in.empty()) continue;  // this case does not shake: try the next
            r.evaluated = true;
            r.grid = in.grid;
            r.dt = in.dt;
            r.ax = in.ax;
            // The plugin's scale parameter sets the peak of its whole corrected series, which
            // may lie outside the stage: sample the series on its own grid over its length.
            r.pga0 = motion::peak_abs(in.ax);
            const SampleGrid grid = gm->sample_grid();
            double samples = 0;
            if (g->type == "record")
                samples = static_cast<double>(
                    motion::read_record(g->params.string("file"),
                                        motion::parse_format(g->params.string("format")),
                                        motion::parse_units(g->params.string("units")))
                        .x.size());
            else if (g->type == "synthetic")
                samples = std::floor(g->params.real("duration") / g->params.real("dt")) + 1;
            if (grid.dt > 0)
                for (double k = 0; k < samples; k += 1) {
                    const BaseMotion b = gm->at(grid.origin + k * grid.dt);
                    r.pga0 = std::max({r.pga0, std::abs(b.acc[0]), std::abs(b.acc[kDim - 1])});
                }
            r.pga_window = motion::peak_abs(in.ax);
            r.im = motion::intensity_measures(in.ax, in.dt);
            r.sa_plot = motion::response_spectrum(in.ax, in.dt, ev.plot_periods);
            if (ev.spectrum) r.sa_fit = motion::response_spectrum(in.ax, in.dt, ev.fit_periods);
            break;
        }
        if (r.evaluated && !(r.pga_window > 0))
            throw InputError(study_file.string() + ": record " + ax.records[j].label +
                             ": its input is zero over the shaking stage(s); it cannot be scaled");
    }
    std::vector<std::vector<double>> sa;
    std::vector<std::size_t> which;
    for (std::size_t j = 0; j < ev.records.size(); ++j) {
        RecordEval& r = ev.records[j];
        if (!r.evaluated) continue;
        if (sc.target == "pga") {
            r.factor = sc.value / r.pga_window;
        } else if (sc.target == "sa") {
            r.factor = sc.value / motion::spectral_acceleration(r.ax, r.dt, sc.period);
        } else if (ev.spectrum) {
            sa.push_back(r.sa_fit);
            which.push_back(j);
        }
    }
    if (ev.spectrum && !sa.empty()) {
        ev.scaling = motion::scale_suite_to_spectrum(sa, ev.fit_target, sc.floor);
        for (std::size_t k = 0; k < which.size(); ++k) {
            ev.records[which[k]].factor = ev.scaling.factor(k);
            ev.records[which[k]].misfit = ev.scaling.records[k].rms_log_misfit;
        }
    }
    if (sc.target != "none")
        for (auto& c : s.cases) {
            if (c.suite_record < 0) continue;
            const RecordEval& r = ev.records[c.suite_record];
            if (!r.evaluated) continue;
            c.overrides[c.suite_override].value =
                suite_record_table(ax.records[c.suite_record], s.quick, r.factor * r.pga0);
        }
    return ev;
}

/// The suite's own outputs: suite_records.csv, suite_spectra.csv/.png, suite.csv and the
/// fragility plots; their sections of report.md go to md.
void write_suite(const Study& s, const SuiteEval& ev, const std::vector<Row>& rows,
                 const std::set<double>& thresholds, const fs::path& dir, std::ostringstream& md,
                 std::vector<std::string>& pictures) {
    const SuiteAxis& ax = *s.suite;
    const SuiteScale& sc = ax.scale;
    auto fmtv = [](double v, int prec = 3) {
        if (!std::isfinite(v)) return std::string("n/a");
        char buf[40];
        std::snprintf(buf, sizeof buf, "%.*g", prec, v);
        return std::string(buf);
    };
    // per record
    {
        csv::Writer w;
        w.row({"record", "type", "evaluated", "unscaled_pga_m_s2", "scale_factor", "pga_m_s2",
               "pgv_m_s", "arias_intensity_m_s", "d5_95_s", "mean_period_s", "rms_log_misfit"});
        for (std::size_t j = 0; j < ax.records.size(); ++j) {
            const RecordEval& r = ev.records[j];
            const double f = r.factor;
            w.text(ax.records[j].label).text(ax.records[j].type).text(r.evaluated ? "true" : "false");
            for (double v : {r.pga_window, r.evaluated ? f : NAN, f * r.im.pga, f * r.im.pgv,
                             f * f * r.im.arias, r.evaluated ? r.im.d5_95 : NAN,
                             r.evaluated ? r.im.mean_period : NAN, r.misfit})
                w.g_or_blank(v, kStudyDigits);
            w.end();
        }
        write_file_atomic(dir / "suite_records.csv", w.str());
    }
    // spectra
    std::vector<double> mean(ev.plot_periods.size(), 0.0);
    int n_eval = 0;
    for (const auto& r : ev.records) n_eval += r.evaluated;
    {
        csv::Writer w;
        w.text("period_s").text("target_m_s2");
        for (std::size_t j = 0; j < ax.records.size(); ++j)
            if (ev.records[j].evaluated) w.text(ax.records[j].label + "_m_s2");
        w.text("suite_mean_m_s2").end();
        for (std::size_t k = 0; k < ev.plot_periods.size(); ++k) {
            w.g_or_blank(ev.plot_periods[k], kStudyDigits)
                .g_or_blank(ev.spectrum ? ev.plot_target[k] : NAN, kStudyDigits);
            for (const auto& r : ev.records)
                if (r.evaluated) {
                    const double v = r.factor * r.sa_plot[k];
                    mean[k] += v / n_eval;
                    w.g_or_blank(v, kStudyDigits);
                }
            w.g_or_blank(n_eval ? mean[k] : NAN, kStudyDigits).end();
        }
        write_file_atomic(dir / "suite_spectra.csv", w.str());
        std::vector<plot::Series> sp;
        std::size_t colour = 0;
        for (std::size_t j = 0; j < ax.records.size(); ++j) {
            const RecordEval& r = ev.records[j];
            if (!r.evaluated) continue;
            plot::Series l{
                ax.records[j].label, ev.plot_periods, {}, plot::palette(colour++), false};
            l.colour = {static_cast<std::uint8_t>((l.colour.r + 255) / 2),
                        static_cast<std::uint8_t>((l.colour.g + 255) / 2),
                        static_cast<std::uint8_t>((l.colour.b + 255) / 2)};
            for (double v : r.sa_plot) l.y.push_back(r.factor * v);
            sp.push_back(l);
        }
        if (n_eval > 0) sp.push_back({"suite mean", ev.plot_periods, mean, {1, 1, 1}, true});
        if (ev.spectrum) {
            sp.push_back({"target (EC8)", ev.plot_periods, ev.plot_target, {200, 0, 0}, false});
            std::vector<double> lo(ev.plot_periods.size(), NAN);
            for (std::size_t k = 0; k < lo.size(); ++k)
                if (ev.plot_periods[k] >= sc.t_lo * (1 - 1e-9) &&
                    ev.plot_periods[k] <= sc.t_hi * (1 + 1e-9))
                    lo[k] = sc.floor * ev.plot_target[k];
            sp.push_back({fmtv(100 * sc.floor, 3) + " % of the target over " + fmtv(sc.t_lo) + "-" +
                              fmtv(sc.t_hi) + " s",
                          ev.plot_periods,
                          lo,
                          {200, 120, 120},
                          false});
        }
        try {
            plot::line_png((dir / "suite_spectra.png").string(), sp,
                           {"Scaled 5 %-damped spectra of the suite (" + ax.name + ")",
                            "period (s)", "Sa (m/s²)", 1200, 700, true, false});
            pictures.push_back("suite_spectra.png");
        } catch (const std::exception& e) {
            std::cerr << "seisph sweep: warning: suite_spectra.png not written: " << e.what()
                      << "\n";
        }
    }
    md << "## Record suite `" << ax.name << "`\n\n";
    md << "Each record replaces `[ground_motions." << ax.motion
       << "]`; the sweep built it through its plugin (with the run's baseline correction), "
          "sampled it over the shaking stage(s) as the run samples input_motion.csv, and set its "
          "plugin's PGA parameter to the scale factor times its unscaled PGA. ";
    if (sc.target == "pga")
        md << "Target: PGA = " << fmtv(sc.value, 4) << " m/s².";
    else if (sc.target == "sa")
        md << "Target: Sa(" << fmtv(sc.period, 4) << " s, 5 %) = " << fmtv(sc.value, 4) << " m/s².";
    else if (ev.spectrum && !sc.table.empty())
        md << "Target: the study's spectrum table (" << sc.table.size() << " points, "
           << fmtv(sc.table.front().first) << "-" << fmtv(sc.table.back().first)
           << " s, log-log between them), over " << fmtv(sc.t_lo) << "-" << fmtv(sc.t_hi)
           << " s on " << sc.n_periods
           << " log-spaced periods: each record's factor minimises its RMS log misfit there, "
              "then one common factor lifts the suite mean to the floor.";
    else if (ev.spectrum)
        md << "Target: the EC8 elastic spectrum (EN 1998-1 3.2.2.2) with ag = " << fmtv(sc.ec8_ag)
           << " m/s², S = " << fmtv(sc.ec8_S) << ", TB = " << fmtv(sc.ec8_TB)
           << " s, TC = " << fmtv(sc.ec8_TC) << " s, TD = " << fmtv(sc.ec8_TD)
           << " s, eta = " << fmtv(sc.ec8_eta) << ", over " << fmtv(sc.t_lo) << "-" << fmtv(sc.t_hi)
           << " s"
           << (sc.t1 > 0 ? " (ASCE 7-16 16.2.3.1: 0.2 T1 to 2.0 T1, T1 = " + fmtv(sc.t1) + " s)"
                         : "")
           << " on " << sc.n_periods
           << " log-spaced periods: each record's factor minimises its RMS log misfit there, "
              "then one common factor "
           << fmtv(ev.scaling.suite_factor, 4) << " (>= 1) lifts the suite mean to at least "
           << fmtv(100 * sc.floor) << " % of the target at every one of them (ASCE 7-16 "
           << "16.2.3.2 asks 90 %). The scaled suite mean is "
           << fmtv(100 * ev.scaling.min_ratio, 4) << " % of the target at its lowest in the range: "
           << (ev.scaling.min_ratio >= 0.9 * (1 - 1e-9) ? "**meets**" : "**does not meet**")
           << " the 90 % rule.";
    else
        md << "No scaling (as given).";
    md << "\n\n";
    if (!ax.skipped.empty()) {
        md << "Optional records skipped (file absent):";
        for (const auto& l : ax.skipped) md << " " << l;
        md << ".\n\n";
    }
    md << "| record | type | unscaled PGA (m/s²) | factor | PGA (m/s²) | PGV (m/s) | Arias (m/s) | "
          "D5-95 (s) | Tm (s) | RMS log misfit |\n|---|---|---|---|---|---|---|---|---|---|\n";
    for (std::size_t j = 0; j < ax.records.size(); ++j) {
        const RecordEval& r = ev.records[j];
        const double f = r.factor;
        if (!r.evaluated) {
            md << "| " << ax.records[j].label << " | " << ax.records[j].type
               << " | not evaluated (no case shakes with it) |||||||||\n";
            continue;
        }
        md << "| " << ax.records[j].label << " | " << ax.records[j].type << " | "
           << fmtv(r.pga_window) << " | " << fmtv(f, 4) << " | " << fmtv(f * r.im.pga) << " | "
           << fmtv(f * r.im.pgv) << " | " << fmtv(f * f * r.im.arias) << " | " << fmtv(r.im.d5_95)
           << " | " << fmtv(r.im.mean_period) << " | " << fmtv(r.misfit) << " |\n";
    }
    md << "\nsuite_records.csv holds this table, suite_spectra.csv every scaled spectrum, their "
          "mean and the target.\n\n";

    // ---- probabilities across the suite, per combination of the other axes
    std::vector<std::string> groups;
    std::vector<std::vector<std::size_t>> members;
    for (std::size_t i = 0; i < s.cases.size(); ++i) {
        std::string g;  // the other axes' labels, as in the case names
        for (std::size_t a = 0; a < s.axis_names.size(); ++a)
            if (s.axis_names[a] != ax.name)
                g.append(g.empty() ? "" : "_").append(s.cases[i].labels[a]);
        auto it = std::find(groups.begin(), groups.end(), g);
        if (it == groups.end()) {
            groups.push_back(g), members.emplace_back();
            it = groups.end() - 1;
        }
        members[it - groups.begin()].push_back(i);
    }
    struct Quantity {
        std::string name;
        std::function<double(const Row&)> get;
    };
    std::vector<Quantity> qs = {{"max_displacement_m", [](const Row& r) { return r.max_disp; }},
                                {"final_displacement_m", [](const Row& r) { return r.final_disp; }},
                                {"influence_range_m", [](const Row& r) { return r.influence; }}};
    // the Newmark family beside SPH, over the same records
    qs.push_back({"decoupled_newmark_displacement_m", [](const Row& r) { return r.decoupled; }});
    qs.push_back({"jibson_2007_median_m", [](const Row& r) { return r.jibson; }});
    qs.push_back({"saygili_rathje_2008_median_m", [](const Row& r) { return r.saygili_rathje; }});
    qs.push_back({"bray_travasarou_2007_median_m", [](const Row& r) { return r.bray_travasarou; }});
    for (double t : thresholds)
        qs.push_back({"sliding_volume_m3_" + threshold_text(t), [t](const Row& r) {
                          auto it = r.volumes.find(t);
                          return it == r.volumes.end() ? NAN : it->second;
                      }});
    const std::vector<std::pair<std::string, std::function<double(const Row&)>>> ims = {
        {"pga", [](const Row& r) { return r.in_pga; }},
        {"pgv", [](const Row& r) { return r.in_pgv; }},
        {"arias", [](const Row& r) { return r.in_arias; }}};
    const std::vector<std::pair<std::string, std::function<double(const Row&)>>> ds = {
        {"max_displacement", [](const Row& r) { return r.max_disp; }},
        {"final_displacement", [](const Row& r) { return r.final_disp; }}};
    auto cm = [](double d) { return threshold_text(100 * d) + "cm"; };
    csv::Writer w;
    std::vector<std::string> other;
    for (const auto& a : s.axis_names)
        if (a != ax.name) other.push_back(a);
    for (const auto& a : other) w.text(a);
    w.text("records").text("records_ok");
    for (const auto& q : qs) w.text(q.name + "_median").text(q.name + "_p84");
    for (const auto& [dn, dget] : ds) {
        for (double d : suite::kThresholds) w.text(dn + "_fraction_over_" + cm(d));
        for (const auto& [imn, imget] : ims) {
            const std::string vs = dn + "_vs_" + imn;
            w.text(vs + "_a").text(vs + "_b").text(vs + "_sigma").text(vs + "_n").text(imn + "_median");
            for (double d : suite::kThresholds) w.text(dn + "_p_over_" + cm(d) + "_at_median_" + imn);
        }
    }
    w.end();
    md << "## Probabilities across the suite\n\n"
          "Per combination of the other axes, across the records that finished: the median and "
          "84th percentile (sample quantiles, linear interpolation between order statistics) of "
          "the SPH results; a lognormal model ln D = a + b ln IM + e, e ~ N(0, sigma²), fitted "
          "by least squares (sigma the regression's standard error; with fewer than 3 records "
          "or one IM for all, b = 0 and the suite's own lognormal); and from it P(D > d) at the "
          "suite's median IM for d = 5, 15, 30 and 100 cm, beside the fraction of records "
          "whose D exceeds d. D is the maximum SPH displacement (max_displacement_m) or the "
          "sliding mass's final displacement (displacement_origin.final_displacement_m). "
          "suite.csv holds every figure (all three IMs, both D).\n\n";
    md << "| " << (other.empty() ? std::string("suite") : "combination")
       << " | records ok | max disp. median / p84 (m) | final disp. median / p84 (m) | "
          "influence median / p84 (m) | fit on "
       << ax.fragility_im
       << ": a, b, sigma | P(D_max > 5 / 15 / 30 / 100 cm) fit | fraction over |\n"
          "|---|---|---|---|---|---|---|---|\n";
    for (std::size_t g = 0; g < groups.size(); ++g) {
        std::vector<std::size_t> ok;
        for (std::size_t i : members[g])
            if (rows[i].status == "ok") ok.push_back(i);
        auto values = [&](const std::function<double(const Row&)>& f) {
            std::vector<double> v;
            for (std::size_t i : ok) v.push_back(f(rows[i]));
            return v;
        };
        for (const auto& [k, v] : s.cases[members[g].front()].columns)
            if (k != ax.name) w.text(v);
        w.integer(static_cast<long long>(members[g].size())).integer(static_cast<long long>(ok.size()));
        for (const auto& q : qs) {
            const auto v = values(q.get);
            w.g_or_blank(suite::quantile(v, 0.5), kStudyDigits)
                .g_or_blank(suite::quantile(v, 0.84), kStudyDigits);
        }
        std::string md_fit, md_p, md_frac;
        for (const auto& [dn, dget] : ds) {
            const auto d = values(dget);
            for (double th : suite::kThresholds) {
                int over = 0, n = 0;
                for (double v : d)
                    if (std::isfinite(v)) ++n, over += v > th;
                const double frac = n ? double(over) / n : NAN;
                w.g_or_blank(frac, kStudyDigits);
                if (dn == "max_displacement")
                    md_frac += (md_frac.empty() ? "" : " / ") + fmtv(frac, 2);
            }
            for (const auto& [imn, imget] : ims) {
                const auto im = values(imget);
                const suite::LognormalFit f = suite::fit_lognormal(im, d);
                const double im_med = suite::quantile(im, 0.5);
                w.g_or_blank(f.a, kStudyDigits)
                    .g_or_blank(f.b, kStudyDigits)
                    .g_or_blank(f.sigma, kStudyDigits)
                    .integer(f.n)
                    .g_or_blank(im_med, kStudyDigits);
                for (double th : suite::kThresholds) {
                    const double p = f.exceedance(th, im_med);
                    w.g_or_blank(p, kStudyDigits);
                    if (dn == "max_displacement" && imn == ax.fragility_im)
                        md_p += (md_p.empty() ? "" : " / ") + fmtv(p, 2);
                }
                if (dn == "max_displacement" && imn == ax.fragility_im)
                    md_fit = fmtv(f.a) + ", " + (f.regressed ? fmtv(f.b) : "0 (no IM spread)") +
                             ", " + fmtv(f.sigma) + " (n = " + std::to_string(f.n) + ")";
                // The fragility plot of this combination.
                if (imn == ax.fragility_im && dn == "max_displacement" && f.n > 0) {
                    double lo = INFINITY, hi = -INFINITY;
                    for (double v : im)
                        if (std::isfinite(v) && v > 0) lo = std::min(lo, v), hi = std::max(hi, v);
                    lo *= 0.25, hi *= 4.0;
                    const auto x = log_periods(lo, hi, 81);
                    std::vector<plot::Series> fr;
                    std::size_t colour = 0;
                    const suite::LognormalFit ff = suite::fit_lognormal(im, values(ds[1].second));
                    for (double th : suite::kThresholds) {
                        plot::Series l{"D_max > " + cm(th), x, {}, plot::palette(colour), false};
                        plot::Series l2{
                            "D_final > " + cm(th), x, {}, plot::palette(colour++), false};
                        l2.colour = {static_cast<std::uint8_t>((l2.colour.r + 2 * 255) / 3),
                                     static_cast<std::uint8_t>((l2.colour.g + 2 * 255) / 3),
                                     static_cast<std::uint8_t>((l2.colour.b + 2 * 255) / 3)};
                        for (double xv : x) {
                            l.y.push_back(f.exceedance(th, xv));
                            l2.y.push_back(ff.n > 0 ? ff.exceedance(th, xv) : NAN);
                        }
                        fr.push_back(l), fr.push_back(l2);
                    }
                    const std::string unit = imn == "pga"   ? "PGA (m/s²)"
                                             : imn == "pgv" ? "PGV (m/s)"
                                                            : "Arias (m/s)";
                    const std::string name =
                        "fragility" + (groups[g].empty() ? "" : "_" + groups[g]) + ".png";
                    try {
                        plot::line_png(
                            (dir / name).string(), fr,
                            {"P(D > d | " + imn + ") from ln D = a + b ln " + imn +
                                 (groups[g].empty() ? "" : " (" + groups[g] + ")") +
                                 (f.regressed ? "" : ": no IM spread, b = 0"),
                             "input " + unit, "probability of exceedance", 1200, 700, true, false});
                        pictures.push_back(name);
                    } catch (const std::exception& e) {
                        std::cerr << "seisph sweep: warning: " << name
                                  << " not written: " << e.what() << "\n";
                    }
                }
            }
        }
        w.end();
        auto pair = [&](const std::function<double(const Row&)>& fget) {
            const auto v = values(fget);
            return fmtv(suite::quantile(v, 0.5)) + " / " + fmtv(suite::quantile(v, 0.84));
        };
        md << "| " << (groups[g].empty() ? "all" : groups[g]) << " | " << ok.size() << " of "
           << members[g].size() << " | " << pair(qs[0].get) << " | " << pair(qs[1].get) << " | "
           << pair(qs[2].get) << " | " << md_fit << " | " << md_p << " | " << md_frac << " |\n";
    }
    write_file_atomic(dir / "suite.csv", w.str());
    md << "\nWith a suite scaled to one spectrum the IMs spread little, so b is poorly "
          "determined (sigma and the suite's median carry the answer); the probabilities are the "
          "model's at the suite's median IM and, with a handful of records, rough.\n\n";
}
}  // namespace

int run_sweep(const SweepOptions& opt, Registry& registry) {
    // The scheduler's options first: a bad one exits 2 before the study is even read.
    if (opt.scheduler != "local" && opt.scheduler != "slurm")
        throw InputError("--scheduler " + opt.scheduler + ": must be local or slurm");
    const bool slurm = opt.scheduler == "slurm";
    for (const auto& [name, v] :
         {std::pair{"--partition", &opt.partition}, std::pair{"--time", &opt.time_limit},
          std::pair{"--account", &opt.account}}) {
        if (!*v) continue;
        if (!slurm)
            throw InputError(std::string(name) + " " + **v +
                             ": only with --scheduler slurm (it is sbatch's option; the local "
                             "scheduler runs the cases here)");
        if ((*v)->empty() || std::any_of((*v)->begin(), (*v)->end(),
                                         [](unsigned char c) { return c <= 0x20 || c == 0x7f; }))
            throw InputError(std::string(name) + " '" + **v +
                             "': must be a non-empty word (no spaces or control characters)");
    }
    if (opt.time_limit && !valid_slurm_time(*opt.time_limit))
        throw InputError("--time " + *opt.time_limit +
                         ": not a Slurm time limit (minutes, MM:SS, HH:MM:SS, D-HH, D-HH:MM, "
                         "D-HH:MM:SS or UNLIMITED)");
    const bool collecting = opt.collect || opt.no_run;
    if (slurm && !collecting && !find_on_path("sbatch"))
        throw InputError(
            "--scheduler slurm: sbatch is not on PATH (install Slurm's client commands, e.g. "
            "Debian's slurm-client, or run the study here with --scheduler local)");
    Study s = load_study(opt.study_file, opt.quick, opt.extra);
    if (opt.threads < 1)
        throw InputError("--threads " + std::to_string(opt.threads) + ": must be >= 1");
    if (opt.jobs < 0)
        throw InputError("--jobs " + std::to_string(opt.jobs) +
                         ": must be >= 1 (0 = cores / threads)");
    const int cores = std::max(1u, std::thread::hardware_concurrency());
    const int jobs = opt.jobs > 0 ? opt.jobs : std::max(1, cores / opt.threads);

    // A record suite is built, sampled and scaled first: the factors go into the overrides.
    SuiteEval suite_eval;
    if (s.suite) suite_eval = evaluate_suite(s, registry, opt.study_file);

    // Every case is parsed with its overrides before anything runs or is written.
    std::vector<Case> cases;
    for (const auto& c : s.cases) {
        try {
            cases.push_back(parse_case(read_text(s.base), s.base.string(), c.overrides, registry));
        } catch (const DimensionError&) {
            throw;  // the study runs in its base case's dimension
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

    std::vector<Row> rows(s.cases.size());
    std::vector<std::size_t> todo;
    std::vector<char> resume(s.cases.size(), 0);  // continue from the case's checkpoint
    for (std::size_t i = 0; i < s.cases.size(); ++i) {
        const fs::path cdir = dir / "cases" / s.cases[i].name;
        const auto sum = read_summary(cdir);
        const std::string status = sum && sum->get("status") && sum->get("status")->string()
                                       ? *sum->get("status")->string()
                                       : std::string();
        if (status == "ok" &&
            read_text(cdir / "sweep_overrides.txt") == overrides_text(s.cases[i])) {
            rows[i].resumed = true;
            continue;
        }
        // A case interrupted (a signal to the sweep, or to the case) with a checkpoint, started
        // by a sweep with the same overrides: resumed from the checkpoint, not rerun from zero.
        resume[i] = status == "interrupted" && fs::is_regular_file(cdir / "checkpoint.bin") &&
                    fs::is_regular_file(cdir / "sweep_started.txt") &&
                    read_text(cdir / "sweep_started.txt") == overrides_text(s.cases[i]);
        if (!opt.no_run) todo.push_back(i);
    }

    // --collect and the Slurm scheduler: what the disk and the queue say about each case that
    // has not finished ok. A case whose run ended with a result (unstable, left_domain,
    // failed: its sweep_exit.txt, with these overrides) is final for Slurm, listed with its
    // status and not resubmitted; one interrupted (scancel, --time) or never run is unfinished.
    bool no_run = opt.no_run;
    std::set<std::string> queue_status_names;  // the statuses of cases still in the queue
    if (slurm || opt.collect) {
        no_run = true;
        todo.clear();
        std::vector<std::size_t> unfinished;
        bool any_job = false;
        for (std::size_t i = 0; i < s.cases.size(); ++i) {
            if (rows[i].resumed) continue;
            const fs::path cdir = dir / "cases" / s.cases[i].name;
            const bool same = fs::is_regular_file(cdir / "sweep_started.txt") &&
                              read_text(cdir / "sweep_started.txt") == overrides_text(s.cases[i]);
            const int ec = read_exit_code(cdir);
            const auto sum = read_summary(cdir);
            const Json* st = sum ? sum->get("status") : nullptr;
            const bool interrupted =
                (st && st->string() && *st->string() == "interrupted") || ec == 130 || ec == 143;
            if (same && ((ec >= 0 && !interrupted) || (sum && interrupted))) {
                rows[i].from_disk = true;
                rows[i].exit_code = ec;
            }
            if (!(same && ec >= 0 && !interrupted)) unfinished.push_back(i);
            any_job = any_job || fs::is_regular_file(cdir / "slurm_job.txt");
        }
        // The queue, for the unfinished cases submitted before (squeue; else the files: a run
        // holding its folder's lock is running, any other is "submitted", state unknown).
        std::string queue_why;
        std::optional<std::map<std::string, std::string>> queue;
        if (any_job && !unfinished.empty()) queue = queue_states(queue_why);
        std::map<std::string, std::vector<std::string>> queued_by_job;  // job -> "case (state)"
        std::vector<std::size_t> submit;
        for (const std::size_t i : unfinished) {
            const fs::path cdir = dir / "cases" / s.cases[i].name;
            const std::string task = trim(read_text(cdir / "slurm_job.txt"));
            std::string state;
            if (!task.empty()) {
                if (queue) {
                    if (auto it = queue->find(task); it != queue->end()) state = it->second;
                } else {
                    state = run_dir_locked(cdir) ? "running" : "submitted";
                }
            } else if (run_dir_locked(cdir)) {
                state = "running";  // a local sweep's run, in progress
            }
            if (!state.empty()) {
                rows[i].queued = state;
                rows[i].from_disk = false;
                queue_status_names.insert(state);
                queued_by_job[task.substr(0, task.find('_'))].push_back(s.cases[i].name + " (" +
                                                                        state + ")");
            } else {
                submit.push_back(i);
            }
        }
        if (!queue && !queue_why.empty() && !opt.quiet)
            std::cerr << "seisph sweep: warning: " << queue_why
                      << ": the state of the submitted cases is read from their folders (a "
                         "case whose run holds its lock is running; the others are reported "
                         "as submitted and not resubmitted)\n";
        auto queued_text = [&] {
            std::string t;
            for (const auto& [job, names] : queued_by_job) {
                t += (t.empty() ? "" : "; ") +
                     (job.empty() ? std::string("not from Slurm") : "job " + job) + ": ";
                for (std::size_t k = 0; k < names.size(); ++k) t += (k ? ", " : "") + names[k];
            }
            return t;
        };
        std::size_t n_queued = 0, n_final = 0, n_before = 0;
        for (const auto& r : rows) {
            n_queued += !r.queued.empty();
            n_final += r.from_disk && r.exit_code >= 0 && r.exit_code != 130 && r.exit_code != 143;
            n_before += r.resumed;
        }
        if (slurm && !collecting && !submit.empty()) {
            CaseLaunch launch{self_exe(opt.exe), s.base.string(), opt.threads,
                              opt.plugin_paths,  false,           {}};
            std::string why_size;
            const std::size_t max_tasks = slurm_max_array_size(why_size);
            std::vector<std::string> ids;
            for (std::size_t k0 = 0; k0 < submit.size(); k0 += max_tasks) {
                const std::vector<std::size_t> part(
                    submit.begin() + static_cast<std::ptrdiff_t>(k0),
                    submit.begin() + static_cast<std::ptrdiff_t>(
                                         std::min(submit.size(), k0 + max_tasks)));
                ids.push_back(submit_slurm_array(opt, s, dir, part, launch,
                                                 opt.jobs > 0 && !ids.empty() ? ids.back() : ""));
            }
            std::string id;
            for (const auto& j : ids) id += (id.empty() ? "" : ", ") + j;
            if (!opt.quiet) {
                if (ids.size() > 1)
                    std::cerr << "seisph sweep: " << s.name << ": " << submit.size()
                              << " tasks, more than a job array holds here (MaxArraySize "
                              << max_tasks << (why_size.empty() ? "" : ", " + why_size + ": Slurm's default")
                              << "): " << ids.size() << " arrays"
                              << (opt.jobs > 0 ? ", each after the one before (--jobs)" : "")
                              << "\n";
                std::cerr << "seisph sweep: " << s.name << ": submitted Slurm job array"
                          << (ids.size() > 1 ? "s " : " ") << id << ": " << submit.size()
                          << " task(s), " << opt.threads << " CPU(s) each (";
                for (std::size_t k = 0; k < submit.size(); ++k)
                    std::cerr << (k ? ", " : "") << s.cases[submit[k]].name;
                std::cerr << "); " << n_before << " finished before"
                          << (n_final ? ", " + std::to_string(n_final) +
                                            " ended before with a failure (not resubmitted)"
                                      : std::string())
                          << (n_queued ? ", still queued: " + queued_text() : std::string())
                          << "\nseisph sweep: batch scripts in "
                          << (fs::absolute(dir) / "slurm").string() << "/, case logs in "
                          << (dir / "cases").string()
                          << "/<case>.log; when it is done run the same command again, or with "
                             "--collect, for study.csv and report.md\n";
            }
            for (const auto& j : ids) std::cout << j << "\n";
            return kExitOk;
        }
        if (!opt.quiet) {
            if (n_queued)
                std::cerr << "seisph sweep: " << s.name << ": " << n_queued
                          << " case(s) not finished yet, nothing submitted for them: "
                          << queued_text() << "\n";
            if (!collecting && n_final)
                std::cerr << "seisph sweep: " << s.name << ": " << n_final
                          << " case(s) ended with a failure in an earlier run and are not "
                             "resubmitted (remove cases/<case>/ to run one again)\n";
        }
    } else if (!todo.empty()) {
        // The local scheduler never runs a case that a Slurm job array of this study still
        // has queued or running: it is left to the array (and listed as such).
        bool any_job = false;
        for (const std::size_t i : todo)
            any_job =
                any_job || fs::is_regular_file(dir / "cases" / s.cases[i].name / "slurm_job.txt");
        if (any_job) {
            std::string why;
            const auto queue = queue_states(why);
            std::vector<std::size_t> keep;
            for (const std::size_t i : todo) {
                const fs::path cdir = dir / "cases" / s.cases[i].name;
                const std::string task = trim(read_text(cdir / "slurm_job.txt"));
                std::string state;
                if (!task.empty() && queue) {
                    if (auto it = queue->find(task); it != queue->end()) state = it->second;
                } else if (!task.empty() && run_dir_locked(cdir)) {
                    state = "running";
                }
                if (state.empty()) {
                    keep.push_back(i);
                    continue;
                }
                rows[i].queued = state;
                queue_status_names.insert(state);
                std::cerr << "seisph sweep: " << s.cases[i].name << ": " << state
                          << " in Slurm (task " << task << "): left to it, not run here\n";
            }
            todo = keep;
        }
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

    if (!opt.quiet && (slurm || opt.collect)) {
        std::size_t ok_before = 0, on_disk = 0, in_queue = 0;
        for (const auto& r : rows)
            ok_before += r.resumed, on_disk += r.from_disk, in_queue += !r.queued.empty();
        std::cerr << "seisph sweep: " << s.name << ": " << s.cases.size()
                  << " cases collected from " << dir.string() << " (" << ok_before
                  << " finished ok, " << on_disk << " ended otherwise, " << in_queue
                  << " not finished yet, " << s.cases.size() - ok_before - on_disk - in_queue
                  << " not run)\n";
    } else if (!opt.quiet) {
        std::size_t before = 0;
        for (const auto& r : rows) before += r.resumed;
        std::cerr << "seisph sweep: " << s.name << ": " << s.cases.size() << " cases ("
                  << todo.size() << " to run, " << before << " finished before" <<
            [&] {
                std::size_t n = 0;
                for (const std::size_t i : todo) n += resume[i] != 0;
                return n ? ", " + std::to_string(n) + " resumed from their checkpoints"
                         : std::string();
            }()
                  << (opt.no_run
                          ? ", --no-run: " + std::to_string(s.cases.size() - before) + " not run"
                          : std::string())
                  << "), " << jobs << " at a time, " << opt.threads << " thread(s) each -> "
                  << dir.string() << "\n";
    }
    const CaseLaunch launch{
        opt.exe.string(), s.base.string(), opt.threads, opt.plugin_paths, true, {}};
    const auto t_start = std::chrono::steady_clock::now();
    std::vector<Running> running;
    std::size_t next = 0, done = 0;
    bool spawn_failed = false;
    // SIGINT/SIGTERM: start nothing more, forward it to the running cases (each checkpoints
    // and exits 130/143), wait for them, then write the tables as usual.
    g_sweep_signal.store(0);
    struct sigaction sa {
    }, old_int{}, old_term{};
    sa.sa_handler = on_sweep_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
    while ((next < todo.size() && g_sweep_signal.load() == 0) || !running.empty()) {
        while (next < todo.size() && static_cast<int>(running.size()) < jobs &&
               g_sweep_signal.load() == 0) {
            const std::size_t i = todo[next++];
            const fs::path cdir = dir / "cases" / s.cases[i].name;
            fs::create_directories(cdir);
            fs::remove(cdir / "sweep_overrides.txt");
            fs::remove(cdir / "sweep_exit.txt");
            if (!resume[i])
                fs::remove(cdir / "summary.json");  // a result left from an earlier, failed try
            write_file_atomic(cdir / "sweep_started.txt", overrides_text(s.cases[i]));
            if (resume[i] && !opt.quiet)
                if (const auto sum = read_summary(cdir))
                    std::cerr << "seisph sweep: " << s.cases[i].name
                              << ": resuming from its checkpoint at t = "
                              << fmt(sum->number_at("sim_time_s"), 6) << " s\n";
            const pid_t pid =
                spawn_case(launch, s.cases[i].name, s.cases[i].overrides, cdir, resume[i] != 0);
            rows[i].started = true;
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
        if (const int sig = g_sweep_signal.load(); sig > 0) {
            std::cerr << "seisph sweep: " << (sig == SIGTERM ? "SIGTERM" : "SIGINT")
                      << ": stopping " << running.size()
                      << " running case(s) at their next step (each writes its checkpoint), "
                         "starting no more\n";
            for (const auto& r : running) kill(r.pid, sig);
            g_sweep_signal.store(-sig);  // forwarded; a second signal is forwarded again
        }
        int wstatus = 0;
        // Polled, so that a signal delivered to another thread is seen too.
        const pid_t pid = waitpid(-1, &wstatus, WNOHANG);
        if (pid == 0) {
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
            continue;
        }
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
        if (r.exit_code == kExitBadInput && resume[i] && g_sweep_signal.load() == 0) {
            // The checkpoint could not be resumed (another format, a changed base): run the
            // case again from the start.
            std::cerr << "seisph sweep: " << s.cases[i].name
                      << ": its checkpoint could not be resumed (see its log); running it again "
                         "from the start\n";
            resume[i] = 0;
            todo.push_back(i);
            continue;
        }
        write_file_atomic(cdir / "sweep_exit.txt", std::to_string(r.exit_code) + "\n");
        ++done;
        if (!opt.quiet)
            std::cerr << "seisph sweep: [" << done << "/" << todo.size() << "] " << s.cases[i].name
                      << ": exit " << r.exit_code << " after " << fmt(wall, 4)
                      << " s (log: " << (dir / "cases").string() << "/" << s.cases[i].name
                      << ".log)\n";
    }
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
    const int stop_signal = std::abs(g_sweep_signal.load());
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
        if (!r.queued.empty()) {  // still in the Slurm queue (or running elsewhere)
            r.status = r.queued;
            continue;
        }
        if (no_run && !r.resumed && !r.from_disk) continue;  // "not_run"
        if (!r.resumed && !r.started && !r.from_disk)
            continue;  // not reached before a signal: "not_run"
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
        r.in_pga = sum->number_at("metrics.input_motion.pga_m_s2");
        r.in_pgv = sum->number_at("metrics.input_motion.pgv_m_s");
        r.in_arias = sum->number_at("metrics.input_motion.arias_intensity_m_s");
        r.final_disp = sum->number_at("metrics.displacement_origin.final_displacement_m");
        r.decoupled =
            sum->number_at("metrics.displacement_origin.decoupled_newmark_displacement_m");
        r.jibson = sum->number_at("metrics.newmark.empirical.jibson_2007.median_m");
        r.saygili_rathje = sum->number_at("metrics.newmark.empirical.saygili_rathje_2008.median_m");
        r.bray_travasarou =
            sum->number_at("metrics.newmark.empirical.bray_travasarou_2007.median_m");
        r.in_d5_95 = sum->number_at("metrics.input_motion.significant_duration_5_95_s");
        r.in_tm = sum->number_at("metrics.input_motion.mean_period_s");
        r.share_after = sum->number_at("metrics.displacement_origin.share_after_last_exceedance");
    }

    // [convergence]: per base case and metric the values at every level, the observed order,
    // the Richardson extrapolate and the GCI; then the rest of the outputs see one row per base
    // case, its finest level (the headline), with the estimates attached.
    std::vector<std::pair<std::string, std::function<double(const Row&)>>> conv_metrics;
    std::string conv_md;                  // report.md's section, placed after the main table
    std::vector<std::string> run_status;  // with [convergence]: every level's, for the exit code
    std::vector<std::string> conv_pictures;
    if (s.convergence) {
        const Convergence& cv = *s.convergence;
        const std::size_t nl = cv.values.size();
        conv_metrics = convergence_metrics(thresholds);
        ConvergenceOptions copt;
        copt.safety_factor = cv.safety_factor;
        // base cases in order; the level rows of each
        std::vector<std::string> bases;
        std::map<std::string, std::vector<std::size_t>> level_of;  // base -> case index per level
        for (std::size_t i = 0; i < s.cases.size(); ++i) {
            const auto& c = s.cases[i];
            if (!level_of.count(c.base_name)) {
                bases.push_back(c.base_name);
                level_of[c.base_name].assign(nl, s.cases.size());
            }
            level_of[c.base_name][static_cast<std::size_t>(c.level)] = i;
        }
        auto level_rows = [&](const std::string& b) {
            std::vector<const Row*> out;
            for (std::size_t j : level_of[b])
                out.push_back(j < rows.size() && rows[j].status == "ok" ? &rows[j] : nullptr);
            return out;
        };
        csv::Writer cc, cost;
        cc.text("case");
        for (const auto& a : s.axis_names) cc.text(a);
        cc.text("metric");
        for (std::size_t j = 0; j < nl; ++j) cc.text(cv.labels[j]);
        cc.row({"order", "extrapolated", "error", "relative_error", "status", "ratio_fine",
                "ratio_coarse"});
        cost.row({"case", "level", cv.key, "status", "wall_s", "particles", "soil_particles",
                  "steps", "sim_time_s", "particle_steps_per_s"});
        std::map<std::string, std::map<std::string, ConvergenceEstimate>> est;
        std::vector<std::string> reasons;
        std::ostringstream table;
        table << "| case | metric |";
        for (std::size_t j = 0; j < nl; ++j) table << " " << cv.labels[j] << " |";
        table << " order p | Richardson f_R | error | error / f | status |\n|---|---|";
        for (std::size_t j = 0; j < nl + 5; ++j) table << "---|";
        table << "\n";
        for (const auto& b : bases) {
            const auto lr = level_rows(b);
            const StudyCase& first = s.cases[level_of[b][0]];
            for (const auto& [m, get] : conv_metrics) {
                std::vector<double> f;
                bool any = false;
                for (const Row* r : lr) {
                    f.push_back(r ? get(*r) : NAN);
                    any = any || std::isfinite(f.back());
                }
                if (!any) continue;  // this case does not report the metric (e.g. no shaking)
                const ConvergenceEstimate e = estimate_convergence(cv.values, f, copt);
                est[b][m] = e;
                cc.text(b);
                for (const auto& [k, v] : first.columns) cc.text(v);
                cc.text(m);
                for (double v : f) cc.g_or_blank(v, kStudyDigits);
                cc.g_or_blank(e.order, kStudyDigits)
                    .g_or_blank(e.extrapolated, kStudyDigits)
                    .g_or_blank(e.error, kStudyDigits)
                    .g_or_blank(e.fine != 0 ? e.error / std::abs(e.fine) : NAN, kStudyDigits)
                    .text(e.status)
                    .g_or_blank(e.ratio_fine, kStudyDigits)
                    .g_or_blank(e.ratio_coarse, kStudyDigits)
                    .end();
                table << "| " << b << " | " << m << " |";
                for (double v : f) table << " " << fmt(v, 4) << " |";
                table << " " << fmt(e.order, 3) << " | " << fmt(e.extrapolated, 4) << " | "
                      << fmt(e.error, 3) << " | "
                      << (e.fine != 0 && std::isfinite(e.error)
                              ? fmt(100 * e.error / std::abs(e.fine), 3) + " %"
                              : std::string("n/a"))
                      << " | " << e.status << " |\n";
                if (e.status == "incomplete") {
                    const std::string line =
                        "- " + b + ": incomplete (a level has no result yet, or its run failed).";
                    if (reasons.empty() || reasons.back() != line) reasons.push_back(line);
                } else if (const std::string why = convergence_reason(m, e, lr, cv.values);
                           !why.empty())
                    reasons.push_back("- " + b + ", `" + m + "` (" + e.status + "): " + why + ".");
                else if (const std::string c = convergence_caution(m, e, lr); !c.empty())
                    reasons.push_back("- " + b + ", `" + m + "` (caution): " + c + ".");
            }
            for (std::size_t j = 0; j < nl; ++j) {
                const std::size_t i = level_of[b][j];
                if (i >= rows.size()) continue;
                const Row& r = rows[i];
                const auto sum = read_summary(dir / "cases" / s.cases[i].name);
                cost.text(b).text(cv.labels[j]).g_or_blank(cv.values[j], kStudyDigits).text(r.status);
                for (double v : {r.wall_s, r.particles,
                                 sum ? sum->number_at("particles.soil") : NAN, r.steps, r.sim_time,
                                 sum ? sum->number_at("particle_steps_per_s") : NAN})
                    cost.g_or_blank(v, kStudyDigits);
                cost.end();
            }
        }
        write_file_atomic(dir / "convergence.csv", cc.str());
        write_file_atomic(dir / "convergence_cost.csv", cost.str());

        // cost per level (over the cases that finished it)
        std::ostringstream md;
        md << "## Grid convergence (`" << cv.key << "` = ";
        for (std::size_t j = 0; j < nl; ++j) md << (j ? ", " : "") << fmt(cv.values[j], 6);
        md << ")\n\n";
        md << "Each case ran at every level; the headline values above and in study.csv are the "
              "finest level's. From the three finest levels (h_1 > h_2 > h_3, f_1, f_2, f_3): the "
              "observed order p = ln((f_2 - f_1) / (f_3 - f_2)) / ln r (Celik et al. 2008's "
              "iteration where the ratio r varies), the Richardson extrapolate f_R = f_3 + (f_3 - "
              "f_2) / (r^p - 1) and the error of the finest value as Roache's grid convergence "
              "index, GCI = "
           << fmt(cv.safety_factor) << " |f_3 - f_2| / (r^p - 1) (study.csv `<metric>_err`). "
           << "Only a monotone sequence with 0.5 <= p <= 4 counts as converged; otherwise "
              "there is no extrapolate; where the sequence is monotone but p < 0.5 "
              "(order_below_min) the error is the GCI at p = 0.5, and otherwise (oscillatory, "
              "diverging, order_above_max) the largest change between successive levels, "
              "max(|f_3 - f_2|, |f_2 - f_1|): a floor of the discretisation error, not an "
              "estimate of it. All levels: convergence.csv; the cost of each run: "
              "convergence_cost.csv.\n\n";
        md << "| level | " << cv.key
           << " | runs finished | wall (s), mean | particles | steps, mean | wall / coarser "
              "level |\n|---|---|---|---|---|---|---|\n";
        double prev_wall = NAN;
        for (std::size_t j = 0; j < nl; ++j) {
            double wall = 0, parts = 0, steps = 0;
            int n = 0;
            double pmin = INFINITY, pmax = -INFINITY;
            for (const auto& b : bases) {
                const std::size_t i = level_of[b][j];
                if (i >= rows.size() || rows[i].status != "ok") continue;
                wall += rows[i].wall_s, steps += rows[i].steps, parts += rows[i].particles, ++n;
                pmin = std::min(pmin, rows[i].particles), pmax = std::max(pmax, rows[i].particles);
            }
            const double mw = n ? wall / n : NAN;
            md << "| " << cv.labels[j] << " | " << fmt(cv.values[j], 6) << " | " << n << " of "
               << bases.size() << " | " << fmt(mw, 4) << " | "
               << (n ? (pmin == pmax ? fmt(pmin, 7) : fmt(pmin, 7) + "-" + fmt(pmax, 7))
                     : std::string("n/a"))
               << " | " << (n ? fmt_int(steps / n) : std::string("n/a")) << " | "
               << (std::isfinite(prev_wall) && n ? fmt(mw / prev_wall, 3) : std::string("n/a"))
               << " |\n";
            if (n) prev_wall = mw;
        }
        md << "\nWall times are the runs' own (summary.json `wall_s`), on the threads and machine "
              "load of each run.\n\n";
        md << table.str() << "\n";
        std::map<std::string, int> by_status;
        int total_n = 0;
        for (const auto& [b, ms] : est)
            for (const auto& [m, e] : ms) ++by_status[e.status], ++total_n;
        md << "Of " << total_n << " (case, metric) pairs: " << by_status["converged"]
           << " converge by the rule above, " << by_status["constant"]
           << " do not change (constant), " << by_status["incomplete"] << " are incomplete and "
           << total_n - by_status["converged"] - by_status["constant"] - by_status["incomplete"]
           << " do not converge.";
        if (!reasons.empty()) {
            md << " Those that do not, and why (and the converged ones to read with caution):\n\n";
            for (const auto& r : reasons) md << r << "\n";
        }
        md << "\n\n";
        conv_md = md.str();

        // value against h, one panel per metric, one line per case (log-log where positive)
        try {
            std::vector<std::pair<std::string, std::vector<plot::Series>>> panels;
            for (const auto& [m, get] : conv_metrics) {
                std::vector<plot::Series> ss;
                for (const auto& b : bases) {
                    if (!est[b].count(m)) continue;
                    const auto lr = level_rows(b);
                    plot::Series sr{b,
                                    {},
                                    {},
                                    plot::palette(static_cast<std::size_t>(
                                        std::find(bases.begin(), bases.end(), b) - bases.begin())),
                                    true};
                    for (std::size_t j = 0; j < nl; ++j)
                        sr.x.push_back(cv.values[j]), sr.y.push_back(lr[j] ? get(*lr[j]) : NAN);
                    ss.push_back(std::move(sr));
                }
                std::string label = m;  // short enough for the panel's vertical label
                const std::string vp = "sliding_volume_m3_";
                if (m.rfind(vp, 0) == 0)
                    label = "V(" + m.substr(vp.size()) + " m) (m³)";
                else if (m == "max_displacement_m")
                    label = "u_max (m)";
                else if (m == "influence_range_m")
                    label = "influence (m)";
                else if (m == "toe_runout_m")
                    label = "toe run-out (m)";
                else if (m == "final_displacement_m")
                    label = "sliding mass u (m)";
                if (!ss.empty()) panels.push_back({label, std::move(ss)});
            }
            if (!panels.empty()) {
                plot::LineSpec spec{"Headline metrics against " + cv.key +
                                        " (each case; the finest "
                                        "level is the headline)",
                                    axis_label(cv.key), ""};
                spec.log_x = true;
                spec.height = std::max(700, 260 * static_cast<int>(panels.size()));
                plot::panels_png((dir / "convergence.png").string(), panels, spec);
                conv_pictures.push_back("convergence.png");
            }
        } catch (const std::exception& e) {
            std::cerr << "seisph sweep: warning: convergence.png not written: " << e.what() << "\n";
        }

        // The headline view: one case per base, its finest level.
        std::vector<StudyCase> hc;
        std::vector<Row> hr;
        std::vector<Case> hcases;
        for (const auto& b : bases) {
            const std::size_t i = level_of[b][nl - 1];
            const std::size_t k = i < s.cases.size() ? i : level_of[b][0];
            StudyCase c = s.cases[k];
            c.name = b;
            c.level = -1;
            hc.push_back(std::move(c));
            hr.push_back(i < rows.size() ? rows[i] : Row{});
            hr.back().conv = est[b];
            hcases.push_back(cases[k]);
        }
        s.cases = std::move(hc);
        for (const auto& r : rows) run_status.push_back(r.status);
        rows = std::move(hr);
        cases = std::move(hcases);
    }

    // study.csv
    {
        csv::Writer w;
        w.text("case");
        for (const auto& a : s.axis_names) w.text(a);
        for (const char* c : {"status", "exit_code", "wall_s", "steps", "particles", "sim_time_s",
                              "max_displacement_m", "influence_range_m", "runout_m", "toe_runout_m"})
            w.text(c);
        for (double t : thresholds) w.text("sliding_volume_m3_" + threshold_text(t));
        for (double t : thicknesses) w.text("front_at_thickness_m_" + threshold_text(t));
        for (const char* c :
             {"soil_volume_m3", "slope_height_m", "max_displacement_over_height", "bishop_fs",
              "bishop_k_y", "run_fs_static", "run_k_y", "newmark_displacement_m",
              "slip_surface_iou", "slip_surface_bishop_iou", "record_label", "record_scale_factor",
              "input_pga_m_s2", "input_pgv_m_s", "input_arias_intensity_m_s",
              "final_displacement_m", "decoupled_newmark_displacement_m", "jibson_2007_median_m",
              "saygili_rathje_2008_median_m", "bray_travasarou_2007_median_m", "input_d5_95_s",
              "input_mean_period_s", "share_after_last_exceedance"})
            w.text(c);
        if (s.convergence) {
            w.text("convergence_h");
            for (const auto& [m, get] : conv_metrics)
                w.text(m + "_err").text(m + "_order").text(m + "_extrapolated").text(m + "_convergence");
        }
        w.end();
        const auto num = [&w](double v) { w.g_or_blank(v, kStudyDigits); };
        for (std::size_t i = 0; i < s.cases.size(); ++i) {
            const Row& r = rows[i];
            w.text(s.cases[i].name);
            for (const auto& [k, v] : s.cases[i].columns) w.text(v);
            w.text(r.status).integer(r.exit_code);
            for (double v : {r.wall_s, r.steps, r.particles, r.sim_time, r.max_disp, r.influence,
                             r.runout, r.toe_runout})
                num(v);
            for (double t : thresholds) {
                auto it = r.volumes.find(t);
                num(it == r.volumes.end() ? NAN : it->second);
            }
            for (double t : thicknesses) {
                auto it = r.fronts.find(t);
                num(it == r.fronts.end() ? NAN : it->second);
            }
            for (double v : {r.soil_area, r.height, r.max_disp / r.height, r.fs, r.k_y, r.run_fs,
                             r.run_k_y, r.newmark, r.slip_iou, r.slip_bishop_iou})
                num(v);
            const int j = s.cases[i].suite_record;
            w.text(j >= 0 ? s.suite->records[j].label : "");
            num(j >= 0 && suite_eval.records[j].evaluated ? suite_eval.records[j].factor : NAN);
            for (double v :
                 {r.in_pga, r.in_pgv, r.in_arias, r.final_disp, r.decoupled, r.jibson,
                  r.saygili_rathje, r.bray_travasarou, r.in_d5_95, r.in_tm, r.share_after})
                num(v);
            if (s.convergence) {
                num(s.convergence->values.back());
                for (const auto& [m, get] : conv_metrics) {
                    auto it = r.conv.find(m);
                    if (it == r.conv.end()) {
                        w.blank().blank().blank().blank();
                        continue;
                    }
                    const ConvergenceEstimate& e = it->second;
                    num(e.error), num(e.order), num(e.extrapolated);
                    w.text(e.status);
                }
            }
            w.end();
        }
        write_file_atomic(dir / "study.csv", w.str());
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
            for (const auto& [x, i] : p) {
                f.x.push_back(x), f.y.push_back(rows[i].influence);
                auto e = rows[i].conv.find("influence_range_m");
                f.err.push_back(e == rows[i].conv.end() ? NAN : e->second.error);
            }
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
                    auto e = rows[i].conv.find("sliding_volume_m3_" + threshold_text(t));
                    v.err.push_back(e == rows[i].conv.end() ? NAN : e->second.error);
                }
                vol.push_back(v);
            }
            ++k;
        }
        try {
            const std::string fv = "sliding_volume_vs_" + s.x_axis + ".png",
                              fi = "influence_range_vs_" + s.x_axis + ".png";
            plot::line_png((dir / fv).string(), vol,
                           {std::string("Sliding volume per displacement threshold (as the "
                                        "paper's Fig. 9; 1 m of slope length)") +
                                (s.convergence ? "; bars: dx error" : ""),
                            axis_label(s.x_axis), "sliding volume (m³)"});
            plot::line_png(
                (dir / fi).string(), infl,
                {std::string("Influence range: maximum horizontal displacement (as the paper's "
                             "Fig. 10)") +
                     (s.convergence ? "; bars: dx error" : ""),
                 axis_label(s.x_axis), "influence range (m)"});
            pictures = {fv, fi};
        } catch (const std::exception& e) {
            std::cerr << "seisph sweep: warning: plots not written: " << e.what() << "\n";
        }
    }

    pictures.insert(pictures.end(), conv_pictures.begin(), conv_pictures.end());

    // report.md
    std::ostringstream md;
    md << "# Study " << s.name << (opt.quick ? " (quick)" : "") << "\n\n";
    if (!s.description.empty()) md << s.description << "\n\n";
    md << "Base case: `" << s.base.string() << "`; " << s.cases.size() << " cases over ";
    for (std::size_t a = 0; a < s.axis_names.size(); ++a)
        md << (a ? " x " : "") << "`" << s.axis_names[a] << "`";
    md << ". Displacements are measured from the end of the geostatic stage.\n\n";
    if (!s.change.empty()) md << "**Change against the base case:** " << s.change << "\n\n";
    if (!cases.empty())
        md << "**Damping** (of the first case; a study axis may change it): "
           << stage_damping_text(cases.front()) << ".\n\n";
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
    md << conv_md;
    if (s.suite) write_suite(s, suite_eval, rows, thresholds, dir, md, pictures);
    double total_wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    md << "Wall time of this invocation: " << fmt(total_wall, 4) << " s for " << todo.size()
       << " case(s) run, " << jobs << " at a time with " << opt.threads << " thread(s) each.\n\n";
    for (const auto& p : pictures) md << "![" << p << "](" << p << ")\n\n";

    // Stability: the paper's claim and the issue's criterion (u_max < 1 % of H without shaking).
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

    int failed = 0, unstable = 0, left = 0, ok_n = 0, not_run = 0, interrupted = 0, queued = 0;
    if (run_status.empty())
        for (const auto& r : rows) run_status.push_back(r.status);
    for (const auto& st : run_status) {
        if (st == "ok") {
            ++ok_n;
            continue;
        }
        if ((no_run || stop_signal) && st == "not_run") {
            ++not_run;
            continue;
        }
        if (queue_status_names.count(st)) {
            ++queued;  // pending / running in Slurm: not finished yet, not a failure
            continue;
        }
        if (st == "interrupted") {
            ++interrupted;
            continue;
        }
        (st == "unstable" ? unstable : st == "left_domain" ? left : failed)++;
    }
    if (!opt.quiet)
        std::cerr << "seisph sweep: " << s.name << ": " << ok_n << " ok, " << unstable
                  << " unstable, "
                  << (left ? std::to_string(left) + " left the domain, " : std::string()) << failed
                  << " failed"
                  << (interrupted ? ", " + std::to_string(interrupted) + " interrupted"
                                  : std::string())
                  << (not_run ? ", " + std::to_string(not_run) + " not run" : std::string())
                  << (queued ? ", " + std::to_string(queued) + " not finished yet (queued)"
                             : std::string())
                  << (s.convergence ? " (runs of all levels)" : "") << "; "
                  << (dir / "study.csv").string() << ", " << (dir / "report.md").string() << "\n";
    std::cout << "results: " << (dir / "study.csv").string() << "\n";
    if (stop_signal) {
        std::cerr << "seisph sweep: interrupted by "
                  << (stop_signal == SIGTERM ? "SIGTERM" : "SIGINT") << ": " << interrupted
                  << " case(s) stopped with a checkpoint, " << not_run
                  << " not started; study.csv and report.md hold the cases so far; run the same "
                     "command again to resume (interrupted cases continue from their "
                     "checkpoints)\n";
        return 128 + stop_signal;
    }
    if (failed > 0 || spawn_failed) return kExitOther;
    return unstable + left > 0 ? kExitNumerical : kExitOk;
}

// ---- one task of a Slurm job array ---------------------------------------------------------

namespace {
std::atomic<int> g_task_signal{0};
extern "C" void on_task_signal(int sig) {
    g_task_signal.store(sig);
}
}  // namespace

int run_sweep_task(const fs::path& tasks_file, long index) {
    toml::table t;
    try {
        t = toml::parse_file(tasks_file.string());
    } catch (const toml::parse_error& e) {
        throw InputError(tasks_file.string() + ": " + std::string(e.description()));
    }
    auto str = [&](auto n, const std::string& what) {
        const auto v = n.template value<std::string>();
        if (!v) throw InputError(tasks_file.string() + ": no " + what);
        return *v;
    };
    const toml::array* cases = t["cases"].as_array();
    if (!cases || index < 0 || static_cast<std::size_t>(index) >= cases->size())
        throw InputError(tasks_file.string() + ": no case at array index " + std::to_string(index) +
                         " (it has " + std::to_string(cases ? cases->size() : 0) + ")");
    const toml::table* c = (*cases)[static_cast<std::size_t>(index)].as_table();
    if (!c)
        throw InputError(tasks_file.string() + ": case " + std::to_string(index) +
                         " is not a table");
    const toml::table& cv = *c;
    CaseLaunch L;
    L.exe = str(t["exe"], "exe");
    L.base = str(t["base"], "base");
    L.threads = static_cast<int>(t["threads"].value_or(int64_t{1}));
    L.own_group = false;  // Slurm signals the whole task: the case gets scancel's SIGTERM
    if (const toml::array* pp = t["plugin_paths"].as_array())
        for (const auto& p : *pp)
            if (const auto v = p.value<std::string>()) L.plugin_paths.push_back(*v);
    const std::string name = str(cv["name"], "name of case " + std::to_string(index));
    const fs::path cdir = str(cv["dir"], "dir of case " + name);
    std::vector<Override> ovs;
    if (const toml::array* ov = cv["overrides"].as_array())
        for (const auto& o : *ov) {
            const toml::array* kv = o.as_array();
            if (!kv || kv->size() != 2 || !(*kv)[0].is_string() || !(*kv)[1].is_string())
                throw InputError(tasks_file.string() + ": case " + name +
                                 ": an override is not [KEY, VALUE]");
            ovs.push_back({*(*kv)[0].value<std::string>(), *(*kv)[1].value<std::string>()});
        }
    const std::string ov_text = overrides_text(ovs);
    const std::string jobtag =
        std::getenv("SLURM_ARRAY_JOB_ID")
            ? std::string(std::getenv("SLURM_ARRAY_JOB_ID")) + "_" + std::to_string(index)
            : std::to_string(index);
    std::cout << "seisph sweep-task " << jobtag << ": case " << name << " -> " << cdir.string()
              << std::endl;

    const auto status_of = [&] {
        const auto sum = read_summary(cdir);
        return sum && sum->get("status") && sum->get("status")->string()
                   ? *sum->get("status")->string()
                   : std::string();
    };
    if (status_of() == "ok" && read_text(cdir / "sweep_overrides.txt") == ov_text) {
        std::cout << "seisph sweep-task " << jobtag << ": " << name
                  << " finished before with these overrides: not run again" << std::endl;
        return kExitOk;
    }
    if (run_dir_locked(cdir)) {
        std::cout << "seisph sweep-task " << jobtag << ": " << name
                  << " is being run by another process (it holds " << cdir.string()
                  << "/.seisph.lock): not run here" << std::endl;
        return kExitOther;
    }
    bool resume = status_of() == "interrupted" && fs::is_regular_file(cdir / "checkpoint.bin") &&
                  fs::is_regular_file(cdir / "sweep_started.txt") &&
                  read_text(cdir / "sweep_started.txt") == ov_text;

    // scancel and the time limit signal every process of the task: the case writes its
    // checkpoint and exits 143 by itself; forwarding the signal would be a second one, which
    // ends it at once (without the checkpoint). So this process only waits.
    g_task_signal.store(0);
    struct sigaction sa {};
    sa.sa_handler = on_task_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    const auto t0 = std::chrono::steady_clock::now();
    int code = kExitOther;
    for (;;) {
        fs::create_directories(cdir);
        fs::remove(cdir / "sweep_overrides.txt");
        fs::remove(cdir / "sweep_exit.txt");
        if (!resume) fs::remove(cdir / "summary.json");
        write_file_atomic(cdir / "sweep_started.txt", ov_text);
        if (resume)
            std::cout << "seisph sweep-task " << jobtag << ": " << name
                      << ": resuming from its checkpoint" << std::endl;
        const pid_t pid = spawn_case(L, name, ovs, cdir, resume);
        if (pid < 0) {
            std::cout << "seisph sweep-task " << jobtag << ": " << name << ": cannot start "
                      << L.exe << std::endl;
            code = kExitOther;
            break;
        }
        int wstatus = 0;
        bool told = false;
        for (;;) {
            const pid_t w = waitpid(pid, &wstatus, 0);
            if (w == pid) break;
            if (w < 0 && errno != EINTR) break;
            if (const int sig = g_task_signal.load(); sig && !told) {
                std::cout << "seisph sweep-task " << jobtag << ": "
                          << (sig == SIGTERM ? "SIGTERM" : "SIGINT")
                          << ": the case has it from Slurm too; waiting for its checkpoint"
                          << std::endl;
                told = true;
            }
        }
        code = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : 128 + WTERMSIG(wstatus);
        if (code == kExitBadInput && resume && g_task_signal.load() == 0) {
            std::cout << "seisph sweep-task " << jobtag << ": " << name
                      << ": its checkpoint could not be resumed (see its log); running it again "
                         "from the start"
                      << std::endl;
            resume = false;
            continue;
        }
        break;
    }
    if (code == 0) write_file_atomic(cdir / "sweep_overrides.txt", ov_text);
    write_file_atomic(cdir / "sweep_exit.txt", std::to_string(code) + "\n");
    std::cout << "seisph sweep-task " << jobtag << ": " << name << ": exit " << code << " after "
              << fmt(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                     4)
              << " s (log: " << (cdir.parent_path() / (name + ".log")).string() << ")" << std::endl;
    return code;
}

}  // namespace seisph
