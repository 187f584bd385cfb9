#include "config_reader.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "seisph/errors.hpp"

namespace seisph {

TableReader::TableReader(const toml::table* in, std::string path, toml::table* out,
                         std::string source)
    : in_(in), path_(std::move(path)), out_(out), source_(std::move(source)) {}

std::string TableReader::where(const std::string& key) const {
    std::string w = source_;
    const toml::node* n = node(key);
    if (!n && in_) n = in_;
    if (n && n->source().begin.line > 0)
        w.append(":")
            .append(std::to_string(n->source().begin.line))
            .append(":")
            .append(std::to_string(n->source().begin.column));
    return w;
}

void TableReader::fail(const std::string& key, const std::string& message) const {
    throw InputError(where(key) + ": " + key_path(key) + ": " + message);
}

double TableReader::as_real(const ParamValue& v) {
    if (auto* i = std::get_if<long long>(&v)) return static_cast<double>(*i);
    return std::get<double>(v);
}

std::optional<ParamValue> to_param_value(const toml::node& n) {
    if (auto v = n.as_integer()) return static_cast<long long>(v->get());
    if (auto v = n.as_floating_point()) return v->get();
    if (auto v = n.as_boolean()) return v->get();
    if (auto v = n.as_string()) return v->get();
    if (auto a = n.as_array()) {
        if (a->empty()) return std::vector<double>{};
        if (a->is_homogeneous(toml::node_type::string)) {
            std::vector<std::string> s;
            for (const auto& e : *a) s.push_back(e.as_string()->get());
            return s;
        }
        std::vector<double> d;
        for (const auto& e : *a) {
            if (auto i = e.as_integer())
                d.push_back(static_cast<double>(i->get()));
            else if (auto f = e.as_floating_point())
                d.push_back(f->get());
            else
                return std::nullopt;
        }
        return d;
    }
    return std::nullopt;
}

void insert_value(toml::table& t, const std::string& key, const ParamValue& v) {
    std::visit(
        [&](const auto& x) {
            using T = std::decay_t<decltype(x)>;
            if constexpr (std::is_same_v<T, std::vector<double>> ||
                          std::is_same_v<T, std::vector<std::string>>) {
                toml::array a;
                for (const auto& e : x) a.push_back(e);
                t.insert_or_assign(key, std::move(a));
            } else if constexpr (std::is_same_v<T, long long>) {
                t.insert_or_assign(key, static_cast<int64_t>(x));
            } else {
                t.insert_or_assign(key, x);
            }
        },
        v);
}

std::string TableReader::misspelling_hint(const std::string& key) const {
    // A required key that is absent is most often misspelt: name the key of this table that
    // looks like it (a key that is itself read elsewhere is no typo, but all keys are still
    // unread here, so the closest one by edit distance is the candidate).
    if (!in_) return "";
    std::vector<std::string> present;
    for (const auto& [k, n] : *in_) present.emplace_back(k.str());
    const std::string near = nearest_name(key, present);
    if (near.empty() || near == key) return "";
    std::string hint = " (is '" + near + "'";
    if (const toml::node* n = in_->get(near); n && n->source().begin.line > 0)
        hint += " on line " + std::to_string(n->source().begin.line);
    return hint + " a misspelling of it?)";
}

ParamValue TableReader::value(const ParamSpec& spec) {
    known_.push_back(spec.name);
    const toml::node* n = node(spec.name);
    ParamValue v;
    if (!n) {
        if (!spec.fallback) {
            std::string msg = std::string("missing required ") + param_type_name(spec.type) +
                              (spec.unit.empty() ? "" : " (" + spec.unit + ")") + ": " + spec.doc;
            msg += misspelling_hint(spec.name);
            fail(spec.name, msg);
        }
        v = *spec.fallback;
    } else {
        auto pv = to_param_value(*n);
        if (!pv) fail(spec.name, std::string("expected a ") + param_type_name(spec.type));
        v = *pv;
        // An empty TOML array has no element type: take it as the declared list type.
        if (spec.type == ParamType::string_list)
            if (auto* e = std::get_if<std::vector<double>>(&v); e && e->empty())
                v = std::vector<std::string>{};
        // Integers are acceptable where reals are declared; reals where integers are not.
        if (spec.type == ParamType::real)
            if (auto* i = std::get_if<long long>(&v)) v = static_cast<double>(*i);
        const std::string err = check_param(spec, v);
        if (!err.empty()) {
            std::string msg = format_value(v) + ": " + err;
            if (!spec.unit.empty() && spec.unit != "-") msg += " (" + spec.unit + ")";
            if (!spec.doc.empty()) msg += " -- " + spec.doc;
            fail(spec.name, msg);
        }
    }
    if (out_) insert_value(*out_, spec.name, v);
    return v;
}

Vec TableReader::vec(const ParamSpec& spec) {
    ParamSpec s = spec;
    s.type = ParamType::real_list;
    s.length = kDim;
    const auto v = std::get<std::vector<double>>(value(s));
    Vec out{};
    for (int d = 0; d < kDim; ++d) out[d] = v[d];
    return out;
}

TableReader TableReader::table(const std::string& key, bool required) {
    known_.push_back(key);
    const toml::node* n = node(key);
    if (!n && required) fail(key, "missing required table" + misspelling_hint(key));
    if (n && !n->is_table()) fail(key, "expected a table");
    toml::table* out = nullptr;
    if (out_) {
        auto [it, inserted] = out_->insert(key, toml::table{});
        out = it->second.as_table();
    }
    return TableReader(n ? n->as_table() : nullptr, key_path(key), out, source_);
}

ParamValues TableReader::params(const std::vector<ParamSpec>& specs) {
    ParamValues pv;
    for (const auto& s : specs) {
        ParamValue v = value(s);
        if (s.unit == "deg") {
            if (auto* d = std::get_if<double>(&v)) v = *d * std::numbers::pi / 180.0;
        }
        pv.set(s.name, std::move(v));
    }
    return pv;
}

void TableReader::finish(const std::vector<std::string>& extra_valid) {
    if (!in_) return;
    // each name once (two models of one material share their elastic parameters), in order
    std::vector<std::string> valid;
    auto add = [&valid](const std::vector<std::string>& names) {
        for (const auto& k : names)
            if (std::find(valid.begin(), valid.end(), k) == valid.end()) valid.push_back(k);
    };
    add(known_);
    add(extra_valid);
    for (const auto& [k, n] : *in_) {
        const std::string key(k.str());
        bool ok = false;
        for (const auto& v : valid) ok = ok || v == key;
        if (ok) continue;
        std::string msg = "unknown key";
        if (auto near = nearest_name(key, valid); !near.empty())
            msg += " (did you mean '" + near + "'?)";
        msg += "; valid keys here: ";
        for (std::size_t i = 0; i < valid.size(); ++i) msg += (i ? ", " : "") + valid[i];
        fail(key, msg);
    }
}

}  // namespace seisph
