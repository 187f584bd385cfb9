// Declared parameters: one declaration per parameter (name, type, unit, default, valid
// range, one-line doc) drives validation, `seisph plugins --describe` and the docs.
#pragma once

#include <limits>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace seisph {

enum class ParamType { real, integer, boolean, string, real_list, string_list };
const char* param_type_name(ParamType t);

using ParamValue = std::variant<double, long long, bool, std::string, std::vector<double>,
                                std::vector<std::string>>;

struct ParamSpec {
    std::string name;
    ParamType type = ParamType::real;
    std::string unit;  ///< "" for dimensionless; "deg" angles are converted to rad
    std::optional<ParamValue> fallback;  ///< default; none = required
    double min = -std::numeric_limits<double>::infinity();
    double max = std::numeric_limits<double>::infinity();
    bool min_open = false, max_open = false;  ///< open interval ends (e.g. nu < 0.5)
    std::vector<std::string> choices;         ///< for strings (and string lists): allowed values
    int length = -1;                          ///< for lists: required length, -1 = any
    std::string doc;

    // Fluent helpers so that declarations read as a table.
    ParamSpec& range(double lo, double hi, bool lo_open = false, bool hi_open = false) {
        min = lo, max = hi, min_open = lo_open, max_open = hi_open;
        return *this;
    }
    std::string range_text() const;  ///< e.g. "[0, 0.5)" or "> 0"
};

ParamSpec real_param(std::string name, std::string unit, std::optional<double> fallback,
                     std::string doc);
ParamSpec int_param(std::string name, std::optional<long long> fallback, std::string doc);
ParamSpec bool_param(std::string name, bool fallback, std::string doc);
ParamSpec string_param(std::string name, std::optional<std::string> fallback,
                       std::vector<std::string> choices, std::string doc);
ParamSpec reals_param(std::string name, std::string unit,
                      std::optional<std::vector<double>> fallback, int length, std::string doc);
ParamSpec strings_param(std::string name, std::optional<std::vector<std::string>> fallback,
                        std::vector<std::string> choices, std::string doc);

/// Validated values of one parameter set, keyed by name. Angles declared in "deg" are
/// stored in radians.
class ParamValues {
  public:
    void set(const std::string& name, ParamValue v) { values_[name] = std::move(v); }
    bool has(const std::string& name) const { return values_.count(name) != 0; }
    double real(const std::string& name) const;
    long long integer(const std::string& name) const;
    bool boolean(const std::string& name) const;
    const std::string& string(const std::string& name) const;
    const std::vector<double>& reals(const std::string& name) const;
    const std::vector<std::string>& strings(const std::string& name) const;
    const std::map<std::string, ParamValue>& all() const { return values_; }

  private:
    const ParamValue& at(const std::string& name) const;
    std::map<std::string, ParamValue> values_;
};

/// Check a value against its declaration; returns "" when valid, else what is valid.
std::string check_param(const ParamSpec& spec, const ParamValue& v);

/// The declared spec whose name is nearest to `name` ("" when none is close).
std::string nearest_name(const std::string& name, const std::vector<std::string>& valid);

std::string format_value(const ParamValue& v);

}  // namespace seisph
