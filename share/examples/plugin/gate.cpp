// gate: an example boundary plugin written outside the seisph tree. The retaining plate of a
// collapse experiment: a vertical wall of particle layers that holds the soil until
// lift_start and then lifts away at lift_speed, letting the column slump underneath it.
//
// It is built from the SDK's wall helpers only (seisph/wall.hpp), as rigid_wall and fixity
// are: add_wall_layers makes the plate (one side of a box whose face is the gate's face), and
// extrapolate_wall gives its particles the soil's state each step (Adami et al. 2012 stress,
// velocity mirrored about the plate's own velocity, so that a lifting no-slip plate drags the
// soil next to it upwards as a real plate does).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "seisph/errors.hpp"
#include "seisph/plugin.hpp"
#include "seisph/registry.hpp"
#include "seisph/wall.hpp"

namespace {

using namespace seisph;

class Gate final : public Boundary {
  public:
    explicit Gate(const ParamValues& p)
        : x_(p.real("x")),
          y_min_(p.real("y_min")),
          y_max_(p.real("y_max")),
          soil_left_(p.string("side") == "left"),
          speed_(p.real("lift_speed")),
          start_(p.real("lift_start")),
          layers_(static_cast<int>(p.integer("layers"))),
          free_slip_(p.string("slip") == "free_slip") {
        if (!(y_max_ > y_min_)) throw InputError("gate: y_max must exceed y_min");
    }

    // All three phases: the state before the forces, the velocity again after the kick (the
    // soil's velocity gradient is taken at t + dt), and the plate's own motion after the drift.
    unsigned phases() const override {
        return kPhasePreInteraction | kPhaseAfterKick | kPhasePostIntegration;
    }

    void bind(ParticleStore& ps) override { ex_.normal = ps.add_field(field::normal, kDim); }

    void generate(ParticleStore& ps, const SceneInfo& scene, std::uint16_t group) override {
        // The plate is one side of a box whose inner face is x: the right side when the soil is
        // on the left, and vice versa. Only the y extent of the box matters for a side wall.
        WallLayers w;
        const int side = soil_left_ ? wall_right : wall_left;
        w.sides[side] = true;
        w.free_slip[side] = ex_.free_slip[side] = free_slip_;
        w.lo = {soil_left_ ? x_ - scene.dx : x_, y_min_};
        w.hi = {soil_left_ ? x_ : x_ + scene.dx, y_max_};
        w.layers =
            layers_ > 0 ? layers_ : static_cast<int>(std::ceil(scene.support / scene.dx - 1e-9));
        for (const auto& b : scene.bodies) w.density = std::max(w.density, b.density);
        const std::size_t n = add_wall_layers(ps, w, group, scene.dx, ex_.normal);
        if (n == 0) throw InputError("gate: y_max - y_min is shorter than one particle spacing");
        std::ostringstream os;
        os << "gate: " << w.layers << " layers, face x = " << x_ << ", y [" << y_min_ << ", "
           << y_max_ << "], soil on the " << (soil_left_ ? "left" : "right")
           << (free_slip_ ? ", free-slip" : ", no-slip");
        if (speed_ > 0)
            os << ", lifting at " << speed_ << " m/s from t = " << start_ << " s";
        else
            os << ", fixed";
        describe_ = os.str();
    }

    // The plate's velocity enters the extrapolation: at rest it is a fixed wall; lifting, the
    // mirrored velocity is about (0, lift_speed), so a no-slip plate drags rather than brakes
    // the soil it slides past. Its acceleration is zero (an impulsive start at lift_start).
    void pre_interaction(const BoundaryStep& st) override {
        ex_.wall_velocity = velocity(st.t);
        extrapolate_wall(st, ex_, true);
    }
    void after_kick(const BoundaryStep& st) override {
        ex_.wall_velocity = velocity(st.t + st.dt);
        extrapolate_wall(st, ex_, false);
    }
    // Rigid translation from the generated positions, evaluated in closed form (st.t is
    // t + dt here), so no round-off accumulates over the steps.
    void post_integration(const BoundaryStep& st) override {
        const double lift = speed_ * std::max(0.0, st.t - start_);
        ParticleStore& ps = st.store;
        const FieldId fp = ps.require(field::pos), f0 = ps.require(field::pos0);
        double* y = ps.data(fp, kDim - 1);
        const double* y0 = ps.data(f0, kDim - 1);
        for (std::uint32_t i : st.own) y[i] = y0[i] + lift;
    }
    std::string describe() const override { return describe_; }

  private:
    Vec velocity(double t) const {
        Vec v{};
        if (t >= start_) v[kDim - 1] = speed_;
        return v;
    }

    double x_, y_min_, y_max_;
    bool soil_left_;
    double speed_, start_;
    int layers_;
    bool free_slip_;
    WallExtrapolation ex_;
    std::string describe_;
};

}  // namespace

SEISPH_PLUGIN(registry) {
    auto layers =
        int_param("layers", 0, "particle layers (0 = enough to cover the kernel support)");
    layers.range(0, 20);
    registry.add_boundary(
        "gate",
        "retaining plate that lifts away at a given speed (collapse experiments; example plugin, "
        "built out of tree)",
        {
            real_param("x", "m", std::nullopt, "x of the plate's face (the soil side)"),
            real_param("y_min", "m", 0.0, "lower end of the plate"),
            real_param("y_max", "m", std::nullopt, "upper end of the plate"),
            string_param("side", "left", {"left", "right"}, "side of the face the soil is on"),
            real_param("lift_speed", "m/s", std::nullopt,
                       "upward speed once lifting (0 = the plate stays)")
                .range(0, INFINITY),
            real_param("lift_start", "s", 0.0, "case time at which the plate starts to lift")
                .range(0, INFINITY),
            layers,
            string_param("slip", "no_slip", {"no_slip", "free_slip"},
                         "tangential condition on the face"),
        },
        [](const ParamValues& p) { return std::make_unique<Gate>(p); });
}
