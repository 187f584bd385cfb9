#include "seisph/initial_conditions.hpp"

#include <cmath>

namespace seisph {

double cantilever_mode_velocity(const InitialCase& in, double x) {
    const double kL = kCantileverFirstModeKL, k = kL / in.cantilever_length;
    const double M = std::sin(kL) + std::sinh(kL), N = std::cos(kL) + std::cosh(kL);
    const double Q = 2.0 * (std::cos(kL) * std::sinh(kL) - std::sin(kL) * std::cosh(kL));
    const double xk = k * x;
    if (xk <= 0) return 0.0;
    return in.cantilever_amplitude *
           (M * (std::cos(xk) - std::cosh(xk)) - N * (std::sin(xk) - std::sinh(xk))) / Q;
}

double velocity_pulse(const InitialCase& in, double x_axis) {
    const double q = (x_axis - in.pulse_centre) / in.pulse_width;
    return in.pulse_amplitude * std::exp(-0.5 * q * q);
}

void apply_initial_velocity(ParticleStore& ps, const InitialCase& in) {
    const FieldId fp = ps.require(field::pos), fv = ps.require(field::vel);
    if (in.cantilever) {
        for (std::size_t i = 0; i < ps.size(); ++i) {
            const double x = ps.data(fp, 0)[i] - in.cantilever_clamp_x;
            if (x * (kCantileverFirstModeKL / in.cantilever_length) <= 0) continue;
            ps.data(fv, 1)[i] += cantilever_mode_velocity(in, x);
        }
    }
    if (in.pulse)
        for (std::size_t i = 0; i < ps.size(); ++i)
            ps.data(fv, in.pulse_component)[i] += velocity_pulse(in, ps.data(fp, in.pulse_axis)[i]);
}

}  // namespace seisph
