// The input motion: the applied base acceleration on its own grid (input_motion.csv, or the
// base monitor of an older run), its PGA and intensity measures and its 5 %-damped spectrum.
#include <cmath>
#include <ostream>
#include <string>
#include <vector>

#include "metric.hpp"
#include "seisph/case.hpp"
#include "seisph/intensity.hpp"
#include "seisph/motion.hpp"

namespace seisph::post {

namespace {
void compute(const Inputs& x, [[maybe_unused]] Shared& sh, PostResult& r) {
    [[maybe_unused]] const auto& [c, p, monitors, base, le, sliding, input, shaken] = x;
    Json& m = r.metrics;
    // ---- the input: the applied base acceleration on its own grid (input_motion.csv), or,
    // for a run written before that file existed, the base monitor's samples.
    motion::InputMotion& in_from_base = sh.in_from_base;
    const motion::InputMotion*& in = sh.in;
    in = input && !input->empty() ? input : nullptr;
    if (shaken && !in && base.t.size() > 1) {
        const motion::Series ax = motion::resample_uniform(base.t, base.ax);
        in_from_base.ax = ax.x, in_from_base.dt = ax.dt;
        in_from_base.ay = motion::resample_uniform(base.t, base.ay).x;
        in_from_base.t0 = base.t.front();
        in_from_base.grid = "the base monitor's samples (no input_motion.csv)";
        in = &in_from_base;
    }
    double& pga_in = sh.pga_in;
    pga_in = in ? in->pga_horizontal() : 0.0;
    motion::IntensityMeasures& im_in = sh.im_in;  // set below when it has 3 samples or more
    std::vector<double>& periods = sh.periods;
    periods = spectrum_periods();
    if (in) {
        Json& im = m["input_motion"];
        im["sampled"] = in->grid;
        im["dt_s"] = in->dt;
        im["pga_m_s2"] = pga_in;
        im["pga_g"] = pga_in / motion::kStandardGravity;
        im["pga_vertical_m_s2"] = in->pga_vertical();
        m["pga_input_m_s2"] = pga_in;  // may move m's members: im is taken again below
        if (in->ax.size() > 2) {
            Json& im2 = m["input_motion"];
            im_in = motion::intensity_measures(in->ax, in->dt);
            put_intensity(im2, im_in, in->t0);
            r.spectra.periods = periods;
            r.spectra.names.push_back("input");
            r.spectra.sa.push_back(motion::response_spectrum(in->ax, in->dt, periods));
            r.spectra.t0.push_back(in->t0), r.spectra.dt.push_back(in->dt);
            r.spectra.husid.push_back(motion::husid(in->ax, in->dt));
            im2["spectrum"] = spectrum_json(periods, r.spectra.sa.back());
        }
    }
}

void table_rows(std::ostream& os, [[maybe_unused]] const Case& c, const PostResult& r) {
    [[maybe_unused]] const Json& m = r.metrics;
    if (const Json* p = m.find("pga_input_m_s2"))
        os << "| pga_input_m_s2 | " << fmt(p->number()) << " |\n";
}
}  // namespace

const Metric input_motion = {"input_motion",
    "input_motion.{sampled, dt_s, pga_m_s2, pga_g, pga_vertical_m_s2, pgv_m_s, ..., spectrum}, pga_input_m_s2",
    "the run's input_motion.csv or base monitor", compute, table_rows};

}  // namespace seisph::post
