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
#include "seisph/schema.hpp"

namespace seisph {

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

// ---- the core's own keys: declared in schema.cpp, read here ------------------------------

using schema::key;

/// A declared key with a default that depends on the case (schema::Key::default_text).
ParamSpec with_default(ParamSpec s, ParamValue v) {
    s.fallback = std::move(v);
    return s;
}

/// The plain sections: a loop over their declarations.
ParamValues read_section(TableReader& r, std::string_view section) {
    return r.params(schema::section_specs(section));
}

void read_discretisation(TableReader r, Case& c) {
    const ParamValues v = read_section(r, "discretisation");
    c.dx = v.real("spacing");
    c.h_factor = v.real("h_factor");
    c.kernel = kernel_from_name(v.string("kernel"));
    c.skin_factor = v.real("skin");
    c.gradient_correction = v.boolean("gradient_correction");
    c.momentum_correction = v.boolean("momentum_correction");
    c.second_order_correction = v.boolean("second_order_correction");
    c.jitter = v.real("jitter");
    c.jitter_seed = v.integer("jitter_seed");
    if (c.momentum_correction && !c.gradient_correction)
        c.warnings.push_back(
            r.where("momentum_correction") + ": " + r.key_path("momentum_correction") +
            " = true with " + r.key_path("gradient_correction") +
            " = false: the corrected momentum term is the adjoint of the corrected velocity "
            "gradient only, so with the plain gradient the forces' power is not the stress "
            "power at free surfaces; set both to true (or both to false, the paper's plain SPH)");
    if (c.second_order_correction && !c.momentum_correction)
        r.fail("second_order_correction", "true needs " + r.key_path("momentum_correction") +
                                              " = true: its adjoint, which keeps the stiffness "
                                              "symmetric, is part of the corrected momentum term");
    r.finish();
}

void read_physics(TableReader r, Case& c) {
    c.gravity = r.vec(key("physics", "gravity"));
    auto av = r.table("artificial_viscosity");
    const ParamValues v = read_section(av, "physics.artificial_viscosity");
    c.av_alpha = v.real("alpha");
    c.av_beta = v.real("beta");
    av.finish();
    r.finish();
}

void read_time(TableReader r, Case& c) {
    c.cfl = r.real(key("time", "cfl"));
    c.force_cfl = r.real(key("time", "force_cfl"));
    if (r.has("dt"))
        c.fixed_dt = r.real(key("time", "dt"));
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
/// A table of plugin instances, [SECTION.NAME] type = "<plugin>" and the plugin's parameters.
struct PluginTable {
    std::string name, type;
    ParamValues params;
};
std::vector<PluginTable> read_plugin_tables(TableReader& top, const toml::table& root,
                                            const std::string& section, PluginKind kind,
                                            Registry& registry, const std::string& what) {
    auto all = top.table(section);
    const auto names = table_keys(root.get(section));
    std::vector<PluginTable> out;
    for (const auto& name : names) {
        auto r = all.table(name);
        PluginTable t;
        t.name = name;
        t.type = r.string(key(section + ".NAME", "type"));
        try {
            registry.load(t.type);
        } catch (const PluginError& e) {
            throw InputError(r.where("type") + ": " + r.key_path("type") + " = \"" + t.type +
                             "\": " + e.what());
        }
        const auto& d = registry.describe(t.type);
        if (d.kind != kind)
            r.fail("type",
                   "\"" + t.type + "\" is a " + plugin_kind_name(d.kind) + " plugin, not " + what);
        t.params = r.params(d.params);
        r.finish();
        out.push_back(std::move(t));
    }
    all.finish(names);
    return out;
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
        const auto dim = r.integer(key("case", "dimension"));
        if (dim != kDim)
            throw DimensionError(static_cast<int>(dim),
                                 source + ": case.dimension = " + std::to_string(dim) +
                                     ": the case is " + std::to_string(dim) +
                                     "D and this seisph core is " + std::to_string(kDim) +
                                     "D (seisph runs a case in the core of its [case] dimension)");
        std::string stem = std::filesystem::path(source).stem().string();
        c.name = r.string(with_default(key("case", "name"), stem.empty() ? "case" : stem));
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
        r.string(key("case", "description"));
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
        s.name = r.string(with_default(key("stages[i]", "name"), "stage" + std::to_string(i + 1)));
        s.duration = r.real(key("stages[i]", "duration"));
        r.accept("damping");
        if (const auto* d = r.node("damping")) {
            if (auto str = d->value<std::string>()) {
                if (*str != key("stages[i]", "damping", "a word").choices.at(0))
                    r.fail("damping", "\"" + *str + "\": expected a number (1/s) or \"critical\"");
                s.damping_critical = true;
                out.insert("damping", "critical");
            } else {
                s.damping = r.real(key("stages[i]", "damping", "a number"));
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
            rc.ratio = ry.real(key("stages[i].rayleigh", "ratio"));
            ry.accept("frequencies");
            const toml::node* fn = ry.node("frequencies");
            if (!fn || fn->value<std::string>()) {
                if (fn && *fn->value<std::string>() != "auto")
                    ry.fail("frequencies", "\"" + *fn->value<std::string>() +
                                               "\": expected [f_a, f_b] (Hz) or \"auto\"");
                rc.auto_frequencies = true;
                ry.string(key("stages[i].rayleigh", "frequencies", "a word"));
                rc.multiple =
                    ry.real(key("stages[i].rayleigh", "multiple", "frequencies = \"auto\""));
            } else {
                if (ry.has("multiple"))
                    ry.fail("multiple",
                            "only with frequencies = \"auto\" (the frequencies are "
                            "given)");
                const auto f = ry.reals(key("stages[i].rayleigh", "frequencies", "a list"));
                if (!(f[0] > 0) || !std::isfinite(f[1]) || !(f[1] >= f[0]))
                    ry.fail("frequencies", "expected 0 < f_a <= f_b (Hz), got [" +
                                               format_value(f[0]) + ", " + format_value(f[1]) +
                                               "]");
                rc.f_a = f[0], rc.f_b = f[1];
            }
            rc.stiffness_elastic = ry.string(key("stages[i].rayleigh", "stiffness")) == "elastic";
            ry.finish();
        }
        s.reset_displacement = r.boolean(key("stages[i]", "reset_displacement"));
        // ground_motion = "NAME" ("" = none) or ["H", "V", ...]: the base moves with their sum.
        if (const toml::node* gm = r.node("ground_motion"); gm && gm->is_array()) {
            const auto v = std::get<std::vector<std::string>>(
                r.value(key("stages[i]", "ground_motion", "a list")));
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
            const std::string one = r.string(key("stages[i]", "ground_motion", "a name"));
            if (!one.empty()) s.ground_motions.push_back(one);
        }
        s.stop_at_rest = r.real(key("stages[i]", "stop_at_rest"));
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
        m.model = r.string(key("materials.NAME", "model"));
        m.density = r.real(key("materials.NAME", "density"));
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
            b.material = r.string(key("bodies.NAME", "material"));
            if (c.material_index(b.material) < 0) {
                std::string msg = "\"" + b.material + "\": no such material";
                if (auto near = nearest_name(b.material, mat_names); !near.empty())
                    msg += " (did you mean '" + near + "'?)";
                r.fail("material", msg);
            }
            const std::string shape = r.string(key("bodies.NAME", "shape"));
            if (kDim == 3 && shape != "rectangle")
                r.fail("shape", "\"" + shape +
                                    "\" is 2D only: 3D bodies are boxes for now (shape = "
                                    "\"rectangle\" with min and max of three numbers)");
            if (shape == "slope") {
                // A generated slope (issue 5): toe on the left, see seisph/geometry.hpp.
                const std::string_view slope = "shape = \"slope\"";
                const double H = r.real(key("bodies.NAME", "height", slope));
                const double beta =
                    r.real(key("bodies.NAME", "angle", slope)) * std::numbers::pi / 180.0;
                const double crest =
                    r.real(with_default(key("bodies.NAME", "crest_length", slope), 2.0 * H));
                const double toe = r.real(with_default(key("bodies.NAME", "toe_length", slope), H));
                const double base = r.real(key("bodies.NAME", "base_thickness", slope));
                const double x0 = r.real(key("bodies.NAME", "x0", slope));
                b.polygon = slope_polygon(H, beta, crest, toe, base, x0);
                b.slope = SlopeShape{H, beta, crest, toe, base, x0};
            } else if (shape == "rectangle") {
                const Vec lo = r.vec(key("bodies.NAME", "min", "shape = \"rectangle\""));
                const Vec hi = r.vec(key("bodies.NAME", "max", "shape = \"rectangle\""));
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
            b.velocity = r.vec(key("bodies.NAME", "velocity"));
            r.finish();
            c.bodies.push_back(std::move(b));
        }
        bodies.finish(names);
    }

    // boundaries and ground motions: [boundaries.NAME] / [ground_motions.NAME] type = plugin
    for (auto& b :
         read_plugin_tables(top, root, "boundaries", PluginKind::boundary, registry, "a boundary"))
        c.boundaries.push_back({b.name, b.type, std::move(b.params)});
    {
        const auto named = read_plugin_tables(
            top, root, "ground_motions", PluginKind::ground_motion, registry, "a ground motion");
        std::vector<std::string> names;
        for (auto& g : named) {
            names.push_back(g.name);
            c.ground_motions.push_back({g.name, g.type, std::move(g.params)});
        }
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
        const ParamValues v = read_section(r, "stabilisation");
        auto& st = c.stabilisation;
        const std::string& as = v.string("artificial_stress");
        st.artificial_stress = as == "on"    ? Switch::on
                               : as == "off" ? Switch::off
                                             : Switch::automatic;
        st.as_epsilon = v.real("artificial_stress_epsilon");
        st.as_n = v.real("artificial_stress_n");
        st.as_form = v.string("artificial_stress_form") == "consistent"
                         ? ArtificialStressForm::consistent
                         : ArtificialStressForm::gray;
        const std::string& reg = v.string("stress_regularisation");
        st.regularisation = reg == "mls"       ? Regularisation::mls
                            : reg == "shepard" ? Regularisation::shepard
                            : reg == "off"     ? Regularisation::off
                                               : Regularisation::automatic;
        st.regularisation_every = static_cast<int>(v.integer("regularisation_every"));
        st.xsph = v.real("xsph");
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
        c.initial.stress = r.string(key("initial", "stress"));
        if (r.has("k0"))
            c.initial.k0 = r.real(key("initial", "k0"));
        else
            r.accept("k0");
        if (r.has("velocity_pulse")) {
            auto p = r.table("velocity_pulse");
            c.initial.pulse = true;
            const std::string axis = p.string(key("initial.velocity_pulse", "axis"));
            c.initial.pulse_axis = axis[0] - 'x';
            if (c.initial.pulse_axis >= kDim)
                p.fail("axis", "\"" + axis + "\": no such axis in this dimension");
            const std::string comp =
                p.string(with_default(key("initial.velocity_pulse", "component"), axis));
            c.initial.pulse_component = comp[0] - 'x';
            if (c.initial.pulse_component >= kDim)
                p.fail("component", "\"" + comp + "\": no such axis in this dimension");
            c.initial.pulse_centre = p.real(key("initial.velocity_pulse", "centre"));
            c.initial.pulse_width = p.real(key("initial.velocity_pulse", "width"));
            c.initial.pulse_amplitude = p.real(key("initial.velocity_pulse", "amplitude"));
            p.finish();
        } else {
            r.accept("velocity_pulse");
        }
        if (r.has("cantilever_mode")) {
            auto p = r.table("cantilever_mode");
            c.initial.cantilever = true;
            const ParamValues v = read_section(p, "initial.cantilever_mode");
            c.initial.cantilever_clamp_x = v.real("clamp_x");
            c.initial.cantilever_length = v.real("length");
            c.initial.cantilever_amplitude = v.real("amplitude");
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
            c.monitors.push_back({name, r.vec(key("monitors.NAME", "position"))});
            r.finish();
        }
        mons.finish(names);
    }

    // output
    {
        auto r = top.table("output");
        const ParamValues v = read_section(r, "output");
        c.output.snapshot_interval = v.real("snapshot_interval");
        c.output.monitor_interval = v.real("monitor_interval");
        c.output.png_field = v.string("png_field");
        c.output.particles_csv = v.boolean("particles_csv");
        c.output.checkpoint_interval = v.real("checkpoint_interval");
        c.output.checkpoint_wall_s = v.real("checkpoint_wall_s");
        r.finish();
    }

    // verification
    {
        auto r = top.table("verification");
        c.verification.kind = r.string(key("verification", "kind"));
        c.verification.tolerance = r.real(key("verification", "tolerance"));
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
            auto m = r.value(key("verification", "monitors", "kind = \"p_wave\" or \"s_wave\""));
            c.verification.monitors = std::get<std::vector<std::string>>(m);
            if (c.verification.monitors.size() != 2)
                r.fail("monitors", "expected exactly two monitor names");
            check_monitors();
        } else if (c.verification.kind == "harmonic_amplification") {
            auto m = r.value(key("verification", "monitors",
                                 "kind = \"harmonic_amplification\" or \"resonance\""));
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
            auto m = r.value(key("verification", "monitors",
                                 "kind = \"harmonic_amplification\" or \"resonance\""));
            c.verification.monitors = std::get<std::vector<std::string>>(m);
            if (c.verification.monitors.size() != 1)
                r.fail("monitors", "expected one monitor name");
            check_monitors();
            bool shaken = false;
            for (const auto& st : c.stages) shaken = shaken || st.shaken();
            if (!shaken) r.fail("kind", "\"resonance\" needs a stage with a ground motion");
        } else if (c.verification.kind == "cantilever_period") {
            auto m = r.value(key("verification", "monitors", "kind = \"cantilever_period\""));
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
                r.reals(key("verification", "window",
                            freq ? "kind = \"resonance\"" : "kind = \"harmonic_amplification\""));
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
        c.verification.surface_margin_h = r.real(key("verification", "surface_margin"));
        c.verification.surface_tolerance = r.real(key("verification", "surface_tolerance"));
        r.finish();
    }

    // post-processing
    {
        auto r = top.table("post");
        c.post.failure_angle = r.boolean(key("post", "failure_angle"));
        c.post.moved_threshold = r.real(key("post", "moved_threshold"));
        c.post.runout_origin = r.real(key("post", "runout_origin"));
        c.post.front_thickness = r.reals(key("post", "front_thickness"));
        c.post.front_bin = r.real(key("post", "front_bin"));
        if (r.has("primary_slip")) {
            // The primary slip surface: the boundary between moving and resting soil at a
            // stated time, by the speed relative to the soil's peak speed then.
            auto ps = r.table("primary_slip");
            c.post.primary_slip_time = ps.real(key("post.primary_slip", "time"));
            double end = 0;
            for (const auto& st : c.stages) end += st.duration;
            if (c.post.primary_slip_time > end)
                ps.fail("time", format_value(ParamValue(c.post.primary_slip_time)) +
                                    " s is after the run's end at " +
                                    format_value(ParamValue(end)) + " s");
            c.post.primary_slip_thresholds = ps.reals(key("post.primary_slip", "thresholds"));
            if (c.post.primary_slip_thresholds.empty())
                ps.fail("thresholds", "at least one threshold is needed");
            ps.finish();
        } else {
            r.accept("primary_slip");
        }
        c.post.thresholds = r.reals(key("post", "thresholds"));
        c.post.pga_lowpass_hz = r.real(key("post", "pga_lowpass_hz"));
        c.post.slip_threshold = r.real(key("post", "slip_threshold"));
        c.post.slip_strain = r.real(key("post", "slip_strain"));
        c.post.seismic_coefficient = r.real(key("post", "seismic_coefficient"));
        c.post.magnitude = r.real(key("post", "magnitude"));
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
        c.post.pga_reference_source = r.string(key("post", "pga_amplification_reference_source"));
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
        c.domain_lo =
            r.vec(with_default(key("domain", "min"), std::vector<double>(dlo.begin(), dlo.end())));
        c.domain_hi =
            r.vec(with_default(key("domain", "max"), std::vector<double>(dhi.begin(), dhi.end())));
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
