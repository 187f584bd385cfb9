// drucker_prager: elastic-perfectly plastic Drucker-Prager soil with non-associated flow and
// Bui et al. (2008)'s tension-cracking and scaling-back corrections, the model of the
// paper's eqs. 6-10. The per-point algorithm lives in drucker_prager.hpp; this file only
// declares the parameters and loops a batch.
#include "drucker_prager.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>

#include "seisph/plugin.hpp"
#include "seisph/registry.hpp"

namespace {

using namespace seisph;
namespace dp = seisph::drucker_prager;

std::string deg(double rad) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", rad * 180 / std::numbers::pi);
    return buf;
}

dp::FitKind parse_fit(const std::string& s) {
    if (s == "compression_cone") return dp::FitKind::compression_cone;
    if (s == "extension_cone") return dp::FitKind::extension_cone;
    if (s == "plane_strain") return dp::FitKind::plane_strain;
    throw std::invalid_argument("fit = \"" + s +
                                "\" is not one of plane_strain, compression_cone, extension_cone");
}

class DruckerPrager final : public ConstitutiveModel {
  public:
    explicit DruckerPrager(const ParamValues& p) {
        const double E = p.real("young_modulus"), nu = p.real("poisson_ratio");
        const double phi = p.real("friction_angle");  // rad (declared in deg)
        const double c = p.has("cohesion") ? p.real("cohesion") : 0.0;
        cohesive_ = c > 0;
        cohesion_ = c, friction_ = phi;
        const double psi = p.has("dilatancy_angle") ? p.real("dilatancy_angle") : 0.0;
        const std::string fit = p.has("fit") ? p.string("fit") : "plane_strain";
        // psi > phi would dilate more than the friction can mobilise; the declared range cannot
        // refer to another parameter, so check it here. Thrown as std::invalid_argument, which
        // the registry turns into a PluginError (an InputError, exit code 2) built in core: an
        // InputError built here would carry this library's (hidden-visibility) vtable, and the
        // CLI handles it after the registry has unloaded the library (a crash in what()).
        if (psi > phi + 1e-12)
            throw std::invalid_argument("dilatancy_angle (" + deg(psi) +
                                        " deg) must not exceed friction_angle (" + deg(phi) +
                                        " deg)");
        const dp::Fit f = dp::fit(phi, c, parse_fit(fit));
        mat_.K = E / (3 * (1 - 2 * nu));
        mat_.G = E / (2 * (1 + nu));
        mat_.alpha = f.alpha;
        mat_.k = f.k;
        mat_.sin_psi = std::sin(psi);
    }

    void bind(ParticleStore& store) override { store.add_field(field::eps_p, 1); }

    ElasticModuli elastic() const override { return {mat_.K, mat_.G}; }
    ShearStrength strength() const override { return {true, cohesion_, friction_}; }
    // A cohesive soil carries tension, where SPH particles clump (tensile instability): ask
    // for the artificial stress then. Stress regularisation is not requested: in the
    // geostatic check it let sigma_xx drift (see the notes in engine.cpp).
    ModelTraits traits() const override { return {cohesive_, false}; }

    void update(const StressBatch& b) override {
        const dp::Params mat = mat_;
        const double dt = b.dt;
        const std::size_t n = b.index.size();
        const std::uint32_t* idx = b.index.data();
        double* eps_p = b.store->data(b.store->require(field::eps_p));
#pragma omp parallel for schedule(static)
        for (std::size_t k = 0; k < n; ++k) {
            const std::uint32_t i = idx[k];
            const Sym3 d = strain_rate(b, i);
            const Sym3 de = {d.xx * dt, d.yy * dt, d.zz * dt, d.xy * dt, d.xz * dt, d.yz * dt};
            double dep = 0;
            store_stress(b, i, dp::update(load_stress(b, i), de, mat, &dep));
            eps_p[i] += dep;
        }
    }

  private:
    dp::Params mat_;
    bool cohesive_ = false;
    double cohesion_ = 0, friction_ = 0;  // Pa, rad
};

}  // namespace

SEISPH_PLUGIN(registry) {
    registry.add_constitutive(
        "drucker_prager",
        "Drucker-Prager elasto-plasticity, non-associated flow, Bui et al. (2008) stress "
        "corrections",
        {
            real_param("young_modulus", "Pa", std::nullopt, "Young's modulus E")
                .range(0, INFINITY, true),
            real_param("poisson_ratio", "-", std::nullopt, "Poisson's ratio nu")
                .range(0.0, 0.5, false, true),
            real_param("friction_angle", "deg", std::nullopt, "Mohr-Coulomb friction angle phi")
                .range(0.0, 90.0, false, true),
            real_param("cohesion", "Pa", 0.0, "Mohr-Coulomb cohesion c").range(0, INFINITY),
            real_param("dilatancy_angle", "deg", 0.0, "dilatancy angle psi, 0 <= psi <= phi")
                .range(0.0, 90.0, false, true),
            string_param("fit", std::string("plane_strain"),
                         {"plane_strain", "compression_cone", "extension_cone"},
                         "how the cone (alpha, k) is matched to Mohr-Coulomb (phi, c)"),
        },
        [](const ParamValues& p) { return std::make_unique<DruckerPrager>(p); });
}
