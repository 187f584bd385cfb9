// rigid_wall: layers of fixed boundary particles around a box (base, side walls, lid) that
// keep the soil in. Each step the wall particles take a virtual state extrapolated from the
// soil around them (seisph/wall.hpp: stress after Adami et al. 2012 with the full tensor,
// velocity mirrored), so that soil next to a wall feels no spurious gap.
#include <algorithm>
#include <cmath>
#include <iterator>
#include <sstream>

#include "seisph/errors.hpp"
#include "seisph/plugin.hpp"
#include "seisph/registry.hpp"
#include "seisph/wall.hpp"

namespace {

using namespace seisph;

class RigidWall final : public Boundary {
  public:
    explicit RigidWall(const ParamValues& p) {
        box_lo_ = p.reals("min"), box_hi_ = p.reals("max");
        if (box_lo_.size() != box_hi_.size() || (box_lo_.size() != 0 && box_lo_.size() != kDim))
            throw InputError(
                "rigid_wall: min and max must both be given as [x, y], or both be left out");
        for (std::size_t d = 0; d < box_lo_.size(); ++d)
            if (!(box_hi_[d] > box_lo_[d]))
                throw InputError("rigid_wall: max must exceed min in every coordinate");
        for (const auto& s : p.strings("sides")) walls_.sides[wall_side_from_name(s)] = true;
        const bool free = p.string("slip") == "free_slip";
        for (int k = 0; k < wall_side_count; ++k) walls_.free_slip[k] = free;
        for (const auto& s : p.strings("free_slip_sides"))
            walls_.free_slip[wall_side_from_name(s)] = true;
        layers_ = static_cast<int>(p.integer("layers"));
        ex_.mirror_velocity = p.string("velocity") == "mirror";
        ex_.copy_velocity = p.string("velocity") == "copy";
        density_ = p.real("density");
    }

    unsigned phases() const override { return kPhasePreInteraction | kPhaseAfterKick; }

    void bind(ParticleStore& ps) override { ex_.normal = ps.add_field(field::normal, kDim); }

    void generate(ParticleStore& ps, const SceneInfo& scene, std::uint16_t group) override {
        Vec lo{}, hi{};
        wall_box(box_lo_, box_hi_, scene, lo, hi);
        walls_.lo = lo, walls_.hi = hi;
        walls_.layers = wall_layer_count(layers_, scene);
        walls_.density = wall_density(density_, scene);
        add_wall_layers(ps, walls_, group, scene.dx, ex_.normal);
        std::copy(std::begin(walls_.free_slip), std::end(walls_.free_slip),
                  std::begin(ex_.free_slip));
        std::ostringstream os;
        os << "rigid_wall: " << walls_.layers << " layers on";
        for (int k = 0; k < wall_side_count; ++k)
            if (walls_.sides[k])
                os << ' ' << wall_side_name(k)
                   << (walls_.free_slip[k] ? "(free-slip)" : "(no-slip)");
        os << (ex_.copy_velocity     ? ", copied velocity"
               : ex_.mirror_velocity ? ""
                                     : ", fixed velocity");
        os << ", box";
        for (int d = 0; d < kDim; ++d) os << (d ? " x [" : " [") << lo[d] << ", " << hi[d] << "]";
        describe_ = os.str();
    }

    // The stress before the force pass; the velocity again after the kick, so that the
    // velocity gradient of soil next to the wall sees the wall's response to this step.
    void pre_interaction(const BoundaryStep& st) override { extrapolate_wall(st, ex_, true); }
    void after_kick(const BoundaryStep& st) override { extrapolate_wall(st, ex_, false); }
    std::string describe() const override { return describe_; }

  private:
    std::vector<double> box_lo_, box_hi_;
    WallLayers walls_;
    WallExtrapolation ex_;  // fixed walls: zero wall velocity and acceleration
    int layers_ = 0;
    double density_ = 0;
    std::string describe_;
};

}  // namespace

SEISPH_PLUGIN(registry) {
    const std::vector<std::string> sides =
        kDim == 2 ? std::vector<std::string>{"bottom", "top", "left", "right"}
                  : std::vector<std::string>{"bottom", "top", "left", "right", "front", "back"};
    auto params = wall_box_params({"bottom", "left", "right"}, "walls to build");
    params.push_back(string_param("slip", "no_slip", {"no_slip", "free_slip"},
                                  "tangential condition on every side"));
    params.push_back(strings_param("free_slip_sides", std::vector<std::string>{}, sides,
                                   "sides that are free-slip regardless of slip"));
    params.push_back(string_param(
        "velocity", "mirror", {"mirror", "fixed", "copy"},
        "virtual velocity: mirrored soil velocity (slip condition at the face), the wall's "
        "own (zero: a clamp that also holds rotation, as for a cantilever), or the soil's "
        "copied (with slip = \"no_slip\": a symmetry plane for a field uniform across the face, "
        "as a plane wave travelling along it)"));
    registry.add_boundary(
        "rigid_wall", "fixed walls around a box: base, sides, lid; no-slip or free-slip",
        std::move(params), [](const ParamValues& p) { return std::make_unique<RigidWall>(p); });
}
