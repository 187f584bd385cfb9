// linear_elastic through the loader: Hooke's law in plane strain, one batch call.
#include <doctest/doctest.h>

#include "../../../tests/test_util.hpp"
#include "seisph/registry.hpp"

using namespace seisph;

TEST_CASE("linear_elastic: uniaxial strain and simple shear match Hooke's law") {
    Registry r;
    test::use_build_plugins(r);
    const double E = 1e8, nu = 0.3;
    ParamValues p;
    p.set("young_modulus", E);
    p.set("poisson_ratio", nu);
    auto model = r.make_constitutive("linear_elastic", p);
    const double G = E / (2 * (1 + nu)), lam = E * nu / ((1 + nu) * (1 - 2 * nu));
    CHECK(model->elastic().shear == doctest::Approx(G));
    CHECK(model->elastic().p_wave_modulus() == doctest::Approx(lam + 2 * G));

    ParticleStore ps;
    const FieldId fs = ps.add_field(field::stress, kStressComponents),
                  fl = ps.add_field(field::velgrad, kDim * kDim),
                  fr = ps.add_field(field::rho, 1, 2000);
    ps.append(Kind::soil, 0, 0);
    ps.append(Kind::soil, 0, 0);
    // particle 0: uniaxial strain rate d_yy = -1e-3 /s; particle 1: simple shear dv_x/dy = 2e-3 /s
    ps.data(fl, 3)[0] = -1e-3;
    ps.data(fl, 1)[1] = 2e-3;
    StressBatch b;
    b.store = &ps;
    const std::vector<std::uint32_t> idx = {0, 1};
    b.index = idx;
    b.dt = 0.5;
    for (int k = 0; k < kStressComponents; ++k) b.s[k] = ps.data(fs, k);
    for (int k = 0; k < kDim * kDim; ++k) b.L[k] = ps.data(fl, k);
    b.rho = ps.data(fr);
    model->update(b);
    const double eps = -0.5e-3;
    CHECK(ps.data(fs, 1)[0] == doctest::Approx((lam + 2 * G) * eps));
    CHECK(ps.data(fs, 0)[0] == doctest::Approx(lam * eps));
    CHECK(ps.data(fs, 2)[0] ==
          doctest::Approx(lam * eps));  // plane strain: sigma_zz = nu (sxx + syy)
    CHECK(ps.data(fs, 2)[0] == doctest::Approx(nu * (ps.data(fs, 0)[0] + ps.data(fs, 1)[0])));
    CHECK(ps.data(fs, 3)[1] == doctest::Approx(G * 1e-3));  // tau = G gamma, gamma = 2e-3 * 0.5
    CHECK(ps.data(fs, 0)[1] == doctest::Approx(0.0));
}
