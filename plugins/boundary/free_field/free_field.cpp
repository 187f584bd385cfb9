// free_field: absorbing lateral boundaries for seismic runs. Beside each side of the soil a
// one-dimensional soil column (the free field: the motion the site would have without the
// slope) is computed under the same base motion; the side particles then impose on the soil
// the free-field traction plus viscous dashpots on the difference of motion (Lysmer & Kuhlemeyer
// 1969), the scheme of FLAC/OpenSees free-field boundaries:
//   t = sigma_ff n - rho Vp ((v - v_ff) . n) n - rho Vs ((v - v_ff) . t) t.
// The side particles copy the soil's velocity (no kinematic constraint, so outgoing waves are
// not reflected by a rigid side) and carry a stress whose average with the adjacent soil's is
// the stress that exerts t. The free-field stress is the K0 geostatic state plus the column's
// dynamic stress; the column is a staggered finite-difference shear/compression beam on the
// soil's own elastic moduli, advanced with the engine's step.
//
// The column's plasticity: by default (column = "drucker_prager") every cell carries the full
// stress state, geostatic plus dynamic, and advances it with the soil's Drucker-Prager cone
// (Bui et al. 2008, fitted in plane strain to the soil's c and phi; the return mapping of the
// drucker_prager plugin) under the 1D column's kinematics (eps_xx = eps_zz = 0). The side
// particles then carry the column's own horizontal stress. Under cyclic plastic shearing that
// stress does not stay at K0 sigma_v: in the shaken Table 3 slopes the level crest's soil goes
// from sigma_xx = 0.33 sigma_v to 0.55-0.64 sigma_v. A column held at K0 sigma_v (the
// "mohr_coulomb_shear" column: elastic, only |tau| capped at c + sigma_v tan phi, as before
// 2026-12-18) then pushes less than the soil beside it, the soil creeps out into the side
// under every cycle, and a shear band forms along the side face that thins with dx (plastic
// strain 0.3 / 1.0 / > 2 at dx = 0.2 / 0.1 / 0.05 m in the 40 deg case) until the finest
// level blew up. This is how FLAC's free field works too: the column is the same material.
#include <cmath>
#include <sstream>

#include "../../constitutive/drucker_prager/drucker_prager.hpp"
#include "seisph/errors.hpp"
#include "seisph/geometry.hpp"
#include "seisph/plugin.hpp"
#include "seisph/registry.hpp"
#include "seisph/tensor.hpp"
#include "seisph/wall.hpp"

namespace {

using namespace seisph;

// One free-field column: nodes j = 0..n at y_base + j dy carry velocities (j = 0 is the base);
// cells j + 1/2 carry the dynamic shear stress tau and normal stress syy.
struct Column {
    double y_base = 0, dy = 0, height = 0;
    double rho = 0, G = 0, M = 0, lambda = 0, k0 = 0;
    std::vector<double> vx, vy, tau, syy;
    std::vector<double> tau_max;  ///< Mohr-Coulomb shear strength per cell (empty = elastic)
    // The Drucker-Prager column (dp = true): the full stress of each cell, and its geostatic
    // part; tau and syy above are then the dynamic parts s.xy and s.yy - geo.yy.
    bool dp = false;
    drucker_prager::Params cone{};
    std::vector<Sym3> s, geo;
    std::vector<double> tau_v, syy_v;  ///< Rayleigh viscous stresses per cell (damped stages)

