// Writers: everything a run puts on disk (DESIGN.md section 5). Files are written to a
// temporary name and renamed, so that a reader never sees half a file; summary.json is
// written last.
#pragma once

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "seisph/engine.hpp"
#include "seisph/json.hpp"
#include "seisph/motion.hpp"
#include "seisph/post.hpp"
#include "seisph/verify.hpp"

namespace seisph {

namespace csv {
class Writer;
}

/// The last three columns of particles/final.csv, shear_strain (6 digits), sheared and moved,
/// and the row's end: written by the run and rewritten by `seisph post`.
void write_post_columns(csv::Writer& w, double shear_strain, int sheared, int moved);

void write_file_atomic(const std::filesystem::path& path, const std::string& content);

class RunWriter final : public RunObserver {
  public:
    RunWriter(std::filesystem::path dir, bool progress_on_terminal, bool quiet);

    void on_start(const Engine&) override;
    void on_monitor_sample(const Engine&) override;
    void on_snapshot(const Engine&) override;
    void on_progress(const Engine&, double fraction) override;

    /// Final files: last state (VTU, CSV, PNG), monitors, resolved case, summary.json.
    /// status: "ok" | "unstable" | "interrupted". Returns the summary.
    /// failure_time: where a run failed and `e` holds an earlier, good state, the failure's
    /// time (summary.json failure_time_s beside state_time_s).
    Json finish(const Engine& e, const std::string& status, const std::string& diagnosis,
                double failure_time = NAN);

    const std::vector<MonitorSeries>& monitors() const { return monitors_; }
    /// The recorded base (input) motion; empty without shaking.
    const MonitorSeries& base() const { return base_; }
    /// Mass-weighted means of the sliding mass (sliding_mass_members) at the monitor samples:
    /// x, y its centroid, u its mean displacement, v its mean velocity, a its mean
    /// acceleration; empty unless the case is a shaken slope with k_y > 0.
    const MonitorSeries& sliding_mass() const { return sliding_; }
    const VerificationResult& verification() const { return verification_; }
    /// Checkpoint support (seisph run --resume): the recorded monitor and base histories and the
    /// snapshot list, so that a resumed run writes what an uninterrupted one would. Call
    /// load_state after on_start.
    void save_state(std::vector<std::uint8_t>& out) const;
    void load_state(std::span<const std::uint8_t> in);

  private:
    void write_vtu(const Engine& e, const std::filesystem::path& file) const;
    /// particles/final.csv; post's per-particle slip-surface fields are the last columns.
    void write_csv(const Engine& e, const std::filesystem::path& file,
                   const PostResult& post) const;
    void write_monitors() const;

    std::filesystem::path dir_;
    bool tty_, quiet_;
    std::vector<MonitorSeries> monitors_;
    std::vector<std::pair<double, std::string>> snapshots_;  // time, vtk file
    double last_progress_wall_ = -1e9;
    std::size_t last_progress_steps_ = 0;
    VerificationResult verification_;
    bool shaken_ = false;  // some stage has a ground motion: record the base as a monitor
    MonitorSeries base_;
    SlopeLimitEquilibrium le_;           // of the case, computed once at the start
    std::vector<std::uint8_t> in_mass_;  // by original id: inside the yield circle (shaken slopes)
    MonitorSeries sliding_;              // "sliding_mass": the mass means of those particles
    Json primary_slip_;                  // [post] primary_slip, read when due (null: not yet)
};

/// input_motion.csv: "# applied base acceleration, sampled <grid>", then time_s,ax_m_s2,ay_m_s2
/// at every sample (read back by read_input_motion_csv).
void write_input_motion_csv(const std::filesystem::path& file, const motion::InputMotion& in);

/// Peak resident set size of this process (bytes).
std::size_t peak_rss_bytes();

}  // namespace seisph
