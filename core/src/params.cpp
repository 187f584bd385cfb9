#include "seisph/params.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "seisph/errors.hpp"

namespace seisph {

const char* param_type_name(ParamType t) {
    switch (t) {
        case ParamType::real:
            return "real";
        case ParamType::integer:
            return "integer";
        case ParamType::boolean:
            return "boolean";
        case ParamType::string:
            return "string";
        case ParamType::real_list:
            return "array of reals";
        case ParamType::string_list:
            return "array of strings";
    }
    return "?";
}

namespace {
std::string num(double v) {
    std::ostringstream os;
    os.precision(10);
    os << v;
    return os.str();
}
}  // namespace

std::string ParamSpec::range_text() const {
    const bool has_lo = std::isfinite(min), has_hi = std::isfinite(max);
    if (has_lo && has_hi)
        return std::string(min_open ? "(" : "[")
            .append(num(min))
            .append(", ")
            .append(num(max))
            .append(max_open ? ")" : "]");
    if (has_lo) return std::string(min_open ? "> " : ">= ").append(num(min));
    if (has_hi) return std::string(max_open ? "< " : "<= ").append(num(max));
    return "";
}

ParamSpec real_param(std::string name, std::string unit, std::optional<double> fallback,
                     std::string doc) {
    ParamSpec s;
    s.name = std::move(name), s.type = ParamType::real, s.unit = std::move(unit);
    if (fallback) s.fallback = *fallback;
    s.doc = std::move(doc);
    return s;
}
ParamSpec int_param(std::string name, std::optional<long long> fallback, std::string doc) {
    ParamSpec s;
    s.name = std::move(name), s.type = ParamType::integer;
    if (fallback) s.fallback = *fallback;
    s.doc = std::move(doc);
    return s;
}
ParamSpec bool_param(std::string name, bool fallback, std::string doc) {
    ParamSpec s;
    s.name = std::move(name), s.type = ParamType::boolean, s.fallback = fallback;
    s.doc = std::move(doc);
    return s;
}
ParamSpec string_param(std::string name, std::optional<std::string> fallback,
                       std::vector<std::string> choices, std::string doc) {
    ParamSpec s;
    s.name = std::move(name), s.type = ParamType::string;
    if (fallback) s.fallback = *fallback;
    s.choices = std::move(choices), s.doc = std::move(doc);
    return s;
}
ParamSpec reals_param(std::string name, std::string unit,
                      std::optional<std::vector<double>> fallback, int length, std::string doc) {
    ParamSpec s;
    s.name = std::move(name), s.type = ParamType::real_list, s.unit = std::move(unit);
    if (fallback) s.fallback = *fallback;
    s.length = length, s.doc = std::move(doc);
    return s;
}
ParamSpec strings_param(std::string name, std::optional<std::vector<std::string>> fallback,
                        std::vector<std::string> choices, std::string doc) {
    ParamSpec s;
    s.name = std::move(name), s.type = ParamType::string_list;
    if (fallback) s.fallback = *fallback;
    s.choices = std::move(choices), s.doc = std::move(doc);
    return s;
}

const ParamValue& ParamValues::at(const std::string& name) const {
    auto it = values_.find(name);
    if (it == values_.end()) throw std::logic_error("parameter '" + name + "' was not declared");
    return it->second;
}
double ParamValues::real(const std::string& name) const {
    const auto& v = at(name);
    if (auto* i = std::get_if<long long>(&v)) return static_cast<double>(*i);
    return std::get<double>(v);
}
long long ParamValues::integer(const std::string& name) const {
    return std::get<long long>(at(name));
}
bool ParamValues::boolean(const std::string& name) const {
    return std::get<bool>(at(name));
}
const std::string& ParamValues::string(const std::string& name) const {
    return std::get<std::string>(at(name));
}
const std::vector<double>& ParamValues::reals(const std::string& name) const {
    return std::get<std::vector<double>>(at(name));
}
const std::vector<std::string>& ParamValues::strings(const std::string& name) const {
    return std::get<std::vector<std::string>>(at(name));
}

namespace {
bool in_range(const ParamSpec& s, double v) {
    if (!std::isfinite(v)) return false;
    if (s.min_open ? !(v > s.min) : !(v >= s.min)) return false;
    if (s.max_open ? !(v < s.max) : !(v <= s.max)) return false;
    return true;
}
std::string choices_text(const std::vector<std::string>& c) {
    std::string t;
    for (std::size_t i = 0; i < c.size(); ++i) t += (i ? ", " : "") + ("\"" + c[i] + "\"");
    return t;
}
bool is_choice(const ParamSpec& s, const std::string& v) {
    if (s.choices.empty()) return true;
    for (const auto& c : s.choices)
        if (c == v) return true;
    return false;
}
}  // namespace

std::string check_param(const ParamSpec& s, const ParamValue& v) {
    const std::string range = s.range_text();
    switch (s.type) {
        case ParamType::real:
        case ParamType::integer: {
            double x = 0;
            if (auto* d = std::get_if<double>(&v))
                x = *d;
            else if (auto* i = std::get_if<long long>(&v))
                x = static_cast<double>(*i);
            else
                return std::string("expected a ") + param_type_name(s.type);
            if (s.type == ParamType::integer && !std::holds_alternative<long long>(v))
                return "expected an integer";
            // Range checks are on the value as written (degrees stay degrees here).
            if (!in_range(s, x)) return "must be " + (range.empty() ? "finite" : "in " + range);
            return "";
        }
        case ParamType::boolean:
            return std::holds_alternative<bool>(v) ? "" : "expected true or false";
        case ParamType::string: {
            auto* str = std::get_if<std::string>(&v);
            if (!str) return "expected a string";
            if (!is_choice(s, *str)) return "must be one of " + choices_text(s.choices);
            return "";
        }
        case ParamType::real_list: {
            auto* l = std::get_if<std::vector<double>>(&v);
            if (!l) return "expected an array of numbers";
            if (s.length >= 0 && static_cast<int>(l->size()) != s.length)
                return "expected " + std::to_string(s.length) + " numbers, got " +
                       std::to_string(l->size());
            for (double x : *l)
                if (!in_range(s, x))
                    return "every entry must be " + (range.empty() ? "finite" : "in " + range);
            return "";
        }
        case ParamType::string_list: {
            auto* l = std::get_if<std::vector<std::string>>(&v);
            if (!l) return "expected an array of strings";
            for (const auto& x : *l)
                if (!is_choice(s, x))
                    return "\"" + x + "\" is not one of " + choices_text(s.choices);
            return "";
        }
    }
    return "";
}

std::string nearest_name(const std::string& name, const std::vector<std::string>& valid) {
    std::string best;
    std::size_t best_d = std::string::npos;
    for (const auto& v : valid) {
        const std::size_t d = edit_distance(name, v);
        if (d < best_d) best_d = d, best = v;
    }
    // Suggest only when the name is plausibly a typo of the suggestion.
    if (best_d == std::string::npos || best_d > std::max<std::size_t>(2, name.size() / 3))
        return "";
    return best;
}

std::string format_value(const ParamValue& v) {
    std::ostringstream os;
    os.precision(12);
    std::visit(
        [&](const auto& x) {
            using T = std::decay_t<decltype(x)>;
            if constexpr (std::is_same_v<T, bool>)
                os << (x ? "true" : "false");
            else if constexpr (std::is_same_v<T, std::string>)
                os << '"' << x << '"';
            else if constexpr (std::is_same_v<T, std::vector<double>>) {
                os << '[';
                for (std::size_t i = 0; i < x.size(); ++i) os << (i ? ", " : "") << x[i];
                os << ']';
            } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
                os << '[';
                for (std::size_t i = 0; i < x.size(); ++i)
                    os << (i ? ", " : "") << '"' << x[i] << '"';
                os << ']';
            } else
                os << x;
        },
        v);
    return os.str();
}

}  // namespace seisph
