// mu_i: the mu(I) rheology of dense granular flows (Jop, Forterre & Pouliquen 2006) in the
// elasto-viscoplastic form of Dunatunga & Kamrin (2015). The per-point update lives in mu_i.hpp;
// this file only declares the parameters and loops a batch.
//
// Defaults are Jop et al.'s glass beads (mu_s = tan 20.9 deg, mu_2 = tan 32.76 deg, I0 = 0.279,
// d = 0.5 mm, rho_s = 2450 kg/m^3), so that a case written for drucker_prager (which gives
// young_modulus and poisson_ratio) runs with `model = "mu_i"` alone; its drucker_prager keys are
// then ignored with a warning.
#include "mu_i.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "seisph/plugin.hpp"
#include "seisph/registry.hpp"

namespace {

using namespace seisph;
namespace mi = seisph::mu_i;

std::string num(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

class MuI final : public ConstitutiveModel {
  public:
    explicit MuI(const ParamValues& p) {
        const double E = p.real("young_modulus"), nu = p.real("poisson_ratio");
        mat_.K = E / (3 * (1 - 2 * nu));
        mat_.G = E / (2 * (1 + nu));
        mat_.mu_s = p.real("mu_s");
        mat_.mu_2 = p.real("mu_2");
        mat_.i0 = p.real("i0");
        mat_.d = p.real("grain_diameter");
        mat_.rho_s = p.real("grain_density");
        // A relation between two parameters cannot be a declared range: checked here, thrown as
        // std::invalid_argument (the registry turns it into a PluginError, exit code 2; see the
        // note in drucker_prager.cpp on why not an InputError built in a plugin).
        if (mat_.mu_2 < mat_.mu_s)
            throw std::invalid_argument("mu_2 (" + num(mat_.mu_2) + ") must not be below mu_s (" +
                                        num(mat_.mu_s) +
                                        "): mu(I) rises from mu_s at I = 0 to mu_2 as I grows");
    }

    void bind(ParticleStore& store) override { store.add_field(field::eps_p, 1); }

    ElasticModuli elastic() const override { return {mat_.K, mat_.G}; }
    // The static (I -> 0) strength as Mohr-Coulomb, for boundaries that stand for more of the
    // same material (free_field): tan(phi) = mu_s, no cohesion.
    ShearStrength strength() const override {
        return {true, 0.0, std::atan(mat_.mu_s)};
    }
    // Cohesionless: no tension to stabilise (a tensile trial separates, stress-free).
    ModelTraits traits() const override { return {false, false}; }

    void update(const StressBatch& b) override {
        const mi::Params mat = mat_;
        const double dt = b.dt;
        const std::size_t n = b.index.size();
        const std::uint32_t* idx = b.index.data();
        double* eps_p = b.store->data(b.store->require(field::eps_p));
#pragma omp parallel for schedule(static)
        for (std::size_t k = 0; k < n; ++k) {
            const std::uint32_t i = idx[k];
            const Sym3 d = strain_rate(b, i);
            const Sym3 de = {d.xx * dt, d.yy * dt, d.zz * dt, d.xy * dt, d.xz * dt, d.yz * dt};
            const mi::Step st = mi::update(load_stress(b, i), de, dt, mat);
            store_stress(b, i, st.stress);
            eps_p[i] += st.d_gamma_p;
        }
    }

  private:
    mi::Params mat_;
};

}  // namespace

SEISPH_PLUGIN(registry) {
    registry.add_constitutive(
        "mu_i",
        "mu(I) granular rheology (Jop et al. 2006), elasto-viscoplastic (Dunatunga & Kamrin "
        "2015): elastic below mu_s p, stress-free in tension",
        {
            real_param("young_modulus", "Pa", std::nullopt, "Young's modulus E")
                .range(0, INFINITY, true),
            real_param("poisson_ratio", "-", std::nullopt, "Poisson's ratio nu")
                .range(0.0, 0.5, false, true),
            real_param("mu_s", "-", 0.38,
                       "static friction coefficient mu(I -> 0) = sqrt(J2)/p on the yield cone "
                       "(Jop 2006 glass beads: tan 20.9 deg = 0.38)")
                .range(0, INFINITY, true),
            real_param("mu_2", "-", 0.64,
                       "limiting friction coefficient mu(I -> infinity), mu_2 >= mu_s (glass "
                       "beads: tan 32.76 deg = 0.64)")
                .range(0, INFINITY, true),
            real_param("i0", "-", 0.279, "inertial number scale I0 (glass beads: 0.279)")
                .range(0, INFINITY, true),
            real_param("grain_diameter", "m", 0.5e-3, "grain diameter d (glass beads: 0.5 mm)")
                .range(0, INFINITY, true),
            real_param("grain_density", "kg/m^3", 2450.0,
                       "grain (solid) density rho_s in I = gdot d / sqrt(p / rho_s) (glass "
                       "beads: 2450)")
                .range(0, INFINITY, true),
        },
        [](const ParamValues& p) { return std::make_unique<MuI>(p); });
}
