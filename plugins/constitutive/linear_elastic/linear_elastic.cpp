// linear_elastic: isotropic Hooke's law in rate form, sigma_dot = lambda tr(D) I + 2 mu D.
// With the engine's Jaumann rotation this is the hypo-elastic model used for the paper's
// geostatic stages and its PGA amplification check.
#include <cmath>

#include "seisph/errors.hpp"
#include "seisph/plugin.hpp"
#include "seisph/registry.hpp"

namespace {

using namespace seisph;

class LinearElastic final : public ConstitutiveModel {
  public:
    explicit LinearElastic(const ParamValues& p) {
        const double E = p.real("young_modulus"), nu = p.real("poisson_ratio");
        lambda_ = E * nu / ((1 + nu) * (1 - 2 * nu));
        mu_ = E / (2 * (1 + nu));
    }
    ElasticModuli elastic() const override { return {lambda_ + 2.0 * mu_ / 3.0, mu_}; }

    void update(const StressBatch& b) override {
        const double lam = lambda_, two_mu = 2 * mu_, dt = b.dt;
        const std::size_t n = b.index.size();
        const std::uint32_t* idx = b.index.data();
        double* const* s = b.s;
#pragma omp parallel for schedule(static)
        for (std::size_t k = 0; k < n; ++k) {
            const std::uint32_t i = idx[k];
            const Sym3 d = strain_rate(b, i);
            const double tr = d.trace() * lam;
            s[0][i] += dt * (tr + two_mu * d.xx);
            s[1][i] += dt * (tr + two_mu * d.yy);
            s[2][i] += dt * (tr + two_mu * d.zz);
            s[3][i] += dt * two_mu * d.xy;
            if constexpr (kDim == 3) {
                s[4][i] += dt * two_mu * d.xz;
                s[5][i] += dt * two_mu * d.yz;
            }
        }
    }

  private:
    double lambda_ = 0, mu_ = 0;
};

}  // namespace

SEISPH_PLUGIN(registry) {
    registry.add_constitutive(
        "linear_elastic",
        "isotropic linear elasticity (hypo-elastic rate form with Jaumann rotation)",
        {
            real_param("young_modulus", "Pa", std::nullopt, "Young's modulus E")
                .range(0, INFINITY, true),
            real_param("poisson_ratio", "-", std::nullopt, "Poisson's ratio nu")
                .range(0.0, 0.5, false, true),
        },
        [](const ParamValues& p) { return std::make_unique<LinearElastic>(p); });
}
