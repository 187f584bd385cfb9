// Error types and the exit codes they map to (DESIGN.md section 4).
#pragma once

#include <stdexcept>
#include <string>

// Exported with an out-of-line destructor (the key function) so that their vtables and type
// information live in libseisph-core only. A plugin built with hidden visibility that throws
// one then throws the core's type: catchable by the core, and still printable after the
// plugin's library has been unloaded (a plugin-local vtable would dangle).
#define SEISPH_CORE_API __attribute__((visibility("default")))

namespace seisph {

/// Bad input: CLI, config or data file. Exit code 2. The message names the key's full
/// path, the value and what is valid.
class SEISPH_CORE_API InputError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
    ~InputError() override;
};

/// The run went numerically wrong (NaN, blow-up, particles leaving the domain). Exit 3.
class SEISPH_CORE_API NumericalError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
    ~NumericalError() override;
};

/// Soil left [domain] at a plausible speed (not a blow-up): a geometry outcome, e.g. soil
/// falling off the end of a floor, reported with which body, where and past which side
/// (issue 20 item 10). Exit 3 like other numerical failures, summary.json status "left_domain".
class SEISPH_CORE_API DomainExitError : public NumericalError {
  public:
    using NumericalError::NumericalError;
    ~DomainExitError() override;
};

/// A plugin failed to load or threw. Reported as bad input (exit 2) when it happens while
/// the case is being set up, since the user can fix it by changing the case or the path.
class SEISPH_CORE_API PluginError : public InputError {
  public:
    using InputError::InputError;
    ~PluginError() override;
};

/// The case asks for the other spatial dimension than this core's ([case] dimension = 3 read by
/// the 2D core, or 2 by the 3D one). An InputError (exit 2) where nothing else catches it; the
/// command line catches it and runs the command again in the case's dimension (core/cli).
class SEISPH_CORE_API DimensionError : public InputError {
  public:
    DimensionError(int wanted, const std::string& what) : InputError(what), wanted_(wanted) {}
    ~DimensionError() override;
    int wanted() const { return wanted_; }

  private:
    int wanted_;
};

inline constexpr int kExitOk = 0;
inline constexpr int kExitOther = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitNumerical = 3;

/// Levenshtein distance, for "did you mean" suggestions.
std::size_t edit_distance(const std::string& a, const std::string& b);

}  // namespace seisph
