// The list of post metrics (metric.hpp), one line each, in the order they run and appear in
// summary.json, and post_process, which runs them after the deposit metrics of run_metrics.
#include "metric.hpp"

namespace seisph {
namespace post {

const std::vector<Metric>& metrics() {
    static const std::vector<Metric> list = {
        input_motion,       // the applied base motion: PGA, intensity measures, spectrum
        monitor_motion,     // each monitor against it: PGA, amplification, spectra
        slip_surface,       // the slip surfaces by strain and by displacement, against Bishop
        toe_runout,         // how far the deposit advanced beyond the toe
        limit_equilibrium,  // Bishop FS and k_y, the Newmark family, the displacement's origin
    };
    return list;
}

}  // namespace post

PostResult post_process(const Case& c, const PostParticles& p,
                        const std::vector<MonitorSeries>& monitors, const MonitorSeries& base,
                        const SlopeLimitEquilibrium& le, const MonitorSeries& sliding,
                        const motion::InputMotion* input) {
    PostResult r;
    r.le = le;
    r.metrics = run_metrics(c, p);  // the deposit metrics every run reports (post.cpp)
    const post::Inputs x{c,       p,       monitors,
                         base,    le,      sliding,
                         input,   !base.t.empty() || (input && !input->empty())};
    post::Shared sh;
    for (const post::Metric& m : post::metrics()) m.compute(x, sh, r);
    return r;
}

}  // namespace seisph