    void init(double yb, double h, double dy_target) {
        y_base = yb, height = h;
        const int n = std::max(2, static_cast<int>(std::lround(h / dy_target)));
        dy = h / n;
        vx.assign(n + 1, 0.0), vy.assign(n + 1, 0.0), tau.assign(n, 0.0), syy.assign(n, 0.0);
    }
    // Symplectic step of the 1D wave equations: velocities from stresses, then stresses.
    void step(double dt, const Vec& base_vel) {
        const std::size_t n = tau.size();
        for (std::size_t j = 1; j <= n; ++j) {
            const double up_t = j < n ? tau[j] : 0.0, up_s = j < n ? syy[j] : 0.0;  // free surface
            const double mass = j < n ? rho * dy : 0.5 * rho * dy;
            vx[j] += dt * (up_t - tau[j - 1]) / mass;
            vy[j] += dt * (up_s - syy[j - 1]) / mass;
        }
        vx[0] = base_vel[0], vy[0] = base_vel[1];
        stresses(dt);
    }
    // The cells' stresses from the new velocities: elastic with |tau| capped, or the
    // Drucker-Prager update of the full state under eps_xx = eps_zz = 0, with the Jaumann
    // rotation of the column's spin W_xy = dvx/dy / 2 (as the soil's).
    void stresses(double dt) {
        const std::size_t n = tau.size();
        if (dp) {
            double d_eps_p = 0;
            for (std::size_t j = 0; j < n; ++j) {
                const double gxy = (vx[j + 1] - vx[j]) / dy, eyy = (vy[j + 1] - vy[j]) / dy;
                Sym3 t = s[j];
                jaumann_rotate(t, 0.5 * gxy, 0, 0, dt);
                const Sym3 d_eps{0, eyy * dt, 0, 0.5 * gxy * dt, 0, 0};
                s[j] = drucker_prager::update(t, d_eps, cone, &d_eps_p);
                tau[j] = s[j].xy, syy[j] = s[j].yy - geo[j].yy;
            }
            return;
        }
        for (std::size_t j = 0; j < n; ++j) {
            tau[j] += dt * G * (vx[j + 1] - vx[j]) / dy;
            syy[j] += dt * M * (vy[j + 1] - vy[j]) / dy;
            if (!tau_max.empty()) tau[j] = std::clamp(tau[j], -tau_max[j], tau_max[j]);
        }
    }
    // The DP column's horizontal stress less its geostatic part, at s (node units), linear
    // between the cell centres as at_cells.
    double sxx_dynamic(double s_nodes) const {
        return lerp(s.size(), s_nodes - 0.5, [&](std::size_t j) { return s[j].xx - geo[j].xx; });
    }
    // Rayleigh damping, as the soil gets it (Engine::rayleigh): the viscous stresses beta_K G
    // dvx/dy and beta_K M dvy/dy from the current velocities ...
    void viscous(double beta) {
        const std::size_t n = tau.size();
        tau_v.resize(n), syy_v.resize(n);
        for (std::size_t j = 0; j < n; ++j) {
            tau_v[j] = beta * G * (vx[j + 1] - vx[j]) / dy;
            syy_v[j] = beta * M * (vy[j + 1] - vy[j]) / dy;
        }
    }
    // ... in the momentum equation, and the mass part alpha_M on the velocity relative to the
    // base, semi-implicit; otherwise step().
    void step_damped(double dt, const Vec& base_vel, double alpha, double beta) {
        const std::size_t n = tau.size();
        viscous(beta);
        const double damp = 1.0 / (1.0 + alpha * dt);
        for (std::size_t j = 1; j <= n; ++j) {
            const double up_t = j < n ? tau[j] + tau_v[j] : 0.0,
                         up_s = j < n ? syy[j] + syy_v[j] : 0.0;
            const double mass = j < n ? rho * dy : 0.5 * rho * dy;
            vx[j] = (vx[j] + dt * (up_t - tau[j - 1] - tau_v[j - 1]) / mass +
                     alpha * dt * base_vel[0]) *
                    damp;
            vy[j] = (vy[j] + dt * (up_s - syy[j - 1] - syy_v[j - 1]) / mass +
                     alpha * dt * base_vel[1]) *
                    damp;
        }
        vx[0] = base_vel[0], vy[0] = base_vel[1];
        stresses(dt);
    }
    // Linear interpolation of node values (velocities) and of cell values (stresses).
    // Linear interpolation of f(0 .. n-1) at the fractional index c, clamped to the ends.
    template <class F>
    static double lerp(std::size_t n, double c, F f) {
        c = std::clamp(c, 0.0, static_cast<double>(n - 1));
        const std::size_t j = std::min(static_cast<std::size_t>(c), n - 2);
        const double w = c - j;
        return (1 - w) * f(j) + w * f(j + 1);
    }
    static double at_nodes(const std::vector<double>& f, double s) {
        return lerp(f.size(), s, [&](std::size_t j) { return f[j]; });
    }
    static double at_cells(const std::vector<double>& f, double s) {
        return at_nodes(f, std::clamp(s - 0.5, 0.0, static_cast<double>(f.size() - 1)));
    }
};

class FreeField final : public Boundary {
  public:
    explicit FreeField(const ParamValues& p)
        : dashpots_(p.boolean("dashpots")), no_tension_(p.boolean("no_tension")) {
        if constexpr (kDim != 2)
            throw InputError("free_field supports 2D only; this case is 3D ([case] dimension = 3)");
        for (const auto& s : p.strings("sides")) {
            const int k = wall_side_from_name(s);
            if (k != wall_left && k != wall_right)
                throw InputError("free_field: sides must be \"left\" and/or \"right\", not \"" + s +
                                 "\"");
            walls_.sides[k] = true;
        }
        layers_ = static_cast<int>(p.integer("layers"));
        k0_ = p.real("k0");
        friction_ = p.real("friction_angle");  // declared in deg, held in rad (ParamValues)
        cohesion_ = p.real("cohesion");
        dp_column_ = p.string("column") == "drucker_prager";
        dilatancy_ = p.real("dilatancy_angle");
        walls_.kind = Kind::free_field;
        ex_.copy_velocity = true;
    }

