// tresca: an example constitutive plugin written outside the seisph tree. Undrained clay as
// an elastic-perfectly plastic von Mises material whose strength is the undrained shear
// strength s_u (sqrt(J2) <= s_u: the von Mises circle through the Tresca corners in plane
// strain). The stress is updated elastically, then the deviator is scaled back onto the
// circle (radial return, exact for this yield surface).
#include <cmath>

#include "seisph/errors.hpp"
#include "seisph/plugin.hpp"
#include "seisph/registry.hpp"
#include "seisph/tensor.hpp"

namespace {

using namespace seisph;

class Tresca final : public ConstitutiveModel {
  public:
    explicit Tresca(const ParamValues& p) : su_(p.real("undrained_strength")) {
        const double E = p.real("young_modulus"), nu = p.real("poisson_ratio");
        G_ = E / (2 * (1 + nu));
        K_ = E / (3 * (1 - 2 * nu));
    }
    ElasticModuli elastic() const override { return {K_, G_}; }
    void bind(ParticleStore& ps) override { eps_p_ = ps.add_field(field::eps_p); }

    void update(const StressBatch& b) override {
        double* ep = b.store->data(eps_p_);
        const std::size_t n = b.index.size();
#pragma omp parallel for schedule(static)
        for (std::size_t k = 0; k < n; ++k) {
            const std::uint32_t i = b.index[k];
            const Sym3 d = strain_rate(b, i);
            const double ev = d.trace() * b.dt, lam = K_ - 2.0 * G_ / 3.0;
            Sym3 s = load_stress(b, i);  // 2D: xz = yz = 0, not stored
            s.xx += lam * ev + 2 * G_ * d.xx * b.dt;
            s.yy += lam * ev + 2 * G_ * d.yy * b.dt;
            s.zz += lam * ev + 2 * G_ * d.zz * b.dt;
            s.xy += 2 * G_ * d.xy * b.dt, s.xz += 2 * G_ * d.xz * b.dt,
                s.yz += 2 * G_ * d.yz * b.dt;
            const double q = std::sqrt(j2(s));
            if (q > su_) {
                const double p = mean_stress(s), f = su_ / q;
                const Sym3 dev = deviator(s);
                ep[i] += (q - su_) / G_;
                s = {p + f * dev.xx, p + f * dev.yy, p + f * dev.zz,
                     f * dev.xy,     f * dev.xz,     f * dev.yz};
            }
            store_stress(b, i, s);
        }
    }

  private:
    double su_, G_ = 0, K_ = 0;
    FieldId eps_p_ = -1;
};

}  // namespace

SEISPH_PLUGIN(registry) {
    registry.add_constitutive(
        "tresca",
        "undrained clay: elastic-perfectly plastic, sqrt(J2) <= s_u (example plugin, built out of "
        "tree)",
        {
            real_param("young_modulus", "Pa", std::nullopt, "Young's modulus E")
                .range(0, INFINITY, true),
            real_param("poisson_ratio", "-", 0.49, "Poisson's ratio nu (undrained: close to 0.5)")
                .range(0, 0.5, false, true),
            real_param("undrained_strength", "Pa", std::nullopt, "undrained shear strength s_u")
                .range(0, INFINITY, true),
        },
        [](const ParamValues& p) { return std::make_unique<Tresca>(p); });
}
