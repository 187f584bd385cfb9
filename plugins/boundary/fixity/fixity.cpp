// fixity: the shaking base. Layers of boundary particles under the soil (and optionally up
// the sides, as the walls of a shaking-table box) that move rigidly with the ground motion.
// Soil feels them through the paper's eq. 11 (after Hiraoka et al.):
//   V_B = (1 - beta) V_A + beta V_seismic,  beta = min(beta_max, 1 + d_B / d_A),
// declared to the engine as a pair modifier (PairModifier::eq11_virtual_velocity, with the
// fields beta_max, wall_distance and normal), which applies it per pair; the
// particles' stress is extrapolated from the soil with the base acceleration in the
// hydrostatic term (seisph/wall.hpp), so the soil above the base feels no gap.
#include <cmath>
#include <sstream>

#include "seisph/errors.hpp"
#include "seisph/plugin.hpp"
#include "seisph/registry.hpp"
#include "seisph/wall.hpp"

namespace {

using namespace seisph;

class Fixity final : public Boundary {
  public:
    explicit Fixity(const ParamValues& p) : beta_max_(p.real("beta_max")) {
        box_lo_ = p.reals("min"), box_hi_ = p.reals("max");
        if (box_lo_.size() != box_hi_.size() || (box_lo_.size() != 0 && box_lo_.size() != kDim))
            throw InputError(
                "fixity: min and max must both be given as [x, y], or both be left out");
        for (const auto& s : p.strings("sides")) walls_.sides[wall_side_from_name(s)] = true;
        layers_ = static_cast<int>(p.integer("layers"));
        density_ = p.real("density");
        walls_.kind = Kind::fixity;
        ex_.mirror_velocity = false;  // the particles carry the seismic velocity itself
    }

    unsigned phases() const override {
        return kPhasePreInteraction | kPhaseAfterKick | kPhasePostIntegration;
    }

    void bind(ParticleStore& ps) override {
        ex_.normal = ps.add_field(field::normal, kDim);
        f_beta_ = ps.add_field(field::beta_max, 1);
        f_depth_ = ps.add_field(field::wall_distance, 1);
    }

    // The soil sees these particles through eq. 11 (declared, the engine applies it per pair).
    PairModifier pair_modifier() const override {
        PairModifier m;
        m.type = PairModifier::Type::eq11_virtual_velocity;
        m.beta_max = f_beta_, m.wall_distance = f_depth_, m.normal = ex_.normal;
        return m;
    }

    void generate(ParticleStore& ps, const SceneInfo& scene, std::uint16_t group) override {
        Vec lo{}, hi{};
        wall_box(box_lo_, box_hi_, scene, lo, hi);
        walls_.lo = lo, walls_.hi = hi;
        walls_.layers = wall_layer_count(layers_, scene);
        walls_.density = wall_density(density_, scene);
        const std::size_t first = ps.size();
        add_wall_layers(ps, walls_, group, scene.dx, ex_.normal);
        for (std::size_t i = first; i < ps.size(); ++i) ps.data(f_beta_)[i] = beta_max_;
        std::ostringstream os;
        os << "fixity: " << walls_.layers << " layers on";
        for (int k = 0; k < wall_side_count; ++k)
            if (walls_.sides[k]) os << ' ' << wall_side_name(k);
        os << ", moving with the ground motion, eq. 11 with beta_max = " << beta_max_;
        describe_ = os.str();
    }

    void pre_interaction(const BoundaryStep& st) override {
        ex_.wall_velocity = st.base.vel;
        ex_.wall_acceleration = st.base.acc;
        extrapolate_wall(st, ex_, true);
    }
    // The soil's velocity gradient is taken at t + dt: the base velocity of that time.
    void after_kick(const BoundaryStep& st) override {
        const BaseMotion b = st.motion ? st.motion->at(st.t + st.dt) : BaseMotion{};
        set_velocity(st, b.vel);
    }
    // Rigid motion with the base: x = x0 + u_base(t + dt).
    void post_integration(const BoundaryStep& st) override {
        ParticleStore& ps = st.store;
        const FieldId fp = ps.require(field::pos), f0 = ps.require(field::pos0);
        for (std::uint32_t i : st.own)
            for (int d = 0; d < kDim; ++d) ps.data(fp, d)[i] = ps.data(f0, d)[i] + st.base.disp[d];
    }
    std::string describe() const override { return describe_; }

  private:
    static void set_velocity(const BoundaryStep& st, const Vec& v) {
        ParticleStore& ps = st.store;
        const FieldId fv = ps.require(field::vel);
        for (std::uint32_t i : st.own)
            for (int d = 0; d < kDim; ++d) ps.data(fv, d)[i] = v[d];
    }

    double beta_max_;
    std::vector<double> box_lo_, box_hi_;
    WallLayers walls_;
    WallExtrapolation ex_;
    int layers_ = 0;
    double density_ = 0;
    FieldId f_beta_ = -1, f_depth_ = -1;
    std::string describe_;
};

}  // namespace

SEISPH_PLUGIN(registry) {
    auto params =
        wall_box_params({"bottom"}, "layers to build (a shaking-table box: bottom, left, right)");
    params.push_back(
        real_param("beta_max", "-", 1.5, "cap of beta = 1 + d_B/d_A in eq. 11").range(1.0, 10.0));
    registry.add_boundary(
        "fixity",
        "shaking base: particle layers moving with the ground motion, eq. 11 virtual velocity",
        std::move(params), [](const ParamValues& p) { return std::make_unique<Fixity>(p); });
}