    unsigned phases() const override {
        return kPhasePreInteraction | kPhaseAfterKick | kPhasePostIntegration;
    }

    void bind(ParticleStore& ps) override {
        ex_.normal = ps.add_field(field::normal, kDim);
        f_side_ = ps.add_field("free_field_side", 1);
    }

    void generate(ParticleStore& ps, const SceneInfo& scene, std::uint16_t group) override {
        if constexpr (kDim != 2)
            throw InputError("free_field supports 2D only; this case is 3D ([case] dimension = 3)");
        if (scene.bodies.empty()) throw InputError("free_field: no bodies");
        Vec lo{}, hi{};
        lo.fill(INFINITY), hi.fill(-INFINITY);
        for (const auto& b : scene.bodies)
            for (int d = 0; d < kDim; ++d)
                lo[d] = std::min(lo[d], b.lo[d]), hi[d] = std::max(hi[d], b.hi[d]);
        const BodyInfo& mat = scene.bodies.front();
        const double nu = mat.elastic.poisson();
        const int L =
            layers_ > 0 ? layers_ : static_cast<int>(std::ceil(scene.support / scene.dx - 1e-9));
        std::ostringstream os;
        os << "free_field: " << L << " layers,";
        for (int side : {wall_left, wall_right}) {
            if (!walls_.sides[side]) continue;
            // Height of the soil at this side: the highest lattice point inside a body in the
            // outermost column.
            const double xs = side == wall_left ? lo[0] + 0.5 * scene.dx : hi[0] - 0.5 * scene.dx;
            double top = lo[1];
            for (const auto& b : scene.bodies)
                for (double y = lo[1] + 0.5 * scene.dx; y < hi[1]; y += scene.dx)
                    if (point_in_polygon({xs, y}, b.polygon))
                        top = std::max(top, y + 0.5 * scene.dx);
            Column& c = columns_[side == wall_left ? 0 : 1];
            c.rho = mat.density, c.G = mat.elastic.shear, c.M = mat.elastic.p_wave_modulus();
            c.lambda = c.M - 2 * c.G;
            c.k0 = k0_ > 0 ? k0_ : nu / (1 - nu);
            c.init(lo[1], top - lo[1], scene.dx);
            // Strength of the column: as configured, else that of the soil's plastic model.
            double phi = friction_, coh = cohesion_;  // rad, Pa
            if (phi < 0 || coh < 0) {
                const bool from_soil = mat.strength.defined;
                if (phi < 0) phi = from_soil ? mat.strength.friction_angle : 0.0;
                if (coh < 0) coh = from_soil ? mat.strength.cohesion : 0.0;
            }
            const double g = -scene.gravity[kDim - 1];
            const double phi_deg = phi * 180.0 / M_PI, psi_deg = dilatancy_ * 180.0 / M_PI;
            if ((phi > 0 || coh > 0) && dp_column_) {
                if (dilatancy_ > phi)
                    throw InputError("free_field: dilatancy_angle (" + std::to_string(psi_deg) +
                                     " deg) must not exceed the friction angle (" +
                                     std::to_string(phi_deg) + " deg)");
                // The soil's cone, in plane strain, the whole stress of every cell.
                const drucker_prager::Fit f =
                    drucker_prager::fit(phi, coh, drucker_prager::FitKind::plane_strain);
                c.dp = true;
                c.cone = {mat.elastic.bulk, c.G, f.alpha, f.k,
                          std::sin(dilatancy_)};
                c.s.resize(c.tau.size()), c.geo.resize(c.tau.size());
                for (std::size_t j = 0; j < c.tau.size(); ++j) {
                    const double sv = -c.rho * g * (c.height - (j + 0.5) * c.dy);
                    c.geo[j] = Sym3{c.k0 * sv, sv, c.k0 * sv, 0, 0, 0};
                    c.s[j] = c.geo[j];
                }
            } else if (phi > 0 || coh > 0) {
                // Elastic-perfectly plastic in shear on horizontal planes: |tau| <= c + sigma_v
                // tan(phi), sigma_v the geostatic vertical stress at the cell centre.
                c.tau_max.resize(c.tau.size());
                for (std::size_t j = 0; j < c.tau.size(); ++j) {
                    const double depth = c.height - (j + 0.5) * c.dy;
                    c.tau_max[j] = coh + c.rho * g * depth * std::tan(phi);
                }
            }
            WallLayers w = walls_;
            for (int k = 0; k < wall_side_count; ++k) w.sides[k] = k == side;
            w.lo = lo, w.hi = {hi[0], top};
            w.layers = L;
            w.density = mat.density;
            const std::size_t first = ps.size();
            add_wall_layers(ps, w, group, scene.dx, ex_.normal);
            for (std::size_t i = first; i < ps.size(); ++i)
                ps.data(f_side_)[i] = side == wall_left ? 0.0 : 1.0;
            os << ' ' << wall_side_name(side) << " (column " << c.height << " m, Vs "
               << std::sqrt(c.G / c.rho) << " m/s, K0 " << c.k0;
            if (c.dp)
                os << ", Drucker-Prager c " << coh << " Pa, phi " << phi_deg << " deg, psi "
                   << psi_deg << " deg)";
            else if (c.tau_max.empty())
                os << ", elastic)";
            else
                os << ", |tau| <= " << coh << " Pa + sigma_v tan " << phi_deg << " deg)";
        }
        os << (dashpots_ ? ", Lysmer dashpots" : ", no dashpots");
        os << "; soil that crosses a side face is put back on it";
        face_[0] = lo[0], face_[1] = hi[0], dx_ = scene.dx;
        gravity_ = -scene.gravity[kDim - 1];
        describe_ = os.str();
    }

