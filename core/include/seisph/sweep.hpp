// Parametric studies (issue 5): `seisph sweep STUDY.toml` runs one base case over the product
// of parameter axes, each case a child process `seisph run ... --set KEY=VALUE`, up to a job
// budget at a time, resumable, and writes study.csv, the study plots and report.md.
//
// A study file:
//
//   [study]
//   name = "slope_angles"                     # default: the file's stem
//   description = "..."
//   base = "../slope/case_1-2.toml"           # relative to the study file
//   change = "what the study changes against the base, and why"   (free text, into report.md)
//   x_axis = "angle_deg"                      # plots: x (default: the first axis)
//   series_axis = "shaking"                   # plots: one line per level (default: the second)
//   [study.set]                               # overrides applied to every case
//   "materials.soil.cohesion" = 9500.0
//
//   [[axes]]                                  # values over one key ...
//   name = "angle_deg"                        # the study.csv column
//   key = "bodies.slope.angle"
//   values = [30.0, 40.0, 50.0, 60.0]
//   labels = ["30deg", "40deg", "50deg", "60deg"]   # optional, for the case names
//
//   [[axes]]                                  # ... or named sets of overrides
//   name = "shaking"
//   levels = [ { name = "false", label = "static", set = { "stages[1].ground_motion" = "" } },
//              { name = "true", label = "shaken", set = {} } ]
//
//   [quick]                                   # overrides applied with --quick
//   "discretisation.spacing" = 0.4
//
// Case names join the axis labels with '_' (first axis first). Every key is checked: an
// unknown study key is an InputError naming the key path and the nearest valid key, and
// every case is parsed with its overrides before anything runs.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "seisph/case.hpp"

namespace seisph {

class Registry;

struct StudyCase {
    std::string name;
    std::vector<std::pair<std::string, std::string>> columns;  ///< axis name -> value text
    std::vector<Override> overrides;  ///< in order: study.set, axes, quick, command line
};

struct Study {
    std::string name, description, change;
    std::filesystem::path file, base;  ///< base: absolute path of the base case
    std::vector<std::string> axis_names;
    std::vector<bool> axis_numeric;   ///< values axis (true) or levels axis (false)
    std::string x_axis, series_axis;  ///< series_axis "" when the study has one axis
    std::vector<StudyCase> cases;
};

/// Read and check a study file. quick applies its [quick] overrides; extra are appended to
/// every case (the command line's --set). Throws InputError (exit 2).
Study load_study(const std::filesystem::path& file, bool quick, const std::vector<Override>& extra);

struct SweepOptions {
    std::filesystem::path study_file;
    std::filesystem::path out;  ///< empty: runs/<study name>, or runs/<study name>_quick
    bool quick = false;
    int jobs = 0;     ///< cases at a time; 0 = cores / threads
    int threads = 1;  ///< OpenMP threads per case
    bool quiet = false;
    std::vector<Override> extra;
    std::vector<std::string> plugin_paths;
    std::filesystem::path exe = "/proc/self/exe";  ///< the seisph executable the cases run with
};

/// Validate every case (InputError before anything runs), run the cases that have no
/// finished result yet, then write DIR/study.csv, DIR/*.png and DIR/report.md.
/// Returns 0 when every case finished, 3 when some failed numerically (they are in the table
/// with their status), 1 when a case could not be run at all.
int run_sweep(const SweepOptions& opt, Registry& registry);

}  // namespace seisph
