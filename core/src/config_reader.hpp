// Strict reading of one TOML table: every key read is recorded, defaults are written into
// the resolved copy, and finish() rejects the keys nobody read (naming the nearest valid
// one). Errors carry the key's full path and the source line.
#pragma once

#include <toml++/toml.h>

#include <optional>
#include <string>
#include <vector>

#include "seisph/params.hpp"
#include "seisph/types.hpp"

namespace seisph {

class TableReader {
  public:
    TableReader(const toml::table* in, std::string path, toml::table* out, std::string source);

    const std::string& path() const { return path_; }
    std::string key_path(const std::string& key) const {
        return path_.empty() ? key : path_ + "." + key;
    }
    bool has(const std::string& key) const { return in_ && in_->contains(key); }
    const toml::node* node(const std::string& key) const { return in_ ? in_->get(key) : nullptr; }

    /// Declared read: validates against the spec, fills the default into the resolved table.
    ParamValue value(const ParamSpec& spec);
    double real(const ParamSpec& spec) { return as_real(value(spec)); }
    std::string string(const ParamSpec& spec) { return std::get<std::string>(value(spec)); }
    bool boolean(const ParamSpec& spec) { return std::get<bool>(value(spec)); }
    long long integer(const ParamSpec& spec) { return std::get<long long>(value(spec)); }
    std::vector<double> reals(const ParamSpec& spec) {
        return std::get<std::vector<double>>(value(spec));
    }
    Vec vec(const ParamSpec& spec);

    /// A sub-table (absent = empty); its reader shares this one's bookkeeping rules.
    TableReader table(const std::string& key, bool required = false);
    /// Mark a key as known without reading it through a spec (caller handles it).
    void accept(const std::string& key) { known_.push_back(key); }

    /// Read the declared parameters of a plugin from this table (keys not declared are left
    /// for finish()). Angles in "deg" are converted to radians in the returned values.
    ParamValues params(const std::vector<ParamSpec>& specs);

    [[noreturn]] void fail(const std::string& key, const std::string& message) const;
    void finish(const std::vector<std::string>& extra_valid = {});

    static double as_real(const ParamValue& v);
    std::string where(const std::string& key) const;

  private:
    /// " (is 'KEY2' on line N a misspelling of it?)" for the key of this table nearest to key.
    std::string misspelling_hint(const std::string& key) const;

    const toml::table* in_;
    std::string path_;
    toml::table* out_;
    std::string source_;
    std::vector<std::string> known_;
};

/// Convert a TOML node into a ParamValue (numbers, booleans, strings, arrays of those).
std::optional<ParamValue> to_param_value(const toml::node& n);
void insert_value(toml::table& t, const std::string& key, const ParamValue& v);

}  // namespace seisph
