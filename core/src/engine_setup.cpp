// The engine's set-up: fields, plugins, particles (bodies, initial conditions, boundaries),
// stabilisation switches, the K0 stress and the boundary clearance check. The step is in
// engine.cpp, checkpoints in engine_state.cpp, `seisph check`'s plan in engine_plan.cpp.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "engine_internal.hpp"
#include "seisph/engine.hpp"
#include "seisph/errors.hpp"
#include "seisph/geometry.hpp"
#include "seisph/initial_conditions.hpp"
#include "seisph/motion.hpp"
#include "seisph/registry.hpp"

namespace seisph {

std::size_t add_boundary_particle(ParticleStore& ps, Kind kind, std::uint16_t group, const Vec& x,
                                  double density, double dx) {
    const std::size_t i = ps.append(kind, 0, group);
    const FieldId fp = ps.require(field::pos), f0 = ps.require(field::pos0);
    for (int d = 0; d < kDim; ++d) ps.data(fp, d)[i] = x[d], ps.data(f0, d)[i] = x[d];
    ps.data(ps.require(field::rho))[i] = density;
    ps.data(ps.require(field::mass))[i] = density * std::pow(dx, kDim);
    return i;
}

Engine::Engine(const Case& c, Registry& registry) : case_(c), registry_(registry) {
    detail::ScopedTimer timer{stats_.timers.seconds[PhaseTimers::setup]};
    h_ = case_.h();
    f_pos_ = ps_.add_field(field::pos, kDim);
    f_pos0_ = ps_.add_field(field::pos0, kDim);
    f_vel_ = ps_.add_field(field::vel, kDim);
    f_acc_ = ps_.add_field(field::acc, kDim);
    f_rho_ = ps_.add_field(field::rho);
    f_drho_ = ps_.add_field(field::drho);
    f_mass_ = ps_.add_field(field::mass);
    f_stress_ = ps_.add_field(field::stress, kStressComponents);
    f_velgrad_ = ps_.add_field(field::velgrad, kDim * kDim);
    f_ref_ = f_pos0_;
    for (const auto& st : case_.stages)
        if (st.reset_displacement) f_ref_ = ps_.add_field("pos_ref", kDim);
    for (const auto& st : case_.stages)
        if (st.rayleigh.on && st.rayleigh.stiffness_elastic && f_srate_ < 0)
            f_srate_ = ps_.add_field("stress_rate", kStressComponents);

    // Constitutive models: one instance per (material, model) pair the stages use.
    models_.resize(case_.materials.size());
    for (std::size_t m = 0; m < case_.materials.size(); ++m) {
        for (const auto& [name, params] : case_.materials[m].params) {
            std::shared_ptr<ConstitutiveModel> impl;
            try {
                impl = registry_.make_constitutive(name, params);
            } catch (const InputError& e) {  // name the table: the plugin only knows its parameters
                throw InputError("materials." + case_.materials[m].name + " (" + name +
                                 "): " + e.what());
            }
            impl->bind(ps_);
            const ElasticModuli el = impl->elastic();
            if (!(el.bulk > 0) || !(el.shear > 0))
                throw InputError("materials." + case_.materials[m].name + ": model '" + name +
                                 "' reports non-positive elastic moduli");
            c_max_ = std::max(c_max_, std::sqrt(el.p_wave_modulus() / case_.materials[m].density));
            models_[m].push_back({name, std::move(impl)});
            plugin_names_[0].push_back(name);
        }
    }
    std::sort(plugin_names_[0].begin(), plugin_names_[0].end());
    plugin_names_[0].erase(std::unique(plugin_names_[0].begin(), plugin_names_[0].end()),
                           plugin_names_[0].end());

    for (const auto& g : case_.ground_motions) {
        try {
            motions_.push_back(registry_.make_ground_motion(g.type, g.params));
        } catch (const InputError& e) {
            throw InputError("ground_motions." + g.name + " (" + g.type + "): " + e.what());
        }
        plugin_names_[2].push_back(g.type);
    }
    // A stage shaken by several motions at once moves the base with their sum.
    stage_sums_.resize(case_.stages.size());
    for (std::size_t s = 0; s < case_.stages.size(); ++s) {
        const auto& names = case_.stages[s].ground_motions;
        if (names.size() < 2) continue;
        std::vector<const GroundMotion*> parts;
        for (const auto& name : names)
            for (std::size_t g = 0; g < case_.ground_motions.size(); ++g)
                if (case_.ground_motions[g].name == name) parts.push_back(motions_[g].get());
        stage_sums_[s] = std::make_unique<motion::SumOfMotions>(std::move(parts));
    }
    generate_particles();
    collect_pair_modifiers();
    setup_stabilisation();
    if (f_ref_ != f_pos0_)
        for (int d = 0; d < kDim; ++d)
            std::copy_n(ps_.data(f_pos_, d), ps_.size(), ps_.data(f_ref_, d));

    if (case_.fixed_dt) {
        const double limit = case_.cfl * h_ / c_max_;
        for (std::size_t s = 0; s < case_.stages.size(); ++s) {
            const RayleighDamping rd = rayleigh(static_cast<int>(s));
            if (rd.on && *case_.fixed_dt > limit * rd.dt_factor) {
                std::ostringstream os;
                os.precision(4);
                os << "time.dt = " << *case_.fixed_dt << " s exceeds the stable limit of stage "
                   << s + 1 << " '" << case_.stages[s].name
                   << "' with Rayleigh damping, cfl*h/c_p * (sqrt(1 + xi_max^2) - xi_max) = "
                   << limit << " * " << rd.dt_factor << " = " << limit * rd.dt_factor
                   << " s (xi_max = beta_K c_p / dx = " << rd.xi_max
                   << "); use dt <= " << limit * rd.dt_factor
                   << " or remove time.dt for the adaptive step";
                throw InputError(os.str());
            }
        }
        if (*case_.fixed_dt > limit) {
            std::ostringstream os;
            os.precision(4);
            os << "time.dt = " << *case_.fixed_dt
               << " s exceeds the stable limit cfl*h/c_p = " << case_.cfl << " * " << h_ << " / "
               << c_max_ << " = " << limit << " s; use dt <= " << limit
               << " or remove time.dt for the adaptive step";
            throw InputError(os.str());
        }
    }
    ps_.shrink_to_fit();  // particles were appended one by one: up to 2x slack otherwise
    search_ = std::make_unique<NeighbourSearch>(2.0 * h_, case_.skin_factor * h_);
    if (case_.initial.stress == "k0") init_stress_k0();
    rebuild_neighbours();
    check_body_thickness();
    check_boundary_clearance();
    phases_ = phases_for(false);  // a step before any begin_stage: no Rayleigh damping
}

Engine::~Engine() = default;

// A body one particle thick (a plate of one row, a line of particles) has no kernel support
// across itself: its stress divergence has nothing to balance against and it blows up in the
// first steps (issue 20 item 10). At each particle, the second moment of the offsets to the
// same body's particles within 2h; on a line its smaller eigenvalue vanishes. A body is one
// particle thick when that is so at every one of its particles (below a tenth of the larger
// eigenvalue; two rows give a quarter, the full lattice one).
void Engine::check_body_thickness() const {
    constexpr double kFlat = 0.1;
    const std::size_t nb = case_.bodies.size(), n = ps_.owned();
    std::vector<double> best(nb, 0.0);
    std::vector<std::size_t> count(nb, 0);
    const double* x[kDim];
    for (int d = 0; d < kDim; ++d) x[d] = ps_.data(f_pos_, d);
    const double r2max = 4.0 * h_ * h_;
    const NeighbourList& nl = search_->list();
    for (std::size_t i = 0; i < n; ++i) {
        if (ps_.kind[i] != Kind::soil || ps_.group[i] >= nb) continue;
        const std::size_t b = ps_.group[i];
        ++count[b];
        if (best[b] >= kFlat) continue;
        double m[kDim][kDim] = {};
        for (const std::uint32_t j : nl.of(i)) {
            if (j == i || ps_.kind[j] != Kind::soil || ps_.group[j] != b) continue;
            double r[kDim], r2 = 0;
            for (int d = 0; d < kDim; ++d) r[d] = x[d][j] - x[d][i], r2 += r[d] * r[d];
            if (r2 >= r2max) continue;
            for (int a = 0; a < kDim; ++a)
                for (int c = 0; c < kDim; ++c) m[a][c] += r[a] * r[c];
        }
        // smallest over largest eigenvalue of the symmetric moment (2D closed form; in 3D the
        // smallest diagonal entry of the x-z plane stands in for it)
        double ratio = 0;
        if constexpr (kDim == 2) {
            const double tr = m[0][0] + m[1][1], det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
            const double disc = std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
            const double lmax = 0.5 * tr + disc, lmin = 0.5 * tr - disc;
            ratio = lmax > 0 ? lmin / lmax : 0;
        } else {
            const double lmax = std::max(m[0][0], m[kDim - 1][kDim - 1]);
            ratio = lmax > 0 ? std::min(m[0][0], m[kDim - 1][kDim - 1]) / lmax : 0;
        }
        best[b] = std::max(best[b], ratio);
    }
    for (std::size_t b = 0; b < nb; ++b) {
        if (count[b] == 0 || best[b] >= kFlat) continue;
        const BodyInfo& info = bodies_[b];
        std::ostringstream os;
        os.precision(4);
        os << "bodies." << case_.bodies[b].name << " is one particle thick at "
           << "discretisation.spacing = " << case_.dx << " m (" << count[b]
           << " particles in one row, spanning (" << info.lo[0] << ", " << info.lo[kDim - 1]
           << ") to (" << info.hi[0] << ", " << info.hi[kDim - 1]
           << ")): the SPH kernel needs neighbours across a body, at least two particles "
              "(2 dx = "
           << 2 * case_.dx << " m) through it; make the body thicker or the spacing smaller";
        throw InputError(os.str());
    }
}

// A boundary whose particles land inside a body, or closer to its soil than the lattice allows,
// is a geometry mistake (issue 20 items 2 and 10): soil and boundary particles on one lattice
// are dx apart, so anything closer than kMinClearance dx is an overlap; the run would start with
// particles on top of each other and blow up, or silently carry a wall through the soil. A
// boundary with no soil within the kernel support of any of its particles acts on nothing.
void Engine::check_boundary_clearance() {
    constexpr double kMinClearance = 0.75;  // of dx; a lattice neighbour is at 1 dx (+- jitter)
    const std::size_t nb = case_.bodies.size(), n = ps_.owned();
    struct Closest {
        double d2 = std::numeric_limits<double>::infinity();
        std::uint32_t soil = 0, boundary = 0;
        std::size_t pairs = 0;
    };
    std::vector<Closest> closest(boundaries_.size());
    const double* x[kDim];
    for (int d = 0; d < kDim; ++d) x[d] = ps_.data(f_pos_, d);
    const double r2max = 4.0 * h_ * h_;
    const NeighbourList& nl = search_->list();
    for (std::size_t i = 0; i < n; ++i) {
        if (ps_.kind[i] != Kind::soil || ps_.group[i] >= nb) continue;
        for (const std::uint32_t j : nl.of(i)) {
            if (is_dynamic(ps_.kind[j]) || ps_.group[j] < nb) continue;
            const std::size_t k = ps_.group[j] - nb;
            if (k >= closest.size()) continue;
            double r2 = 0;
            for (int d = 0; d < kDim; ++d) r2 += (x[d][i] - x[d][j]) * (x[d][i] - x[d][j]);
            if (r2 >= r2max) continue;
            Closest& c = closest[k];
            ++c.pairs;
            if (r2 < c.d2) c.d2 = r2, c.soil = static_cast<std::uint32_t>(i), c.boundary = j;
        }
    }
    // A boundary that holds soil itself (clamp adopts the soil it grips) touches that body.
    std::vector<char> holds_soil(boundaries_.size(), 0);
    for (std::size_t i = 0; i < n; ++i)
        if (is_dynamic(ps_.kind[i]) && ps_.group[i] >= nb && ps_.group[i] - nb < holds_soil.size())
            holds_soil[ps_.group[i] - nb] = 1;
    const double dx = case_.dx;
    for (std::size_t k = 0; k < boundaries_.size(); ++k) {
        const Closest& c = closest[k];
        const BoundaryInstance& b = boundaries_[k];
        if (c.pairs == 0 && !holds_soil[k]) {
            warnings_.push_back("boundaries." + b.name + " (" + b.type +
                                ") touches no body: no soil particle lies within the kernel "
                                "support 2h = " +
                                std::to_string(2 * h_) + " m of its particles");
            continue;
        }
        const double d = std::sqrt(c.d2);
        if (c.pairs == 0 || d >= kMinClearance * dx) continue;
        std::ostringstream os;
        os.precision(4);
        const std::size_t body = ps_.group[c.soil];
        os << "boundaries." << b.name << " (" << b.type << ") cuts into bodies."
           << case_.bodies[body].name << ": its particle at (" << x[0][c.boundary] << ", "
           << x[kDim - 1][c.boundary] << ") lies " << d << " m (" << d / dx
           << " dx) from the soil particle at (" << x[0][c.soil] << ", " << x[kDim - 1][c.soil]
           << "); boundary and soil particles must be at least " << kMinClearance
           << " dx = " << kMinClearance * dx
           << " m apart (on one lattice they are dx apart): move the boundary's box or sides, or "
              "the body, so that they do not overlap";
        throw InputError(os.str());
    }
}

// The pair modifiers the boundaries declare (Boundary::pair_modifier): today eq. 11's virtual
// velocity, whose fields the pair loops read (f_beta_, f_wdist_, f_normal_; -1 when no boundary
// declares it). A declaration naming fields that do not exist or have the wrong shape, or two
// boundaries declaring eq. 11 on different fields, is a plugin error.
void Engine::collect_pair_modifiers() {
    for (const auto& b : boundaries_) {
        const PairModifier pm = b.impl->pair_modifier();
        if (pm.type == PairModifier::Type::none) continue;
        const std::string who = "boundaries." + b.name + " (" + b.type + "): ";
        if (pm.type != PairModifier::Type::eq11_virtual_velocity)
            throw PluginError(who + "declares a pair modifier this seisph does not know");
        auto shaped = [&](FieldId f, int comps) {
            return f >= 0 && f < ps_.field_count() && ps_.components(f) == comps;
        };
        if (!shaped(pm.beta_max, 1) || !shaped(pm.wall_distance, 1) || !shaped(pm.normal, kDim))
            throw PluginError(who +
                              "declares the eq. 11 pair modifier without registered fields "
                              "beta_max (1), wall_distance (1) and normal (kDim)");
        if (f_beta_ >= 0 &&
            (pm.beta_max != f_beta_ || pm.wall_distance != f_wdist_ || pm.normal != f_normal_))
            throw PluginError(who + "declares eq. 11 on other fields than " +
                              pair_modifier_boundaries_.front());
        f_beta_ = pm.beta_max, f_wdist_ = pm.wall_distance, f_normal_ = pm.normal;
        pair_modifier_boundaries_.push_back(b.name + " (" + b.type + ")");
    }
}

void Engine::setup_stabilisation() {
    const auto& st = case_.stabilisation;
    bool tension = false, noise = false;
    for (const auto& mm : models_)
        for (const auto& m : mm) {
            const ModelTraits t = m.impl->traits();
            tension = tension || t.tensile_instability;
            noise = noise || t.stress_noise;
        }
    art_stress_ = st.artificial_stress == Switch::on ||
                  (st.artificial_stress == Switch::automatic && tension);
    regularise_ = st.regularisation == Regularisation::shepard ||
                  st.regularisation == Regularisation::mls ||
                  (st.regularisation == Regularisation::automatic && noise);
    const Kernel K(case_.kernel, h_);
    as_n_ = st.as_n > 0 ? st.as_n : K.W(0.0) / K.W(case_.dx);
    if (art_stress_) {
        f_art_ = ps_.add_field("artificial_stress", kDim == 2 ? 3 : 6);
        // f^n = (W(r)/W(dx))^n tabulated over the support (linear interpolation; relative
        // error below 1e-6 with 4096 intervals): exp(n log f) per pair cost 10-15 % of a
        // Drucker-Prager step.
        const int nt = 4096;
        as_dr_ = K.support() / nt;
        as_table_.resize(nt + 2);
        for (int k = 0; k <= nt + 1; ++k)
            as_table_[k] =
                artificial_stress_factor(K, std::min(k * as_dr_, K.support()), case_.dx, as_n_);
        if (st.as_form == ArtificialStressForm::consistent) {
            as_kappa_ = artificial_stress_kappa(K, case_.dx, as_n_);
            for (double& t : as_table_) t -= as_kappa_;
        }
    }
    if (st.xsph > 0) f_xsph_ = ps_.add_field("xsph_velocity", kDim);
    if (case_.momentum_correction) f_kc_ = ps_.add_field(field::kernel_correction, kDim * kDim);
    second_order_ = case_.momentum_correction && case_.second_order_correction;
    if (kDim == 3 && second_order_)
        throw InputError(
            "discretisation.second_order_correction is written for 2D only; this case is 3D "
            "([case] dimension = 3)");
}

void Engine::generate_particles() {
    const double dx = case_.dx;
    const double vol = std::pow(dx, kDim);
    std::set<std::array<long, kDim>> taken;
    for (std::size_t b = 0; b < case_.bodies.size(); ++b) {
        const BodyCase& body = case_.bodies[b];
        const int mat = case_.material_index(body.material);
        const double rho = case_.materials[mat].density;
        const auto pts = fill_polygon(body.polygon, dx);
        if (pts.empty())
            throw InputError(
                "bodies." + body.name + ": the geometry holds no lattice point at spacing " +
                std::to_string(dx) + " m; enlarge it or reduce discretisation.spacing");
        BodyInfo info{body.name,
                      {},
                      {},
                      rho,
                      static_cast<std::uint8_t>(mat),
                      models_[mat].front().impl->elastic(),
                      {},
                      body.polygon};
        for (const auto& m : models_[mat])
            if (const ShearStrength s = m.impl->strength(); s.defined && !info.strength.defined)
                info.strength = s;
        info.lo.fill(std::numeric_limits<double>::infinity());
        info.hi.fill(-std::numeric_limits<double>::infinity());
        for (const auto& p : pts) {
            if (!taken.insert(lattice_index(p, dx)).second)
                throw InputError("bodies." + body.name + ": overlaps another body at (" +
                                 std::to_string(p[0]) + ", " + std::to_string(p[1]) + ")");
            const std::size_t i = ps_.append(Kind::soil, static_cast<std::uint8_t>(mat),
                                             static_cast<std::uint16_t>(b));
            for (int d = 0; d < kDim; ++d) {
                ps_.data(f_pos_, d)[i] = p[d];
                ps_.data(f_pos0_, d)[i] = p[d];
                ps_.data(f_vel_, d)[i] = body.velocity[d];
                info.lo[d] = std::min(info.lo[d], p[d] - 0.5 * dx);
                info.hi[d] = std::max(info.hi[d], p[d] + 0.5 * dx);
            }
            ps_.data(f_rho_)[i] = rho;
            ps_.data(f_mass_)[i] = rho * vol;
        }
        bodies_.push_back(info);
    }

    if (case_.jitter > 0) {
        // Uniform offsets of up to +-jitter*dx/2 per coordinate, soil only, reproducible.
        std::mt19937_64 rng(static_cast<std::uint64_t>(case_.jitter_seed));
        std::uniform_real_distribution<double> u(-0.5 * case_.jitter * dx, 0.5 * case_.jitter * dx);
        for (std::size_t i = 0; i < ps_.size(); ++i)
            for (int d = 0; d < kDim; ++d) {
                ps_.data(f_pos_, d)[i] += u(rng);
                ps_.data(f_pos0_, d)[i] = ps_.data(f_pos_, d)[i];
            }
    }
    apply_initial_velocity(ps_, case_.initial);  // verification cases: pulse, cantilever

    SceneInfo scene{dx, h_, 2.0 * h_, case_.gravity, bodies_};
    for (std::size_t k = 0; k < case_.boundaries.size(); ++k) {
        const auto& bc = case_.boundaries[k];
        BoundaryInstance bi;
        bi.name = bc.name, bi.type = bc.type;
        bi.group = static_cast<std::uint16_t>(case_.bodies.size() + k);
        bi.impl = registry_.make_boundary(bc.type, bc.params);
        bi.phases = bi.impl->phases();
        bi.impl->bind(ps_);
        const std::size_t before = ps_.size();
        try {
            bi.impl->generate(ps_, scene, bi.group);
        } catch (const PluginError&) {
            throw;
        } catch (const InputError& e) {
            throw InputError("boundaries." + bc.name + ": " + e.what());
        } catch (const std::exception& e) {
            throw PluginError("boundaries." + bc.name + " (" + bc.type + "): " + e.what());
        }
        if (ps_.size() == before &&
            std::find(ps_.group.begin(), ps_.group.end(), bi.group) == ps_.group.end())
            throw InputError("boundaries." + bc.name + ": the boundary generated no particles");
        boundary_plans_.push_back(bc.name + ": " + bi.impl->describe());
        boundaries_.push_back(std::move(bi));
        plugin_names_[1].push_back(bc.type);
    }

    // Monitors follow the nearest soil particle (not a kernel interpolation): the recorded
    // motion is that of a material point, as an accelerometer buried in the soil.
    for (const auto& m : case_.monitors) {
        double best = std::numeric_limits<double>::infinity();
        std::uint32_t best_i = 0;
        for (std::size_t i = 0; i < ps_.size(); ++i) {
            if (ps_.kind[i] != Kind::soil) continue;
            double r2 = 0;
            for (int d = 0; d < kDim; ++d)
                r2 += std::pow(ps_.data(f_pos_, d)[i] - m.position[d], 2);
            if (r2 < best) best = r2, best_i = static_cast<std::uint32_t>(i);
        }
        if (std::sqrt(best) > 2.0 * dx)
            throw InputError("monitors." + m.name + ".position: no soil particle within 2 dx of (" +
                             std::to_string(m.position[0]) + ", " + std::to_string(m.position[1]) +
                             "); the point is outside the soil");
        monitor_ids_.push_back(ps_.id[best_i]);
    }
}

void Engine::init_stress_k0() {
    // sigma_v(y) = -g * (mass per unit area of soil above): sum rho * dx over the lattice
    // column above each particle, half a cell for the particle itself. Handles layers.
    double gmag = 0;
    for (int d = 0; d < kDim - 1; ++d)
        if (case_.gravity[d] != 0)
            throw InputError(
                "initial.stress = \"k0\" needs gravity along -y; physics.gravity has a horizontal "
                "part");
    gmag = -case_.gravity[kDim - 1];
    if (!(gmag > 0))
        throw InputError("initial.stress = \"k0\" needs physics.gravity pointing down (-y)");
    const double dx = case_.dx;
    // the lattice columns: by x (2D), by (x, y) in 3D
    std::map<std::pair<long, long>, std::vector<std::uint32_t>> columns;
    for (std::size_t i = 0; i < ps_.size(); ++i)
        if (ps_.kind[i] == Kind::soil) {
            const long cx = static_cast<long>(std::floor(ps_.data(f_pos_, 0)[i] / dx));
            const long cy =
                kDim == 3 ? static_cast<long>(std::floor(ps_.data(f_pos_, 1)[i] / dx)) : 0;
            columns[{cx, cy}].push_back(static_cast<std::uint32_t>(i));
        }
    const double* y = ps_.data(f_pos_, kDim - 1);
    for (auto& [col, idx] : columns) {
        std::sort(idx.begin(), idx.end(), [&](auto a, auto b) { return y[a] > y[b]; });
        double above = 0;  // kg/m^2
        for (auto i : idx) {
            const int mat = ps_.material[i];
            const ElasticModuli el = models_[mat].front().impl->elastic();
            const double nu = el.poisson();
            const double k0 = case_.initial.k0 ? *case_.initial.k0 : nu / (1.0 - nu);
            const double rho = ps_.data(f_rho_)[i];
            const double sv = -gmag * (above + 0.5 * rho * dx);
            above += rho * dx;
            ps_.data(f_stress_, 0)[i] = k0 * sv;
            ps_.data(f_stress_, kDim - 1)[i] = sv;
            if constexpr (kDim == 2)
                ps_.data(f_stress_, 2)[i] = k0 * sv;  // sigma_zz (plane strain)
            else
                ps_.data(f_stress_, 1)[i] = k0 * sv;  // sigma_yy (z is vertical in 3D)
        }
    }
}

}  // namespace seisph