    void pre_interaction(const BoundaryStep& st) override { impose(st, true); }
    void after_kick(const BoundaryStep& st) override { impose(st, false); }
    // The columns advance to t + dt; the side particles ride on the base (x = x0 + u_base),
    // as the free field does: left in place, the soil shaken with the base would run into them.
    void post_integration(const BoundaryStep& st) override {
        const bool damped = st.rayleigh_alpha > 0 || st.rayleigh_beta > 0;
        for (int s = 0; s < 2; ++s)
            if (!columns_[s].tau.empty()) {
                if (damped)
                    columns_[s].step_damped(st.dt, st.base.vel, st.rayleigh_alpha,
                                            st.rayleigh_beta);
                else
                    columns_[s].step(st.dt, st.base.vel);
            }
        ParticleStore& ps = st.store;
        const FieldId fp = ps.require(field::pos), f0 = ps.require(field::pos0);
        for (std::uint32_t i : st.own)
            for (int d = 0; d < kDim; ++d) ps.data(fp, d)[i] = ps.data(f0, d)[i] + st.base.disp[d];
        contain_soil(st);
    }
    std::string describe() const override { return describe_; }

    // The columns' dynamic state is the only state outside the particle store.
    void save_state(std::vector<std::uint8_t>& out) const override {
        StateWriter w{out};
        for (const Column& c : columns_) {
            w.put_vector(c.vx), w.put_vector(c.vy), w.put_vector(c.tau), w.put_vector(c.syy);
            if (c.dp) {  // the DP column's full stresses (xx, yy, zz, xy), bit for bit
                std::vector<double> comp(4 * c.s.size());
                for (std::size_t j = 0; j < c.s.size(); ++j)
                    comp[4 * j] = c.s[j].xx, comp[4 * j + 1] = c.s[j].yy,
                             comp[4 * j + 2] = c.s[j].zz, comp[4 * j + 3] = c.s[j].xy;
                w.put_vector(comp);
            }
        }
    }
    void load_state(std::span<const std::uint8_t> in) override {
        StateReader r{in};
        for (Column& c : columns_) {
            auto vx = r.get_vector<double>(), vy = r.get_vector<double>();
            auto tau = r.get_vector<double>(), syy = r.get_vector<double>();
            if (vx.size() != c.vx.size() || vy.size() != c.vy.size() ||
                tau.size() != c.tau.size() || syy.size() != c.syy.size())
                throw std::runtime_error(
                    "free_field: the checkpointed columns do not match this case's");
            c.vx = std::move(vx), c.vy = std::move(vy), c.tau = std::move(tau),
            c.syy = std::move(syy);
            if (c.dp) {
                auto comp = r.get_vector<double>();
                if (comp.size() != 4 * c.s.size())
                    throw std::runtime_error(
                        "free_field: the checkpointed column stresses do not match this case's");
                for (std::size_t j = 0; j < c.s.size(); ++j)
                    c.s[j] =
                        Sym3{comp[4 * j], comp[4 * j + 1], comp[4 * j + 2], comp[4 * j + 3], 0, 0};
            }
        }
        if (!r.done())
            throw std::runtime_error("free_field: unexpected bytes after the column state");
    }

