// Helpers shared by the post metrics (metric.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "metric.hpp"
#include "seisph/case.hpp"
#include "seisph/intensity.hpp"

namespace seisph::post {

std::string fmt(double v, const char* f) {
    if (!std::isfinite(v)) return "n/a";
    char b[64];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

double metric(const Json& m, const std::string& key) {
    const Json* j = m.find(key);
    return j ? j->number() : NAN;
}

Json num(double v) {
    return std::isfinite(v) ? Json(v) : Json();
}

// Periods of the reported spectra: 0 (the PGA), then 40 from 0.05 to 5 s, evenly in log T.
std::vector<double> spectrum_periods() {
    std::vector<double> t{0.0};
    for (int k = 0; k < 40; ++k) t.push_back(0.05 * std::pow(100.0, k / 39.0));
    return t;
}

Json spectrum_json(const std::vector<double>& periods, const std::vector<double>& sa) {
    Json j = Json::object();
    j["damping_ratio"] = 0.05;
    j["periods_s"] = Json(Json::Array(periods.begin(), periods.end()));
    j["sa_m_s2"] = Json(Json::Array(sa.begin(), sa.end()));
    return j;
}

// Intensity measures (seisph/intensity.hpp) into a table; t0 places the Husid times in case
// time.
void put_intensity(Json& j, const motion::IntensityMeasures& im, double t0) {
    j["pgv_m_s"] = im.pgv;
    j["pgd_m"] = im.pgd;
    j["arias_intensity_m_s"] = im.arias;
    j["t5_s"] = t0 + im.t5;
    j["t95_s"] = t0 + im.t95;
    j["significant_duration_5_95_s"] = im.d5_95;
    j["mean_period_s"] = im.mean_period;
}

// Slowest shear-wave speed sqrt(G / rho) of the case's materials (their default models'
// moduli), m/s; +inf where none declares young_modulus and poisson_ratio.
double slowest_vs(const Case& c) {
    double v = INFINITY;
    for (const auto& mat : c.materials) {
        const auto it = mat.params.find(mat.model);
        if (it == mat.params.end() || !it->second.has("young_modulus") ||
            !it->second.has("poisson_ratio") || !(mat.density > 0))
            continue;
        const double G =
            it->second.real("young_modulus") / (2 * (1 + it->second.real("poisson_ratio")));
        v = std::min(v, std::sqrt(G / mat.density));
    }
    return v;
}

// Ten spacings a shear wavelength: the highest frequency the lattice carries, Hz.
double resolved_frequency_hz(const Case& c) {
    return slowest_vs(c) / (10 * c.dx);
}

// The cut-off of monitor accelerations: the lower of [post] pga_lowpass_hz and Vs / (10 dx).
double monitor_lowpass_hz(const Case& c) {
    const double f_res = resolved_frequency_hz(c);
    double fc = c.post.pga_lowpass_hz;
    if (std::isfinite(f_res) && (fc <= 0 || f_res < fc)) fc = f_res;
    return fc;
}

}  // namespace seisph::post
