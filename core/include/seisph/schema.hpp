// The core's case-file schema (issue 19 section 3): every key of every core section declared
// once, as the plugins declare theirs (ParamSpec: type, unit, default, valid range, doc).
// parse_case (config.cpp) reads each key through its declaration here, and `seisph describe`
// lists them (README's key reference is its --markdown output).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "seisph/params.hpp"

namespace seisph::schema {

/// One declared key of a core section.
struct Key {
    ParamSpec spec;
    /// A default that depends on the case ("the file's name", "2 * height"); shown instead of
    /// spec.fallback, which then holds no value or a placeholder the parser replaces.
    std::string default_text;
    /// The condition under which the key is read ("shape = \"slope\""); "" = always. A section
    /// may declare one name under several conditions (e.g. a number or a word).
    std::string when;
};

/// One core section: a TOML table ("discretisation"), a table per name ("bodies.NAME"), an
/// array of tables ("stages[i]") or a sub-table of one of those ("stages[i].rayleigh").
struct Section {
    std::string path;
    std::string doc;
    std::vector<Key> keys;
    /// Keys beyond the declared ones (a plugin's parameters), said in words; "" = none.
    std::string more;
};

/// Every core section in case-file order, for this core's dimension (kDim: list lengths and
/// the default gravity).
const std::vector<Section>& sections();

/// The declaration of `name` in `section` under condition `when`. An undeclared key is a
/// programming error (std::logic_error): the parser only reads declared keys.
const ParamSpec& key(std::string_view section, std::string_view name, std::string_view when = {});

/// The declarations of a section with no conditional keys, in order (for a loop over them).
std::vector<ParamSpec> section_specs(std::string_view section);

/// `seisph describe`: plain text (for a terminal), markdown (README's key reference) or JSON.
/// `only` restricts to sections whose path starts with one of the given prefixes.
std::string describe_text(const std::vector<std::string>& only = {});
std::string describe_markdown(const std::vector<std::string>& only = {});
std::string describe_json(const std::vector<std::string>& only = {});

}  // namespace seisph::schema
