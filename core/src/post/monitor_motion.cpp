// What the slope adds to the input at each monitor: the PGA of its low-passed acceleration,
// the amplification, intensity measures, spectra and spectral ratios, and the amplification
// against published values ([post] pga_reference).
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
    const double pga_in = sh.pga_in;
    const std::vector<double>& periods = sh.periods;
    if (shaken && !monitors.empty()) {
        // Monitor PGA from the sampled horizontal velocity, low-passed and differenced: a
        // particle's acceleration carries particle-scale noise that no accelerometer would
        // record, and above about Vs / (10 dx) (ten spacings a wavelength) the lattice does not
        // carry waves. The cut-off is the lower of [post] pga_lowpass_hz and that frequency.
        const double f_res = resolved_frequency_hz(c), fc = monitor_lowpass_hz(c);
        m["pga_lowpass_hz"] = fc;
        m["resolved_frequency_hz"] = num(f_res);
        for (const auto& mon : monitors) {
            const motion::Series acc = motion::acceleration_from_velocity(mon.t, mon.vx, fc);
            const double pga = motion::peak_abs(acc.x);
            m["pga_m_s2"][mon.name] = pga;
            m["pga_amplification"][mon.name] = pga_in > 0 ? pga / pga_in : 0.0;
            if (acc.size() > 2) {
                // The monitor's intensity measures and spectrum, on the same filtered
                // acceleration: what the slope adds to the input.
                Json& mj = m["monitor_intensity"][mon.name];
                put_intensity(mj, motion::intensity_measures(acc.x, acc.dt), mon.t.front());
                if (!r.spectra.periods.empty()) {
                    r.spectra.names.push_back(mon.name);
                    r.spectra.sa.push_back(motion::response_spectrum(acc.x, acc.dt, periods));
                    r.spectra.t0.push_back(mon.t.front()), r.spectra.dt.push_back(acc.dt);
                    r.spectra.husid.push_back(motion::husid(acc.x, acc.dt));
                    mj["spectrum"] = spectrum_json(periods, r.spectra.sa.back());
                    Json::Array ratio;
                    for (std::size_t k = 0; k < periods.size(); ++k)
                        ratio.emplace_back(r.spectra.sa[0][k] > 0
                                               ? r.spectra.sa.back()[k] / r.spectra.sa[0][k]
                                               : 0.0);
                    mj["spectral_amplification"] = Json(ratio);
                }
            }
        }
        // Against published values at the monitors (e.g. the paper's figure), per monitor.
        for (const auto& [name, ref] : c.post.pga_reference) {
            const Json* a = m["pga_amplification"].find(name);
            if (!a) continue;
            Json& j = m["pga_amplification_reference"][name];
            j["run"] = a->number();
            j["reference"] = ref;
            j["difference"] = a->number() - ref;
            j["relative_difference"] = (a->number() - ref) / ref;
        }
        if (!c.post.pga_reference_source.empty() && !c.post.pga_reference.empty())
            m["pga_amplification_reference_source"] = c.post.pga_reference_source;
        if (!base.t.empty())
            m["input_motion"]["pga_lowpassed_m_s2"] =
                motion::peak_acceleration(base.t, base.vx, fc);
    }

}

void section(std::ostream& os, [[maybe_unused]] const Case& c, const PostResult& r) {
    [[maybe_unused]] const Json& m = r.metrics;
    if (const Json* pr = m.find("pga_amplification_reference")) {
        os << "\n## PGA amplification against published values\n\n";
        if (!c.post.pga_reference_source.empty()) os << c.post.pga_reference_source << "\n\n";
        os << "| monitor | this run | reference | difference |\n|---|---|---|---|\n";
        for (const auto& [name, ref] : c.post.pga_reference)
            if (const Json* j = pr->find(name))
                os << "| " << name << " | " << fmt(metric(*j, "run")) << " | " << fmt(ref) << " | "
                   << fmt(metric(*j, "difference"), "%+.3g") << " ("
                   << fmt(100 * metric(*j, "relative_difference"), "%+.3g") << " %) |\n";
    }
}
}  // namespace

const Metric monitor_motion = {"monitor_motion",
    "pga_lowpass_hz, resolved_frequency_hz, pga_m_s2, pga_amplification, monitor_intensity, pga_amplification_reference, input_motion.pga_lowpassed_m_s2",
    "monitors.csv; input_motion (pga_in, periods, the input spectrum)", compute, nullptr, section};

}  // namespace seisph::post
