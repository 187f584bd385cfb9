// Case parsing and validation: TOML -> Case. Every value is checked where it enters, with
// the key's full path, the value and the valid range in the message (exit code 2).
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numbers>
#include <regex>
#include <set>
#include <sstream>

#include "config_reader.hpp"
#include "seisph/case.hpp"
#include "seisph/errors.hpp"
#include "seisph/geometry.hpp"
#include "seisph/registry.hpp"

namespace seisph {

int Case::material_index(const std::string& n) const {
    for (std::size_t i = 0; i < materials.size(); ++i)
        if (materials[i].name == n) return static_cast<int>(i);
    return -1;
}

namespace {

// ---- overrides: --set a.b[2].c=VALUE ------------------------------------------------------

toml::node* navigate(toml::table& root, const std::string& key, std::string& last,
                     toml::table*& parent) {
    std::vector<std::string> parts;
    std::stringstream ss(key);
    std::string p;
    while (std::getline(ss, p, '.')) {
        if (p.empty()) throw InputError("--set " + key + ": empty name in the dotted key");
        parts.push_back(p);
    }
    if (parts.empty()) throw InputError("--set: empty key");
    toml::table* t = &root;
    for (std::size_t i = 0; i < parts.size(); ++i) {
        std::string name = parts[i];
        int index = -1;
        std::string index_text;
        static const std::regex indexed(R"(^([A-Za-z0-9_]+)\[(\d+)\]$)");
        std::smatch m;
        if (std::regex_match(name, m, indexed)) {
            index_text = m[2];  // before name changes: m points into it
            name = m[1];
            // More than 9 digits is past any array (and past what stoi converts): "no element".
            index =
                index_text.length() > 9 ? std::numeric_limits<int>::max() : std::stoi(index_text);
        }
        const bool leaf = i + 1 == parts.size();
        if (leaf && index < 0) {
            last = name;
            parent = t;
            return t->get(name);
        }
        toml::node* n = t->get(name);
        if (index >= 0) {
            auto* arr = n ? n->as_array() : nullptr;
            if (!arr || index >= static_cast<int>(arr->size()))
                throw InputError("--set " + key + ": '" + name + "' has no element [" + index_text +
                                 "]");
            n = arr->get(index);
            if (leaf) throw InputError("--set " + key + ": cannot replace a whole array element");
        } else if (!n) {
            n = &t->insert(name, toml::table{}).first->second;
        }
        if (!n->is_table()) throw InputError("--set " + key + ": '" + name + "' is not a table");
        t = n->as_table();
    }
    return nullptr;
}

void apply_override(toml::table& root, const Override& o) {
    std::string last;
    toml::table* parent = nullptr;
    navigate(root, o.key, last, parent);
    toml::table parsed;
    try {
        parsed = toml::parse("v = " + o.value);
    } catch (const toml::parse_error&) {
        parsed.insert("v", o.value);  // a bare word is a string
    }
    parent->insert_or_assign(last, *parsed.get("v"));
}

// ---- declarations of the core's own keys ---------------------------------------------------

ParamSpec positive(std::string name, std::string unit, std::optional<double> def, std::string doc) {
    auto s = real_param(std::move(name), std::move(unit), def, std::move(doc));
    s.range(0, INFINITY, true);
    return s;
}

void read_discretisation(TableReader r, Case& c) {
    c.dx = r.real(positive("spacing", "m", std::nullopt, "initial particle spacing dx"));
    c.h_factor = r.real(real_param("h_factor", "-", 1.2, "smoothing length h = h_factor * spacing")
                            .range(1.0, 2.0));
    c.kernel = kernel_from_name(r.string(string_param(
        "kernel", "cubic_spline", {"cubic_spline", "wendland_c2"}, "smoothing kernel")));
    c.skin_factor = r.real(
        real_param("skin", "-", 0.1, "Verlet skin of the neighbour lists, as a fraction of h")
            .range(0.0, 1.0));
    c.gradient_correction =
        r.boolean(bool_param("gradient_correction", true,
                             "velocity gradient with the corrected kernel gradient (exact for "
                             "linear fields at free surfaces); "
                             "false = the paper's plain SPH sum"));
    c.momentum_correction = r.boolean(
        bool_param("momentum_correction", false,
                   "stress term of the momentum equation with the corrected kernel gradient, "
                   "sum_j m_j (sigma_i C_i^-1 / rho_i^2 + sigma_j C_j^-1 / rho_j^2) grad W_ij "
                   "(conserves linear momentum): "
                   "free-surface rows then feel the stress gradient the velocity gradient measures "
                   "(bending)"));
    if (c.momentum_correction && !c.gradient_correction)
        c.warnings.push_back(
            r.where("momentum_correction") + ": " + r.key_path("momentum_correction") +
            " = true with " + r.key_path("gradient_correction") +
            " = false: the corrected momentum term is the adjoint of the corrected velocity "
            "gradient only, so with the plain gradient the forces' power is not the stress "
            "power at free surfaces; set both to true (or both to false, the paper's plain SPH)");
    c.second_order_correction = r.boolean(bool_param(
        "second_order_correction", false,
        "subtract the corrected gradient's second-order bias, L - T : grad L / 2 with T = sum_j "
        "V_j (x_j - x_i)^2 "
        "C_i^-T grad W_ij (zero in a regular bulk; at a free surface the first-order gradient is "
        "that of a point "
        "about 0.3 dx inside), with its adjoint in the momentum term; costs two more pair passes"));
    if (c.second_order_correction && !c.momentum_correction)
        r.fail("second_order_correction", "true needs " + r.key_path("momentum_correction") +
                                              " = true: its adjoint, which keeps the stiffness "
                                              "symmetric, is part of the corrected momentum term");
    c.jitter = r.real(
        real_param("jitter", "-", 0.0, "random initial position offsets, fraction of spacing")
            .range(0, 0.2));
    c.jitter_seed = r.integer(int_param("jitter_seed", 1, "seed of the jitter").range(0, 1e15));
    r.finish();
}

void read_physics(TableReader r, Case& c) {
    Vec g{};
    g[kDim - 1] = -9.81;
    c.gravity = r.vec(reals_param("gravity", "m/s^2", std::vector<double>(g.begin(), g.end()), kDim,
                                  "gravitational acceleration"));
    auto av = r.table("artificial_viscosity");
    c.av_alpha = av.real(
        real_param("alpha", "-", 0.1, "Monaghan artificial viscosity, linear term").range(0, 10));
    c.av_beta = av.real(
        real_param("beta", "-", 0.0, "Monaghan artificial viscosity, quadratic term").range(0, 10));
    av.finish();
    r.finish();
}

void read_time(TableReader r, Case& c) {
    c.cfl = r.real(real_param("cfl", "-", 0.2, "dt <= cfl * h / (c_p + |v|max)").range(0, 1, true));
    c.force_cfl = r.real(
        real_param("force_cfl", "-", 0.25, "dt <= force_cfl * sqrt(h / |a|max)").range(0, 1, true));
    if (r.has("dt"))
        c.fixed_dt = r.real(positive("dt", "s", std::nullopt,
                                     "fixed time step (checked against the stable limit)"));
    else
        r.accept("dt");
    r.finish();
}

std::vector<Vec> read_polygon(TableReader& r, const std::string& key) {
    r.accept(key);
    const toml::node* n = r.node(key);
    if (!n) r.fail(key, "missing required array of [x, y] vertices");
    const auto* arr = n->as_array();
    if (!arr || arr->size() < 3) r.fail(key, "expected an array of at least 3 [x, y] vertices");
    std::vector<Vec> poly;
    for (std::size_t i = 0; i < arr->size(); ++i) {
        auto v = to_param_value(*arr->get(i));
        auto* d = v ? std::get_if<std::vector<double>>(&*v) : nullptr;
        if (!d || d->size() != static_cast<std::size_t>(kDim))
            r.fail(key, "vertex " + std::to_string(i) + " is not an array of " +
                            std::to_string(kDim) + " numbers");
        Vec p{};
        for (int k = 0; k < kDim; ++k) {
            if (!std::isfinite((*d)[k]))
                r.fail(key, "vertex " + std::to_string(i) + " is not finite");
            p[k] = (*d)[k];
        }
        poly.push_back(p);
    }
    if (std::abs(polygon_area(poly)) <= 0) r.fail(key, "the polygon has zero area");
    return poly;
}

std::vector<std::string> table_keys(const toml::node* n) {
    std::vector<std::string> keys;
    if (n && n->is_table())
        for (const auto& [k, v] : *n->as_table()) keys.emplace_back(k.str());
    return keys;
}

// toml++ (Debian's build) prints floats with 17 significant digits: 0.29999999999999999 for the
// 0.3 a user wrote. Rewrite every float in a value position (after '=' or ',', or opening an
// array there) in its shortest form that reads back to the same double (std::to_chars); strings,
// comments, keys and table headers are left as they are.
std::string shortest_floats(const std::string& in) {
    std::string out;
    out.reserve(in.size());
    char prev = '\n';  // last character written that is not a space
    char before_bracket = '\n';
    for (std::size_t i = 0; i < in.size();) {
        const char ch = in[i];
        if (ch == '#') {  // a comment, to the end of the line
            const std::size_t e = std::min(in.find('\n', i), in.size());
            out.append(in, i, e - i), i = e;
            continue;
        }
        if (ch == '"' || ch == '\'') {  // a string (basic strings may hold escaped quotes)
            std::size_t e = i + 1;
            while (e < in.size() && in[e] != ch) e += (ch == '"' && in[e] == '\\') ? 2 : 1;
            e = std::min(e + 1, in.size());
            out.append(in, i, e - i), i = e, prev = ch;
            continue;
        }
        const bool value_position =
            prev == '=' || prev == ',' ||
            (prev == '[' &&
             (before_bracket == '=' || before_bracket == ',' || before_bracket == '['));
        if (value_position &&
            (std::isdigit(static_cast<unsigned char>(ch)) || ch == '-' || ch == '+')) {
            std::size_t e = i;
            while (e < in.size() &&
                   std::string_view("0123456789+-.eE_").find(in[e]) != std::string_view::npos)
                ++e;
            const std::string tok = in.substr(i, e - i);
            double v = 0;
            const auto [ptr, ec] =
                std::from_chars(tok.data() + (tok[0] == '+'), tok.data() + tok.size(), v);
            if (tok.find_first_of(".eE") != std::string::npos && ec == std::errc() &&
                ptr == tok.data() + tok.size()) {
                char buf[64];
                const double a =
                    std::abs(v);  // plain digits for everyday magnitudes: 2000000.0, 0.0005
                const auto res = (a >= 1e-5 && a < 1e16) ? std::to_chars(buf, buf + sizeof buf, v,
                                                                         std::chars_format::fixed)
                                                         : std::to_chars(buf, buf + sizeof buf, v);
                std::string str(buf, res.ptr);
                if (str.find_first_of(".eEn") == std::string::npos) str += ".0";  // (n: inf, nan)
                out += str;
            } else {
                out += tok;
            }
            i = e, prev = '0';
            continue;
        }
        if (ch == '[') before_bracket = prev;
        if (!std::isspace(static_cast<unsigned char>(ch))) prev = ch;
        out += ch, ++i;
    }
    return out;
}

}  // namespace

namespace {
// "bodies.block reaches [-1, 0] m, outside the domain (domain.min = [...], ...)"
std::string domain_miss(const std::string& body, const Vec& p, const Vec& lo, const Vec& hi) {
    std::ostringstream os;
    const auto vec = [&](const Vec& v) {
        os << "[";
        for (int d = 0; d < kDim; ++d) os << (d ? ", " : "") << v[d];
        os << "]";
    };
    os << "bodies." << body << " reaches ";
    vec(p);
    os << " m, outside the domain (domain.min = ";
    vec(lo);
    os << ", domain.max = ";
    vec(hi);
    os << " m): every body must lie inside [domain]; move the body or widen the domain";
    return os.str();
}
}  // namespace

Case parse_case(const std::string& text, const std::string& source,
                const std::vector<Override>& overrides, Registry& registry) {
    toml::table root;
    try {
        root = toml::parse(text, source);
    } catch (const toml::parse_error& e) {
        throw InputError(source + ":" + std::to_string(e.source().begin.line) + ":" +
                         std::to_string(e.source().begin.column) +
                         ": TOML syntax error: " + std::string(e.description()));
    }
    for (const auto& o : overrides) apply_override(root, o);

    Case c;
    c.source = source;
    toml::table resolved;
    TableReader top(&root, "", &resolved, source);

    {
        auto r = top.table("case");
        // The spatial dimension first: a case for the other dimension is not read further by
        // this core (the command line runs it in the core of its dimension).
        const auto dim = r.integer(
            int_param("dimension", 2, "spatial dimension: 2 (plane strain) or 3").range(2, 3));
        if (dim != kDim)
            throw DimensionError(static_cast<int>(dim),
                                 source + ": case.dimension = " + std::to_string(dim) +
                                     ": the case is " + std::to_string(dim) +
                                     "D and this seisph core is " + std::to_string(kDim) +
                                     "D (seisph runs a case in the core of its [case] dimension)");
        std::string stem = std::filesystem::path(source).stem().string();
        c.name = r.string(string_param("name", stem.empty() ? "case" : stem, {}, "case name"));
        // The name is the default output folder runs/<name>: it must stay one folder inside runs/.
        // A control character (a NUL cuts the path and the messages short) is shown escaped.
        std::string shown;
        std::size_t control = std::string::npos;
        for (std::size_t k = 0; k < c.name.size(); ++k) {
            const auto ch = static_cast<unsigned char>(c.name[k]);
            if (ch >= 0x20 && ch != 0x7f) {
                shown += c.name[k];
                continue;
            }
            if (control == std::string::npos) control = k;
            char esc[8];
            std::snprintf(esc, sizeof esc, "\\u%04x", ch);
            shown += esc;
        }
        if (c.name.empty() || c.name == "." || c.name == ".." ||
            c.name.find_first_of("/\\") != std::string::npos || control != std::string::npos) {
            std::string why = "\"" + shown +
                              "\": a case name must be non-empty, not \".\" or \"..\", and hold no "
                              "'/' or '\\' and no control character (it names the output folder "
                              "runs/<name>)";
            if (control != std::string::npos)
                why +=
                    "; it holds byte 0x" +
                    std::string(
                        1, "0123456789abcdef"[static_cast<unsigned char>(c.name[control]) >> 4]) +
                    std::string(
                        1, "0123456789abcdef"[static_cast<unsigned char>(c.name[control]) & 15]) +
                    " at position " + std::to_string(control);
            r.fail("name", why);
        }
        r.string(string_param("description", "", {}, "free text"));
        r.finish();
    }
    read_discretisation(top.table("discretisation", true), c);
    read_physics(top.table("physics"), c);
    read_time(top.table("time"), c);

    // materials: [materials.NAME], model params checked against every model used with it
    auto mats = top.table("materials", true);
    const auto mat_names = table_keys(root.get("materials"));
    if (mat_names.empty())
        mats.fail("", "at least one material is required, e.g. [materials.soil]");
    if (mat_names.size() > 250) mats.fail("", "at most 250 materials are supported");

    // stages first (they name models per material)
    const toml::node* stages_node = root.get("stages");
    top.accept("stages");
    if (!stages_node)
        top.fail("stages", "missing required array of tables [[stages]] (each with a duration)");
    const auto* stages_arr = stages_node->as_array();
    if (!stages_arr || stages_arr->empty() || !stages_arr->is_homogeneous(toml::node_type::table))
        top.fail("stages", "expected an array of tables [[stages]]");
    toml::array resolved_stages;
    for (std::size_t i = 0; i < stages_arr->size(); ++i) {
        toml::table out;
        TableReader r(stages_arr->get(i)->as_table(), "stages[" + std::to_string(i) + "]", &out,
                      source);
        StageCase s;
        s.name = r.string(string_param("name", "stage" + std::to_string(i + 1), {}, "stage name"));
        s.duration = r.real(positive("duration", "s", std::nullopt, "simulated time of the stage"));
        r.accept("damping");
        if (const auto* d = r.node("damping")) {
            if (auto str = d->value<std::string>()) {
                if (*str != "critical")
                    r.fail("damping", "\"" + *str + "\": expected a number (1/s) or \"critical\"");
                s.damping_critical = true;
                out.insert("damping", "critical");
            } else {
                s.damping = r.real(
                    real_param("damping", "1/s", 0.0,
                               "mass-proportional damping: a -= damping * v (quasi-static stages)")
                        .range(0, INFINITY));
            }
        } else {
            out.insert("damping", 0.0);
        }
        // Rayleigh damping, C = alpha_M M + beta_K K: a damping ratio at two frequencies, as
        // OpenSees (rayleigh) and FLAC users give it. Absent = off (nothing extra runs).
        r.accept("rayleigh");
        if (r.has("rayleigh")) {
            if (!r.node("rayleigh")->is_table())
                r.fail("rayleigh",
                       "expected a table, e.g. rayleigh = { ratio = 0.05, frequencies = [1.0, "
                       "5.0] } or { ratio = 0.05, frequencies = \"auto\" }");
            if (s.damping_critical)
                r.fail("rayleigh",
                       "damping = \"critical\" is for quasi-static stages; Rayleigh damping is "
                       "for dynamic ones: set one of them on this stage");
            auto ry = r.table("rayleigh");
            RayleighCase& rc = s.rayleigh;
            rc.on = true;
            rc.ratio = ry.real(
                real_param("ratio", "-", std::nullopt, "damping ratio xi at the two frequencies")
                    .range(0, 1, true, true));
            ry.accept("frequencies");
            const toml::node* fn = ry.node("frequencies");
            if (!fn || fn->value<std::string>()) {
                if (fn && *fn->value<std::string>() != "auto")
                    ry.fail("frequencies", "\"" + *fn->value<std::string>() +
                                               "\": expected [f_a, f_b] (Hz) or \"auto\"");
                rc.auto_frequencies = true;
                ry.string(string_param("frequencies", "auto", {"auto"},
                                       "\"auto\": f1 of the model and multiple * f1 (or give "
                                       "[f_a, f_b] in Hz)"));
                rc.multiple = ry.real(
                    real_param("multiple", "-", 3.0,
                               "frequencies = \"auto\": f_a = f1 of the model (seisph check's "
                               "T1), f_b = multiple * f1")
                        .range(1, 100, false, false));
            } else {
                if (ry.has("multiple"))
                    ry.fail("multiple",
                            "only with frequencies = \"auto\" (the frequencies are "
                            "given)");
                const auto f = ry.reals(reals_param(
                    "frequencies", "Hz", std::nullopt, 2,
                    "the two frequencies [f_a, f_b] at which the damping ratio is `ratio`"));
                if (!(f[0] > 0) || !std::isfinite(f[1]) || !(f[1] >= f[0]))
                    ry.fail("frequencies", "expected 0 < f_a <= f_b (Hz), got [" +
                                               format_value(f[0]) + ", " + format_value(f[1]) +
                                               "]");
                rc.f_a = f[0], rc.f_b = f[1];
            }
            rc.stiffness_elastic =
                ry.string(string_param(
                    "stiffness", "elastic", {"elastic", "total"},
                    "the strain rate the stiffness part beta_K K acts on: \"elastic\" (the "
                    "elastic part, C^-1 of the co-rotational stress rate, so plastic flow is not "
                    "resisted) or \"total\" (the whole strain rate D, as a linear model's)")) ==
                "elastic";
            ry.finish();
        }
        s.reset_displacement = r.boolean(bool_param(
            "reset_displacement", false, "measure displacement from the end of this stage"));
        // ground_motion = "NAME" ("" = none) or ["H", "V", ...]: the base moves with their sum.
        if (const toml::node* gm = r.node("ground_motion"); gm && gm->is_array()) {
            const auto v = std::get<std::vector<std::string>>(r.value(
                strings_param("ground_motion", std::nullopt, {},
                              "names of [ground_motions.NAME] tables shaking the base together")));
            if (v.empty()) r.fail("ground_motion", "an empty list: give \"\" for no shaking");
            for (std::size_t k = 0; k < v.size(); ++k) {
                if (v[k].empty())
                    r.fail("ground_motion", "entry " + std::to_string(k) + " is empty");
                if (std::find(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v[k]) !=
                    v.begin() + static_cast<std::ptrdiff_t>(k))
                    r.fail("ground_motion", "\"" + v[k] + "\" is listed twice");
            }
            s.ground_motions = v;
        } else {
            const std::string one = r.string(
                string_param("ground_motion", "", {},
                             "name of a [ground_motions.NAME] table shaking the base in this "
                             "stage, or a list of names whose sum does"));
            if (!one.empty()) s.ground_motions.push_back(one);
        }
        s.stop_at_rest = r.real(
            real_param("stop_at_rest", "-", 0.0,
                       "end the stage once the soil's kinetic energy stays below this fraction "
                       "of its stage peak for half a fundamental period (0 = off)")
                .range(0, 1, false, true));
        if (s.stop_at_rest > 0 && s.shaken())
            r.fail("stop_at_rest",
                   std::string("a stage with a ground motion (ground_motion = \"")
                       .append(s.motion_label())
                       .append("\") cannot stop at rest; set stop_at_rest = 0 on it"));
        auto models = r.table("models");
        for (const auto& m : table_keys(r.node("models"))) {
            if (std::find(mat_names.begin(), mat_names.end(), m) == mat_names.end()) {
                std::string msg = "no material named '" + m + "'";
                if (auto near = nearest_name(m, mat_names); !near.empty())
                    msg += " (did you mean '" + near + "'?)";
                models.fail(m, msg);
            }
            s.models[m] = models.string(
                string_param(m, std::nullopt, {}, "constitutive model of material " + m));
        }
        models.finish();
        r.finish();
        c.stages.push_back(std::move(s));
        resolved_stages.push_back(std::move(out));
    }
    resolved.insert("stages", std::move(resolved_stages));

    for (const auto& name : mat_names) {
        auto r = mats.table(name);
        MaterialCase m;
        m.name = name;
        m.model =
            r.string(string_param("model", std::nullopt, {}, "constitutive model (a plugin name)"));
        m.density = r.real(positive("density", "kg/m^3", std::nullopt, "mass density"));
        std::set<std::string> used{m.model};
        for (const auto& s : c.stages)
            if (auto it = s.models.find(name); it != s.models.end()) used.insert(it->second);
        for (const auto& model : used) {
            try {
                registry.load(model);
            } catch (const PluginError& e) {
                throw InputError(r.where("model") + ": " + r.key_path("model") + " = \"" + model +
                                 "\": " + e.what());
            }
            const auto& d = registry.describe(model);
            if (d.kind != PluginKind::constitutive)
                r.fail("model", "\"" + model + "\" is a " + plugin_kind_name(d.kind) +
                                    " plugin, not a constitutive model");
            m.params[model] = r.params(d.params);
        }
        // Obvious unit slips get a warning, not silence (issue 20): radians given where degrees
        // are asked, a modulus in the wrong unit, a density in g/cm^3.
        {
            auto warn = [&](const std::string& key, const std::string& what) {
                c.warnings.push_back(r.where(key) + ": " + r.key_path(key) + " " + what);
            };
            const ParamValues& pv = m.params[m.model];
            if (r.has("friction_angle") && pv.has("friction_angle")) {
                const double deg = pv.real("friction_angle") * 180.0 / std::numbers::pi;
                if (deg > 0 && deg < 1)
                    warn("friction_angle",
                         "= " + format_value(deg) +
                             " deg is below 1 degree: angles are in degrees (radians given? " +
                             format_value(deg) +
                             " rad = " + format_value(deg * 180.0 / std::numbers::pi) + " deg)");
            }
            if (r.has("young_modulus") && pv.has("young_modulus") &&
                pv.real("young_modulus") > 1e12)
                warn("young_modulus", "= " + format_value(pv.real("young_modulus")) +
                                          " Pa is above 1e12 Pa (steel is 2e11 Pa): moduli are in "
                                          "Pa (soils 1e6-1e9)");
            if (m.density < 100)
                warn("density", "= " + format_value(m.density) +
                                    " kg/m^3 is below 100 kg/m^3 (soils are 1200-2700, water "
                                    "1000): densities are in kg/m^3 (g/cm^3 given?)");
        }
        // Keys of other constitutive models are kept (with a warning) so that a case can swap
        // models by changing only `model`; any other unknown key is an error.
        std::vector<std::string> other;
        for (const auto& [k, node] : *root.get("materials")->as_table()->get(name)->as_table()) {
            const std::string key(k.str());
            bool known = key == "model" || key == "density";
            for (const auto& model : used)
                for (const auto& p : registry.describe(model).params)
                    known = known || p.name == key;
            if (known) continue;
            bool elsewhere = false;
            try {
                registry.load_all();
            } catch (const PluginError&) {
            }
            for (const auto* d : registry.loaded())
                if (d->kind == PluginKind::constitutive)
                    for (const auto& p : d->params) elsewhere = elsewhere || p.name == key;
            if (elsewhere) {
                other.push_back(key);
                c.warnings.push_back(r.where(key) + ": " + r.key_path(key) +
                                     " is not a parameter of " + m.model +
                                     " and is ignored (it belongs to another constitutive model)");
            }
        }
        r.finish(other);
        c.materials.push_back(std::move(m));
    }
    mats.finish(mat_names);

    // bodies
    {
        auto bodies = top.table("bodies", true);
        const auto names = table_keys(root.get("bodies"));
        if (names.empty()) bodies.fail("", "at least one body is required, e.g. [bodies.column]");
        for (const auto& name : names) {
            auto r = bodies.table(name);
            BodyCase b;
            b.name = name;
            b.material = r.string(string_param("material", std::nullopt, {}, "material name"));
            if (c.material_index(b.material) < 0) {
                std::string msg = "\"" + b.material + "\": no such material";
                if (auto near = nearest_name(b.material, mat_names); !near.empty())
                    msg += " (did you mean '" + near + "'?)";
                r.fail("material", msg);
            }
            const std::string shape = r.string(
                string_param("shape", "rectangle", {"rectangle", "polygon", "slope"}, "geometry"));
            if (kDim == 3 && shape != "rectangle")
                r.fail("shape", "\"" + shape +
                                    "\" is 2D only: 3D bodies are boxes for now (shape = "
                                    "\"rectangle\" with min and max of three numbers)");
            if (shape == "slope") {
                // A generated slope (issue 5): toe on the left, see seisph/geometry.hpp.
                const double H =
                    r.real(positive("height", "m", std::nullopt, "height of the slope face"));
                auto ang = real_param("angle", "deg", std::nullopt, "inclination of the face");
                ang.range(0, 90, true, true);
                const double beta = r.real(ang) * std::numbers::pi / 180.0;
                const double crest =
                    r.real(positive("crest_length", "m", 2.0 * H, "level ground behind the crest"));
                const double toe =
                    r.real(real_param("toe_length", "m", H, "level ground in front of the toe")
                               .range(0, INFINITY));
                const double base = r.real(
                    real_param("base_thickness", "m", 0.0, "soil layer under the whole model")
                        .range(0, INFINITY));
                const double x0 = r.real(real_param("x0", "m", 0.0, "x of the model's left edge"));
                b.polygon = slope_polygon(H, beta, crest, toe, base, x0);
                b.slope = SlopeShape{H, beta, crest, toe, base, x0};
            } else if (shape == "rectangle") {
                const Vec lo = r.vec(reals_param("min", "m", std::nullopt, kDim, "lower corner"));
                const Vec hi = r.vec(reals_param("max", "m", std::nullopt, kDim, "upper corner"));
                for (int d = 0; d < kDim; ++d)
                    if (!(hi[d] > lo[d])) r.fail("max", "must exceed min in every coordinate");
                if constexpr (kDim == 2)
                    b.polygon = {{lo[0], lo[1]}, {hi[0], lo[1]}, {hi[0], hi[1]}, {lo[0], hi[1]}};
                else  // a box: its eight corners (seisph/geometry.hpp)
                    for (int k = 0; k < 8; ++k) {
                        Vec v;
                        for (int d = 0; d < kDim; ++d) v[d] = (k >> d) & 1 ? hi[d] : lo[d];
                        b.polygon.push_back(v);
                    }
            } else {
                b.polygon = read_polygon(r, "vertices");
                // read_polygon checks the vertices itself: write them into the resolved case too,
                // or its resolved.toml would not run again.
                toml::array vertices;
                for (const auto& p : b.polygon) {
                    toml::array v;
                    for (int d = 0; d < kDim; ++d) v.push_back(p[d]);
                    vertices.push_back(std::move(v));
                }
                resolved["bodies"][name].as_table()->insert_or_assign("vertices",
                                                                      std::move(vertices));
            }
            // A bound on the lattice before anything is generated: an enormous body (or a tiny
            // spacing) would otherwise exhaust memory, or overflow the integer lattice indices.
            double points = 1, reach = 0;
            for (int d = 0; d < kDim; ++d) {
                double lo = INFINITY, hi = -INFINITY;
                for (const auto& p : b.polygon) lo = std::min(lo, p[d]), hi = std::max(hi, p[d]);
                points *= std::ceil((hi - lo) / c.dx) + 1;
                reach = std::max({reach, std::abs(lo), std::abs(hi)});
            }
            if (!(points <= 1e9) || !(reach / c.dx <= 1e15))
                r.fail(shape == "rectangle" ? "max" : "vertices",
                       "the body spans about " + format_value(ParamValue(std::floor(points))) +
                           " lattice points at discretisation.spacing = " +
                           format_value(ParamValue(c.dx)) +
                           " m; at most 1e9, within 1e15 spacings of the origin, fit in memory and "
                           "in the "
                           "lattice indices: enlarge the spacing or shrink or move the body");
            b.velocity = r.vec(reals_param("velocity", "m/s", std::vector<double>(kDim, 0.0), kDim,
                                           "initial velocity"));
            r.finish();
            c.bodies.push_back(std::move(b));
        }
        bodies.finish(names);
    }

    // boundaries: [boundaries.NAME] type = plugin
    {
        auto bnds = top.table("boundaries");
        const auto names = table_keys(root.get("boundaries"));
        for (const auto& name : names) {
            auto r = bnds.table(name);
            BoundaryCase b;
            b.name = name;
            b.type = r.string(string_param("type", std::nullopt, {}, "boundary plugin name"));
            try {
                registry.load(b.type);
            } catch (const PluginError& e) {
                throw InputError(r.where("type") + ": " + r.key_path("type") + " = \"" + b.type +
                                 "\": " + e.what());
            }
            const auto& d = registry.describe(b.type);
            if (d.kind != PluginKind::boundary)
                r.fail("type", "\"" + b.type + "\" is a " + plugin_kind_name(d.kind) +
                                   " plugin, not a boundary");
            b.params = r.params(d.params);
            r.finish();
            c.boundaries.push_back(std::move(b));
        }
        bnds.finish(names);
    }

    // ground motions: [ground_motions.NAME] type = plugin
    {
        auto gms = top.table("ground_motions");
        const auto names = table_keys(root.get("ground_motions"));
        for (const auto& name : names) {
            auto r = gms.table(name);
            GroundMotionCase g;
            g.name = name;
            g.type = r.string(string_param("type", std::nullopt, {}, "ground-motion plugin name"));
            try {
                registry.load(g.type);
            } catch (const PluginError& e) {
                throw InputError(r.where("type") + ": " + r.key_path("type") + " = \"" + g.type +
                                 "\": " + e.what());
            }
            const auto& d = registry.describe(g.type);
            if (d.kind != PluginKind::ground_motion)
                r.fail("type", "\"" + g.type + "\" is a " + plugin_kind_name(d.kind) +
                                   " plugin, not a ground motion");
            g.params = r.params(d.params);
            r.finish();
            c.ground_motions.push_back(std::move(g));
        }
        gms.finish(names);
        for (std::size_t i = 0; i < c.stages.size(); ++i)
            for (const std::string& gm : c.stages[i].ground_motions) {
                if (std::find(names.begin(), names.end(), gm) != names.end()) continue;
                std::string msg = source + ": stages[" + std::to_string(i) +
                                  "].ground_motion = \"" + gm + "\": no [ground_motions." + gm +
                                  "] table";
                if (auto near = nearest_name(gm, names); !near.empty())
                    msg += " (did you mean '" + near + "'?)";
                throw InputError(msg);
            }
    }

    // numerical stabilisation
    {
        auto r = top.table("stabilisation");
        auto& st = c.stabilisation;
        const std::string as =
            r.string(string_param("artificial_stress", "auto", {"auto", "on", "off"},
                                  "Monaghan/Gray artificial stress against the tensile instability "
                                  "(auto: on when a model declares tension)"));
        st.artificial_stress = as == "on" ? Switch::on : as == "off" ? Switch::off : Switch::automatic;
        st.as_epsilon = r.real(
            real_param("artificial_stress_epsilon", "-", 0.3, "epsilon of the artificial stress")
                .range(0, 1));
        st.as_n = r.real(real_param("artificial_stress_n", "-", 0.0,
                                    "exponent n of f = W(r)/W(dx); 0 = W(0)/W(dx)")
                             .range(0, 10));
        const std::string form = r.string(
            string_param("artificial_stress_form", "gray", {"gray", "consistent"},
                         "gray: f^n (R_i + R_j) (Gray et al. 2001), which also softens a smoothly "
                         "stressed body in tension by epsilon kappa; consistent: (f^n - kappa) "
                         "(R_i + R_j), no force from a linear stress field"));
        st.as_form = form == "consistent" ? ArtificialStressForm::consistent : ArtificialStressForm::gray;
        const std::string reg = r.string(
            string_param("stress_regularisation", "auto", {"auto", "mls", "shepard", "off"},
                         "stress filter every regularisation_every steps (auto: MLS when a "
                         "model declares plastic flow)"));
        st.regularisation = reg == "mls"       ? Regularisation::mls
                            : reg == "shepard" ? Regularisation::shepard
                            : reg == "off"     ? Regularisation::off
                                               : Regularisation::automatic;
        st.regularisation_every = static_cast<int>(
            r.integer(int_param("regularisation_every", 40, "steps between stress regularisations")
                          .range(1, 100000)));
        st.xsph = r.real(
            real_param("xsph", "-", 0.0, "XSPH velocity smoothing epsilon (0 = off)").range(0, 1));
        r.finish();
    }

    // stage model names must be constitutive plugins (loaded above through the materials)
    for (std::size_t i = 0; i < c.stages.size(); ++i)
        for (const auto& [mat, model] : c.stages[i].models)
            if (registry.describe(model).kind != PluginKind::constitutive)
                throw InputError(source + ": stages[" + std::to_string(i) + "].models." + mat +
                                 " = \"" + model + "\": not a constitutive model");

    // initial conditions
    {
        auto r = top.table("initial");
        c.initial.stress =
            r.string(string_param("stress", "zero", {"zero", "k0"},
                                  "initial stress: zero, or geostatic with sigma_h = K0 sigma_v"));
        if (r.has("k0"))
            c.initial.k0 =
                r.real(real_param("k0", "-", std::nullopt, "K0 (default nu/(1-nu))").range(0, 10));
        else
            r.accept("k0");
        if (r.has("velocity_pulse")) {
            auto p = r.table("velocity_pulse");
            c.initial.pulse = true;
            const std::string axis = p.string(
                string_param("axis", "x", {"x", "y", "z"}, "direction the pulse varies along"));
            c.initial.pulse_axis = axis[0] - 'x';
            if (c.initial.pulse_axis >= kDim)
                p.fail("axis", "\"" + axis + "\": no such axis in this dimension");
            const std::string comp = p.string(string_param(
                "component", axis, {"x", "y", "z"},
                "velocity component (default the axis: a P wave; across it: an S wave)"));
            c.initial.pulse_component = comp[0] - 'x';
            if (c.initial.pulse_component >= kDim)
                p.fail("component", "\"" + comp + "\": no such axis in this dimension");
            c.initial.pulse_centre =
                p.real(real_param("centre", "m", std::nullopt, "centre of the Gaussian pulse"));
            c.initial.pulse_width =
                p.real(positive("width", "m", std::nullopt, "standard deviation of the pulse"));
            c.initial.pulse_amplitude =
                p.real(real_param("amplitude", "m/s", std::nullopt, "peak velocity"));
            p.finish();
        } else {
            r.accept("velocity_pulse");
        }
        if (r.has("cantilever_mode")) {
            auto p = r.table("cantilever_mode");
            c.initial.cantilever = true;
            c.initial.cantilever_clamp_x =
                p.real(real_param("clamp_x", "m", 0.0, "x of the clamped end"));
            c.initial.cantilever_length =
                p.real(positive("length", "m", std::nullopt, "free length L"));
            c.initial.cantilever_amplitude =
                p.real(real_param("amplitude", "m/s", std::nullopt, "V_f c_0 (Gray et al. 2001)"));
            p.finish();
        } else {
            r.accept("cantilever_mode");
        }
        r.finish();
    }

    // monitors: [monitors.NAME] position = [x, y]
    {
        auto mons = top.table("monitors");
        const auto names = table_keys(root.get("monitors"));
        for (const auto& name : names) {
            auto r = mons.table(name);
            c.monitors.push_back(
                {name, r.vec(reals_param("position", "m", std::nullopt, kDim, "monitor point"))});
            r.finish();
        }
        mons.finish(names);
    }

    // output
    {
        auto r = top.table("output");
        c.output.snapshot_interval =
            r.real(real_param("snapshot_interval", "s", 0.0,
                              "simulated time between VTK snapshots (0 = final only)")
                       .range(0, INFINITY));
        c.output.monitor_interval =
            r.real(real_param("monitor_interval", "s", 1e-3,
                              "simulated time between monitor samples (0 = every step)")
                       .range(0, INFINITY));
        c.output.png_field =
            r.string(string_param("png_field", "displacement",
                                  {"displacement", "ux", "uy", "vx", "vy", "speed", "density",
                                   "sxx", "syy", "szz", "sxy", "pressure", "eps_p"},
                                  "field that colours the final-state picture"));
        c.output.particles_csv =
            r.boolean(bool_param("particles_csv", true, "write particles/final.csv"));
        c.output.checkpoint_interval =
            r.real(real_param("checkpoint_interval", "s", 0.0,
                              "simulated time between checkpoints (RUN_DIR/checkpoint.bin, "
                              "for seisph run --resume); 0 = off")
                       .range(0, INFINITY));
        c.output.checkpoint_wall_s =
            r.real(real_param("checkpoint_wall_s", "s", 0.0,
                              "wall-clock time between checkpoints; 0 = off")
                       .range(0, INFINITY));
        r.finish();
    }

    // verification
    {
        auto r = top.table("verification");
        c.verification.kind =
            r.string(string_param("kind", "none",
                                  {"none", "geostatic", "p_wave", "s_wave", "cantilever_period",
                                   "harmonic_amplification", "resonance"},
                                  "closed-form check run after the case"));
        c.verification.tolerance =
            r.real(real_param("tolerance", "-", 0.02, "relative error allowed").range(0, 1, true));
        auto check_monitors = [&] {
            for (const auto& n : c.verification.monitors) {
                bool found = false;
                for (const auto& mo : c.monitors) found = found || mo.name == n;
                if (!found)
                    r.fail("monitors",
                           "\"" + n + "\" is not a monitor of this case ([monitors." + n + "])");
            }
        };
        if (c.verification.kind == "p_wave" || c.verification.kind == "s_wave") {
            auto m = r.value(
                strings_param("monitors", std::nullopt, {}, "two monitors along the wave path"));
            c.verification.monitors = std::get<std::vector<std::string>>(m);
            if (c.verification.monitors.size() != 2)
                r.fail("monitors", "expected exactly two monitor names");
            check_monitors();
        } else if (c.verification.kind == "harmonic_amplification") {
            auto m =
                r.value(strings_param("monitors", std::nullopt, {}, "the monitor at the surface"));
            c.verification.monitors = std::get<std::vector<std::string>>(m);
            if (c.verification.monitors.size() != 1)
                r.fail("monitors", "expected one monitor name");
            check_monitors();
            bool harmonic = false, used = false;
            for (const auto& g : c.ground_motions) {
                harmonic = harmonic || g.type == "harmonic";
                for (const auto& st : c.stages)
                    used = used || (g.type == "harmonic" &&
                                    std::find(st.ground_motions.begin(), st.ground_motions.end(),
                                              g.name) != st.ground_motions.end());
            }
            if (!harmonic)
                r.fail("kind", "\"harmonic_amplification\" needs a harmonic ground motion");
            if (!used)  // the base would never move: a ratio of 0/0
                r.fail("kind",
                       "\"harmonic_amplification\" needs a stage that shakes the base with the "
                       "harmonic ground motion (set stages[i].ground_motion to it)");
        } else if (c.verification.kind == "resonance") {
            auto m =
                r.value(strings_param("monitors", std::nullopt, {}, "the monitor at the surface"));
            c.verification.monitors = std::get<std::vector<std::string>>(m);
            if (c.verification.monitors.size() != 1)
                r.fail("monitors", "expected one monitor name");
            check_monitors();
            bool shaken = false;
            for (const auto& st : c.stages) shaken = shaken || st.shaken();
            if (!shaken) r.fail("kind", "\"resonance\" needs a stage with a ground motion");
        } else if (c.verification.kind == "cantilever_period") {
            auto m =
                r.value(strings_param("monitors", std::nullopt, {}, "the monitor at the free end"));
            c.verification.monitors = std::get<std::vector<std::string>>(m);
            if (c.verification.monitors.size() != 1)
                r.fail("monitors", "expected one monitor name");
            if (!c.initial.cantilever)
                r.fail("kind", "\"cantilever_period\" needs [initial.cantilever_mode]");
            check_monitors();
        } else {
            r.accept("monitors");
        }
        if (c.verification.kind == "harmonic_amplification" || c.verification.kind == "resonance") {
            const bool freq = c.verification.kind == "resonance";
            c.verification.window =
                r.reals(reals_param("window", freq ? "Hz" : "s", std::nullopt, 2,
                                    freq ? "frequency band [f0, f1] searched for the peak"
                                         : "time window [t0, t1] of the steady-state response"));
            if (!(c.verification.window[1] > c.verification.window[0]))
                r.fail("window", "the second value must exceed the first");
            if (!(c.verification.window[0] >= 0))
                r.fail("window", freq ? "frequencies must be >= 0 Hz" : "times must be >= 0 s");
            // A time window the run never reaches would be evaluated on no samples (-nan).
            double end = 0;
            for (const auto& st : c.stages) end += st.duration;
            // A band above the monitors' Nyquist frequency holds only aliases.
            if (freq && c.output.monitor_interval > 0 &&
                c.verification.window[1] > 0.5 / c.output.monitor_interval)
                r.fail("window", "[" + format_value(ParamValue(c.verification.window[0])) + ", " +
                                     format_value(ParamValue(c.verification.window[1])) +
                                     "] Hz reaches above " +
                                     format_value(ParamValue(0.5 / c.output.monitor_interval)) +
                                     " Hz, the Nyquist frequency of the monitor samples "
                                     "(output.monitor_interval = " +
                                     format_value(ParamValue(c.output.monitor_interval)) +
                                     " s); lower the band or the interval");
            if (!freq && !(c.verification.window[1] <= end * (1 + 1e-12)))
                r.fail("window", "[" + format_value(ParamValue(c.verification.window[0])) + ", " +
                                     format_value(ParamValue(c.verification.window[1])) +
                                     "] s ends after the run, which ends at t = " +
                                     format_value(ParamValue(end)) +
                                     " s (the sum of the stage durations); the window must lie "
                                     "inside [0, " +
                                     format_value(ParamValue(end)) + "] s");
        } else {
            r.accept("window");
        }
        c.verification.surface_margin_h =
            r.real(real_param("surface_margin", "h", 2.0,
                              "geostatic: interior = farther than this many h from a surface")
                       .range(0, 20));
        c.verification.surface_tolerance = r.real(
            real_param("surface_tolerance", "", 0.05,
                       "geostatic: relative L2 error allowed within the margin of the base, its "
                       "corners and the side walls (VERIFICATION.md A.1: 5 %)")
                .range(0, 1));
        r.finish();
    }

    // post-processing
    {
        auto r = top.table("post");
        c.post.failure_angle = r.boolean(bool_param(
            "failure_angle", false, "report the angle of the line between moved and static soil"));
        c.post.moved_threshold =
            r.real(real_param("moved_threshold", "m", 0.0,
                              "displacement that counts as moved (0 = one spacing)")
                       .range(0, INFINITY));
        c.post.runout_origin =
            r.real(real_param("runout_origin", "m", 0.0, "x from which runout_m is measured"));
        {
            auto th = reals_param(
                "front_thickness", "m", std::vector<double>{}, -1,
                "deposit thicknesses at which front_at_thickness_m reports the deposit's "
                "front (the thickness is the soil area per unit length in bins of "
                "front_bin); runout_m is the end of the coherent mass, whose thickness "
                "scales with the spacing");
            th.range(0, INFINITY, true);
            c.post.front_thickness = r.reals(th);
        }
        c.post.front_bin = r.real(
            real_param("front_bin", "m", 0.0, "bin width of front_at_thickness_m (0 = 4 spacings)")
                .range(0, INFINITY));
        if (r.has("primary_slip")) {
            // The primary slip surface: the boundary between moving and resting soil at a
            // stated time, by the speed relative to the soil's peak speed then.
            auto ps = r.table("primary_slip");
            c.post.primary_slip_time =
                ps.real(positive("time", "s", std::nullopt,
                                 "time at which the line between moving and resting soil is "
                                 "read (the first monitor sample at or after it)"));
            double end = 0;
            for (const auto& st : c.stages) end += st.duration;
            if (c.post.primary_slip_time > end)
                ps.fail("time", format_value(ParamValue(c.post.primary_slip_time)) +
                                    " s is after the run's end at " +
                                    format_value(ParamValue(end)) + " s");
            auto th = reals_param("thresholds", "-", std::vector<double>{0.05, 0.1, 0.2}, -1,
                                  "speeds, as fractions of the soil's peak speed at that time, "
                                  "above which soil counts as moving; one angle each");
            th.range(0, 1, true, true);
            c.post.primary_slip_thresholds = ps.reals(th);
            if (c.post.primary_slip_thresholds.empty())
                ps.fail("thresholds", "at least one threshold is needed");
            ps.finish();
        } else {
            r.accept("primary_slip");
        }
        {
            auto th = reals_param("thresholds", "m", std::vector<double>{0.1, 0.2, 0.3, 0.4}, -1,
                                  "displacement thresholds of the sliding volume");
            th.range(0, INFINITY, true);
            c.post.thresholds = r.reals(th);
        }
        c.post.pga_lowpass_hz =
            r.real(real_param("pga_lowpass_hz", "Hz", 50.0,
                              "monitor PGA is read from monitor velocities low-passed at this "
                              "frequency, as an accelerometer would, or at Vs / (10 dx) where "
                              "that is lower (0 = only the latter)")
                       .range(0, INFINITY));
        c.post.slip_threshold =
            r.real(real_param("slip_threshold", "m", 0.2,
                              "the slip surface by displacement bounds the soil moved more "
                              "than this (also the sliding-mass picture)")
                       .range(0, INFINITY, true));
        c.post.slip_strain =
            r.real(real_param("slip_strain", "-", 0.0,
                              "shear strain bounding the sheared region of the slip surface by "
                              "strain (0 = half the 99th percentile over the soil)")
                       .range(0, INFINITY));
        c.post.seismic_coefficient =
            r.real(real_param("seismic_coefficient", "-", 0.0,
                              "horizontal seismic coefficient k_h of the pseudo-static "
                              "Bishop factor of safety (0 = skip)")
                       .range(0, 2, false, true));
        c.post.magnitude =
            r.real(real_param("magnitude", "-", 0.0,
                              "moment magnitude of the event, for the Bray & Travasarou (2007) "
                              "displacement predictor (0 = not given: that predictor is left out)")
                       .range(0, 10));
        // Published PGA amplifications at monitors (e.g. a paper's figure), reported beside the
        // run's with the difference per monitor.
        {
            std::vector<std::string> mon_names;
            for (const auto& mc : c.monitors) mon_names.push_back(mc.name);
            auto ref = r.table("pga_amplification_reference");
            for (const auto& name : table_keys(r.node("pga_amplification_reference"))) {
                if (std::find(mon_names.begin(), mon_names.end(), name) == mon_names.end()) {
                    std::string msg = "no monitor named '" + name + "'";
                    if (auto near = nearest_name(name, mon_names); !near.empty())
                        msg += " (did you mean '" + near + "'?)";
                    ref.fail(name, msg);
                }
                c.post.pga_reference[name] = ref.real(
                    real_param(name, "-", std::nullopt, "published PGA amplification at " + name)
                        .range(0, INFINITY, true));
            }
            ref.finish();
        }
        c.post.pga_reference_source = r.string(
            string_param("pga_amplification_reference_source", "", {},
                         "where pga_amplification_reference comes from (shown in report.md)"));
        r.finish();
    }

    // domain: soil leaving it ends the run (status left_domain, or unstable in a blow-up)
    {
        auto r = top.table("domain");
        Vec lo, hi;
        lo.fill(INFINITY), hi.fill(-INFINITY);
        for (const auto& b : c.bodies)
            for (const auto& p : b.polygon)
                for (int d = 0; d < kDim; ++d)
                    lo[d] = std::min(lo[d], p[d]), hi[d] = std::max(hi[d], p[d]);
        Vec dlo, dhi;
        for (int d = 0; d < kDim; ++d) {
            const double ext = std::max(hi[d] - lo[d], 1.0);
            dlo[d] = lo[d] - 2 * ext, dhi[d] = hi[d] + 2 * ext;
        }
        c.domain_lo = r.vec(reals_param("min", "m", std::vector<double>(dlo.begin(), dlo.end()),
                                        kDim, "lower corner of the allowed region"));
        c.domain_hi = r.vec(reals_param("max", "m", std::vector<double>(dhi.begin(), dhi.end()),
                                        kDim, "upper corner of the allowed region"));
        for (int d = 0; d < kDim; ++d)
            if (!(c.domain_hi[d] > c.domain_lo[d])) r.fail("max", "must exceed domain.min");
        // A body reaching outside would "leave the domain" at step 0: an input error.
        for (const auto& b : c.bodies)
            for (const auto& p : b.polygon)
                for (int d = 0; d < kDim; ++d)
                    if (p[d] < c.domain_lo[d] || p[d] > c.domain_hi[d])
                        r.fail(p[d] < c.domain_lo[d] ? "min" : "max",
                               domain_miss(b.name, p, c.domain_lo, c.domain_hi));
        r.finish();
    }
    top.finish();

    std::ostringstream os;
    os << "# resolved by seisph from " << source << ": every default filled in\n"
       << resolved << "\n";
    c.resolved_toml = shortest_floats(os.str());
    return c;
}

Case load_case(const std::filesystem::path& file, const std::vector<Override>& overrides,
               Registry& registry) {
    std::error_code ec;
    if (std::filesystem::is_directory(file, ec))
        throw InputError(file.string() + ": is a directory, not a case file (give its .toml file)");
    if (std::filesystem::exists(file, ec) && !std::filesystem::is_regular_file(file, ec))
        throw InputError(file.string() +
                         ": not a regular file (a device, FIFO or socket), not a case file");
    std::ifstream in(file);
    if (!in) throw InputError(file.string() + ": cannot open the case file");
    std::stringstream ss;
    ss << in.rdbuf();
    return parse_case(ss.str(), file.string(), overrides, registry);
}

}  // namespace seisph