  private:
    // The free field stands for the soil that continues beyond the model: nothing flows into
    // it. The side particles carry a prescribed stress, not a pressure that grows with
    // penetration, so under strong shaking a soil particle can be pushed through the layers
    // and leave the domain. A soil particle that crosses a side face is put back on the face
    // (which moves with the base) and loses its velocity into the column, relative to the
    // base. "Put back" is a reflection about the face, limited to dx/2 inside it: projecting
    // onto the face itself would stack particles at one x, where pairs can coincide. Particles that
    // stay inside are untouched, so the wave transmission is unchanged.
    void contain_soil(const BoundaryStep& st) {
        ParticleStore& ps = st.store;
        const FieldId fp = ps.require(field::pos), fv = ps.require(field::vel);
        double* x = ps.data(fp, 0);
        double* vx = ps.data(fv, 0);
        const Kind* kind = ps.kind.data();
        const std::size_t n = ps.owned();
        const bool left = !columns_[0].tau.empty(), right = !columns_[1].tau.empty();
        const double xl = face_[0] + st.base.disp[0], xr = face_[1] + st.base.disp[0],
                     vb = st.base.vel[0];
        for (std::size_t i = 0; i < n; ++i) {
            if (kind[i] != Kind::soil) continue;
            if (left && x[i] < xl) {
                x[i] = std::min(2 * xl - x[i], xl + 0.5 * dx_);
                vx[i] = std::max(vx[i], vb);
            } else if (right && x[i] > xr) {
                x[i] = std::max(2 * xr - x[i], xr - 0.5 * dx_);
                vx[i] = std::min(vx[i], vb);
            }
        }
    }

    void impose(const BoundaryStep& st, bool with_stress) {
        extrapolate_wall(st, ex_,
                         with_stress);  // velocity copied from the soil, stress extrapolated
        ParticleStore& ps = st.store;
        const FieldId fp = ps.require(field::pos), fv = ps.require(field::vel),
                      fs = ps.require(field::stress);
        const double* side = ps.data(f_side_);
        if (!with_stress) return;
        // With Rayleigh damping the side particles carry the columns' viscous stress too: the
        // soil's momentum equation sees its own (Engine::add_viscous_stress), and the two sides of
        // the face stay consistent.
        const bool viscous = st.rayleigh_beta > 0;
        if (viscous)
            for (Column& c : columns_)
                if (!c.tau.empty()) c.viscous(st.rayleigh_beta);
        for (std::uint32_t i : st.own) {
            const Column& c = columns_[side[i] > 0.5 ? 1 : 0];
            const double s = (ps.data(fp, 1)[i] - c.y_base) / c.dy;  // position in node units
            const double depth = std::max(0.0, c.y_base + c.height - ps.data(fp, 1)[i]);
            double syy_dyn = Column::at_cells(c.syy, s), sxy_ff = Column::at_cells(c.tau, s);
            if (viscous)
                syy_dyn += Column::at_cells(c.syy_v, s), sxy_ff += Column::at_cells(c.tau_v, s);
            // (the viscous part of sigma_xx is beta_K lambda eps_yy' = lambda/M times syy_v)
            const double sxx_ff =
                c.k0 * (-c.rho * gravity_ * depth) +
                (c.dp ? c.sxx_dynamic(s) +
                            (viscous ? c.lambda / c.M * Column::at_cells(c.syy_v, s) : 0.0)
                      : c.lambda / c.M * syy_dyn);
            // outward normal of the soil at this side: opposite of the particles' normal
            const double sgn = -ps.data(ex_.normal, 0)[i];
            double sxx_ext = sxx_ff, sxy_ext = sxy_ff;
            if (dashpots_) {
                const double dvx = ps.data(fv, 0)[i] - Column::at_nodes(c.vx, s);
                const double dvy = ps.data(fv, 1)[i] - Column::at_nodes(c.vy, s);
                sxx_ext -= sgn * c.rho * std::sqrt(c.M / c.rho) * dvx;
                sxy_ext -= sgn * c.rho * std::sqrt(c.G / c.rho) * dvy;
            }
            // no_tension (soils with a strength envelope): the free field cannot pull the soil,
            // nor shear it beyond the column's strength. Where the slope moves away from a side
            // faster than the free field (a sliding mass that reaches it, a crest pulled
            // downslope), the dashpot alone would hold the soil there in tension, and SPH soil
            // in tension opens and clumps (the dx = 0.05 m slope blew up so, in the top metre
            // beside its right side). The normal traction is capped at zero (the soil
            // separates from the free field, as a tension crack would open) and, for the
            // mohr_coulomb_shear columns, the shear traction at their |tau| cap. An elastic
            // soil carries tension by definition and is left alone.
            if (no_tension_ && (c.dp || !c.tau_max.empty())) {
                sxx_ext = std::min(sxx_ext, 0.0);
                if (!c.tau_max.empty()) {
                    const double cap = Column::at_cells(c.tau_max, s);
                    sxy_ext = std::clamp(sxy_ext, -cap, cap);
                }
            }
            // The side particles carry the target stress itself. (Mirroring it about the soil's,
            // 2 sigma_ext - sigma_soil, would put exactly sigma_ext at the interface, but it
            // feeds the soil's own stress noise back with the opposite sign and went unstable
            // in the Tang slope once the dashpots acted.)
            ps.data(fs, 0)[i] = sxx_ext;
            ps.data(fs, 3)[i] = sxy_ext;
        }
    }

