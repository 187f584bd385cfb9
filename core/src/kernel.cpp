#include "seisph/kernel.hpp"

#include <cmath>
#include <stdexcept>

#include "seisph/sph_terms.hpp"

namespace seisph {

KernelType kernel_from_name(const std::string& name) {
    if (name == "cubic_spline") return KernelType::cubic_spline;
    if (name == "wendland_c2") return KernelType::wendland_c2;
    throw std::invalid_argument("unknown kernel '" + name + "' (valid: cubic_spline, wendland_c2)");
}

const char* kernel_name(KernelType t) {
    return t == KernelType::cubic_spline ? "cubic_spline" : "wendland_c2";
}

// kappa = sum_j x_j (x_j . e) F(r_j) f_j^n / sum_j x_j (x_j . e) F(r_j), the e-components over the
// square lattice of spacing dx around a particle (any axis e: the lattice's second moments are
// isotropic). The artificial-stress term sum_j m_j f^n (R_i + R_j) grad W_ij of a linear field R
// is kappa times the SPH divergence of R in the bulk (the other neighbours' moments cancel), so
// Gray's form acts on a smoothly stressed body as if its tensile stresses were (1 - eps kappa)
// times smaller: the oscillating plate ran about 3 % long from this alone. f^n - kappa has a zero
// first moment and keeps f^n's slope in r, which is what resists the pairing of particles.
double artificial_stress_factor(const Kernel& K, double r, double dx, double n) {
    return sph::artificial_stress_pair_factor(K.W(r) / K.W(dx), n);
}

double artificial_stress_kappa(const Kernel& K, double dx, double n) {
    const double sup = K.support();
    const int reach = static_cast<int>(std::ceil(sup / dx));
    double num = 0, den = 0;
    for (int a = -reach; a <= reach; ++a)
        for (int b = -reach; b <= reach; ++b) {
            const double r = dx * std::hypot(a, b);
            if (r <= 0 || r >= sup) continue;
            const double w = (a * dx) * (a * dx) * K.F(r);
            den += w;
            num += w * artificial_stress_factor(K, r, dx, n);
        }
    return num / den;
}

}  // namespace seisph
