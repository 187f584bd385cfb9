// clamp: soil particles inside a box, held where they started (zero velocity, original
// position) while they keep their own stress. Unlike a rigid wall, whose particles carry a
// stress extrapolated from the soil, the held particles are strained by their moving
// neighbours through the same constitutive model as the rest of the body: the clamp of Gray,
// Monaghan & Swift (2001, the oscillating plate), whose plate runs on into the clamp. Because
// every particle's stress then comes from its own strain, the discrete stiffness stays
// symmetric (tests/verification/test_plate_spectrum.cpp); an extrapolated-stress clamp is not.
//
// The box must hold soil at generation: the clamp adopts those particles (they join its group,
// and stay soil: the constitutive model, the artificial stress and the post-processing treat
// them as the body's), it generates none of its own.
#include <cmath>
#include <sstream>

#include "seisph/errors.hpp"
#include "seisph/plugin.hpp"
#include "seisph/registry.hpp"

namespace {

using namespace seisph;

class Clamp final : public Boundary {
  public:
    explicit Clamp(const ParamValues& p) : lo_(p.reals("min")), hi_(p.reals("max")) {
        for (int d = 0; d < kDim; ++d)
            if (!(hi_[d] > lo_[d]))
                throw InputError("clamp: max must exceed min in every coordinate");
    }

    unsigned phases() const override { return kPhaseAfterKick | kPhasePostIntegration; }

    void generate(ParticleStore& ps, const SceneInfo&, std::uint16_t group) override {
        const FieldId fx = ps.require(field::pos);
        std::size_t n = 0;
        for (std::size_t i = 0; i < ps.size(); ++i) {
            if (ps.kind[i] != Kind::soil) continue;
            bool inside = true;
            for (int d = 0; d < kDim; ++d) {
                const double x = ps.data(fx, d)[i];
                inside = inside && x >= lo_[d] && x <= hi_[d];
            }
            if (inside) ps.group[i] = group, ++n;
        }
        if (n == 0) {
            std::ostringstream os;
            os << "clamp: no soil particle lies in the box [" << lo_[0] << ", " << hi_[0] << "] x ["
               << lo_[1] << ", " << hi_[1] << "]; the clamp holds soil that a body puts there";
            throw InputError(os.str());
        }
        std::ostringstream os;
        os << "clamp: " << n << " soil particles held in [" << lo_[0] << ", " << hi_[0] << "] x ["
           << lo_[1] << ", " << hi_[1] << "], stress from their own strain";
        describe_ = os.str();
    }

    // Zero velocity before the velocity gradient is taken, so that the held particles' strain
    // rate and their neighbours' see the clamp at rest.
    void after_kick(const BoundaryStep& st) override { hold(st, false); }
    // Back to the original position after the drift (which XSPH may have moved them in).
    void post_integration(const BoundaryStep& st) override { hold(st, true); }
    std::string describe() const override { return describe_; }

  private:
    static void hold(const BoundaryStep& st, bool position) {
        ParticleStore& ps = st.store;
        const FieldId fv = ps.require(field::vel), fx = ps.require(field::pos),
                      f0 = ps.require(field::pos0);
        for (std::uint32_t i : st.own)
            for (int d = 0; d < kDim; ++d) {
                ps.data(fv, d)[i] = 0.0;
                if (position) ps.data(fx, d)[i] = ps.data(f0, d)[i];
            }
    }

    std::vector<double> lo_, hi_;
    std::string describe_;
};

}  // namespace

SEISPH_PLUGIN(registry) {
    registry.add_boundary("clamp",
                          "soil particles in a box held in place, stressed by their own strain (a "
                          "cantilever's clamp)",
                          {reals_param("min", "m", std::nullopt, kDim,
                                       "lower-left corner of the box of soil to hold"),
                           reals_param("max", "m", std::nullopt, kDim,
                                       "upper-right corner of the box of soil to hold")},
                          [](const ParamValues& p) { return std::make_unique<Clamp>(p); });
}