    bool dashpots_, no_tension_;
    WallLayers walls_;
    WallExtrapolation ex_;
    int layers_ = 0;
    double k0_ = 0, gravity_ = 0, friction_ = 0, cohesion_ = 0, dilatancy_ = 0;  // angles in rad
    bool dp_column_ = true;
    FieldId f_side_ = -1;
    Column columns_[2];
    double face_[2] = {0, 0};  // x of the left and right soil faces at rest
    double dx_ = 0;
    std::string describe_;
};

}  // namespace

SEISPH_PLUGIN(registry) {
    auto layers =
        int_param("layers", 0, "boundary layers (0 = enough to cover the kernel support)");
    layers.range(0, 20);
    registry.add_boundary(
        "free_field", "absorbing lateral boundaries: 1D free-field columns with Lysmer dashpots",
        {
            strings_param("sides", std::vector<std::string>{"left", "right"}, {"left", "right"},
                          "sides to build"),
            bool_param("dashpots", true,
                       "viscous dashpots on the difference between soil and free-field motion"),
            bool_param("no_tension", true,
                       "a side cannot pull a soil that has a strength envelope: its normal "
                       "traction is capped at zero (and the shear traction of mohr_coulomb_shear "
                       "columns at their cap); no effect on elastic soil"),
            real_param("k0", "-", 0.0,
                       "lateral earth pressure coefficient of the free field (0 = nu/(1-nu))")
                .range(0, 10),
            real_param("friction_angle", "deg", -1.0,
                       "friction angle of the free-field columns: their shear stress is capped at "
                       "c + sigma_v tan(phi), "
                       "as the soil's would be (-1 = the soil model's own; 0 with cohesion 0 = "
                       "elastic columns)")
                .range(-1.0, 90.0, false, true),
            real_param("cohesion", "Pa", -1.0,
                       "cohesion of the free-field columns (-1 = the soil model's own)")
                .range(-1.0, INFINITY),
            string_param("column", std::string("drucker_prager"),
                         {"drucker_prager", "mohr_coulomb_shear"},
                         "plasticity of the columns: drucker_prager (the full stress of each "
                         "cell on the soil's cone, plane-strain fit, so the horizontal stress "
                         "evolves as the soil's does) or mohr_coulomb_shear (elastic, |tau| "
                         "capped at c + sigma_v tan phi, sigma_xx = K0 sigma_v + dynamic)"),
            real_param("dilatancy_angle", "deg", 0.0,
                       "dilatancy angle of the drucker_prager columns (0 <= psi <= phi)")
                .range(0.0, 90.0),
            layers,
        },
        [](const ParamValues& p) { return std::make_unique<FreeField>(p); });
}
