// The closed-form verification checks (`seisph run --verify`, [verification] kind): each
// compares a run with its reference (VERIFICATION.md) and reports the error (core/src/verify.cpp).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "seisph/json.hpp"
#include "seisph/post.hpp"

namespace seisph {

class Engine;

struct VerificationResult {
    std::string kind;
    bool passed = true;
    Json values = Json::object();
    std::map<std::string, double> numbers;  ///< the same figures, for programs (tests)
    std::vector<std::string> lines;         ///< human-readable: each error against its reference
};

/// Geostatic column: sigma_yy = -rho g (H - y0), sigma_xx = sigma_zz = K0 sigma_yy.
VerificationResult verify_geostatic(const Engine& e);
/// P-wave: speed from the arrival (peak) times at two monitors against sqrt(M / rho).
VerificationResult verify_p_wave(const Engine& e, const std::vector<MonitorSeries>& monitors);
/// Clamped plate: period of the tip's vertical velocity against Euler-Bernoulli (and, shown,
/// Timoshenko).
VerificationResult verify_cantilever(const Engine& e, const std::vector<MonitorSeries>& monitors);
/// First-mode period (s) of a clamped-free Timoshenko beam of unit width, thickness H, length L
/// (bending modulus E, shear modulus G, shear coefficient kappa, density rho); NaN beyond the
/// frequency equation's range (b r s >= 1).
double timoshenko_cantilever_period(double E, double G, double kappa, double rho, double H,
                                    double L);
/// Shear column: steady surface/base amplitude against 1/|cos(omega H/Vs)|; `base` is the
/// recorded input motion.
VerificationResult verify_harmonic_amplification(const Engine& e,
                                                 const std::vector<MonitorSeries>& monitors,
                                                 const MonitorSeries& base);
/// Column: first resonance from the surface/base spectral ratio against Vs/(4H).
VerificationResult verify_resonance(const Engine& e, const std::vector<MonitorSeries>& monitors,
                                    const MonitorSeries& base);
/// Dispatch on the case's [verification] kind.
VerificationResult verify(const Engine& e, const std::vector<MonitorSeries>& monitors);

/// Time of the peak of |y| with parabolic refinement (NaN when fewer than 3 samples).
double peak_time(const std::vector<double>& t, const std::vector<double>& y);

}  // namespace seisph
