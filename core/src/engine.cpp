// The engine's step: the phase list (step_phases), the pair loops that compose the SPH terms of
// seisph/sph_terms.hpp, the constitutive update, the integrator and the run loop. Set-up is in
// engine_setup.cpp, checkpoint state in engine_state.cpp, the plan in engine_plan.cpp.
#include "seisph/engine.hpp"

#include <omp.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "engine_internal.hpp"
#include "seisph/errors.hpp"
#include "seisph/motion.hpp"
#include "seisph/sph_terms.hpp"
#include "seisph/tensor.hpp"

namespace seisph {

namespace {
using detail::Clock;
using detail::ScopedTimer;
// Soil that leaves the domain slower than this fraction of c_p left the model's ground (it slid
// or fell off: kinematic speeds, a few m/s against c_p of 50-500 m/s); faster, it was flung out
// by a blow-up (the 5000 m/s^2 base of test_stress.cpp throws soil out at 0.97 c_p).
constexpr double kLeavingSpeed = 0.25;
}  // namespace

BaseMotion Engine::base_motion(double t) const {
    return motion_ ? motion_->at(t) : BaseMotion{Vec{}, Vec{}, held_disp_};
}

const GroundMotion* Engine::stage_motion(int s) const {
    const auto& names = case_.stages.at(static_cast<std::size_t>(s)).ground_motions;
    if (names.size() > 1) return stage_sums_.at(static_cast<std::size_t>(s)).get();
    for (std::size_t g = 0; g < case_.ground_motions.size() && !names.empty(); ++g)
        if (case_.ground_motions[g].name == names.front()) return motions_[g].get();
    return nullptr;
}

void Engine::rebuild_neighbours() {
    ScopedTimer timer{stats_.timers.seconds[PhaseTimers::neighbours]};
    if (dist_) {
        rebuild_distributed(true, true);
    } else {
        try {
            search_->rebuild(ps_);
        } catch (const std::runtime_error& e) {
            throw NumericalError(std::string("neighbour search failed: ") + e.what());
        }
    }
    index_owned();
}

// The index lists of the owned particles: the monitors', each material's and each boundary's.
void Engine::index_owned() {
    const std::size_t n = ps_.owned();
    // Where the monitor particles went (a handful of ids; no id -> index table for all N).
    monitor_index_.assign(monitor_ids_.size(), 0);
    if (!monitor_ids_.empty()) {
        std::vector<std::pair<std::uint32_t, std::uint32_t>> want;  // (id, monitor), sorted by id
        for (std::size_t k = 0; k < monitor_ids_.size(); ++k)
            want.emplace_back(monitor_ids_[k], static_cast<std::uint32_t>(k));
        std::sort(want.begin(), want.end());
        const std::uint32_t lo = want.front().first, hi = want.back().first;
        for (std::size_t i = 0; i < n; ++i) {
            const std::uint32_t id = ps_.id[i];
            if (id < lo || id > hi) continue;
            auto it = std::lower_bound(want.begin(), want.end(), std::make_pair(id, 0u));
            for (; it != want.end() && it->first == id; ++it)
                monitor_index_[it->second] = static_cast<std::uint32_t>(i);
        }
    }
    material_index_.assign(case_.materials.size(), {});
    for (auto& b : boundaries_) b.own.clear();
    for (std::size_t i = 0; i < n; ++i) {
        if (is_dynamic(ps_.kind[i]))
            material_index_[ps_.material[i]].push_back(static_cast<std::uint32_t>(i));
        // A boundary's own particles: those it generated, and soil it adopted (clamp).
        if (ps_.group[i] >= case_.bodies.size()) {
            const std::size_t k = ps_.group[i] - case_.bodies.size();
            if (k < boundaries_.size()) boundaries_[k].own.push_back(static_cast<std::uint32_t>(i));
        }
    }
    stats_.neighbour_rebuilds =
        static_cast<std::size_t>(static_cast<long long>(search_->rebuilds()) + rebuild_offset_);
}

ElasticModuli Engine::elastic(int material) const {
    if (!active_.empty() && active_[material]) return active_[material]->elastic();
    return models_[material].front().impl->elastic();
}

std::string Engine::group_name(std::size_t i) const {
    const std::size_t g = ps_.group[i];
    // soil is named by its material, also where a boundary holds it (clamp)
    if (g < case_.bodies.size() || is_dynamic(ps_.kind[i]))
        return case_.materials[ps_.material[i]].name;
    const std::size_t k = g - case_.bodies.size();
    return k < boundaries_.size() ? boundaries_[k].name : std::string("?");
}

std::size_t Engine::count(Kind k) const {
    const auto c =
        static_cast<std::size_t>(std::count(ps_.kind.begin(), ps_.kind.begin() + ps_.owned(), k));
    return dist_ && dist_->active() ? dist_->comm->sum(std::uint64_t{c}) : c;
}

// Everything held per particle or per pair: fields, lists, and the step's scratch buffers
// (kernel factors per pair, the regularisation and second-order buffers, the checkpoint's
// rebuild positions).
std::size_t Engine::bytes() const {
    return ps_.bytes() + search_->bytes() + pair_f_.capacity() * sizeof(float) +
           (reg_buf_.capacity() + ray_saved_.capacity()) * sizeof(double) +
           (so_T_.capacity() + so_Q_.capacity() + so_S_.capacity() + so_L_.capacity()) *
               sizeof(double) +
           index_lists_bytes();
}

std::uint32_t Engine::index_of(std::uint32_t id) const {
    for (std::size_t k = 0; k < monitor_ids_.size() && k < monitor_index_.size(); ++k)
        if (monitor_ids_[k] == id) return monitor_index_[k];
    const auto it = std::find(ps_.id.begin(), ps_.id.end(), id);
    if (it == ps_.id.end())
        throw std::out_of_range("Engine::index_of: no particle with id " + std::to_string(id));
    return static_cast<std::uint32_t>(it - ps_.id.begin());
}

std::size_t Engine::index_lists_bytes() const {
    std::size_t b = 0;
    for (const auto& m : material_index_) b += m.capacity() * sizeof(std::uint32_t);
    for (const auto& bi : boundaries_) b += bi.own.capacity() * sizeof(std::uint32_t);
    return b;
}

const std::vector<std::string>& Engine::plugin_names(PluginKind k) const {
    return plugin_names_[static_cast<int>(k)];
}

double Engine::end_time() const {
    double t = 0;
    for (const auto& s : case_.stages) t += s.duration;
    return t;
}

void Engine::begin_stage(int s) {
    stage_ = s;
    const StageCase& st = case_.stages[s];
    active_.assign(case_.materials.size(), nullptr);
    for (std::size_t m = 0; m < case_.materials.size(); ++m) {
        std::string want = case_.materials[m].model;
        if (auto it = st.models.find(case_.materials[m].name); it != st.models.end())
            want = it->second;
        for (auto& mm : models_[m])
            if (mm.model == want) active_[m] = mm.impl.get();
    }
    damping_ = st.damping;
    motion_ = stage_motion(s);
    // A stage without shaking after one with: the base rests where that motion left it at
    // this stage's start (a record or burst need not end at zero displacement, and a base
    // jumping back to its initial position in one step would shock the soil).
    held_disp_ = Vec{};
    if (!motion_)
        for (int k = s - 1; k >= 0; --k)
            if (const GroundMotion* prev = stage_motion(k)) {
                held_disp_ = prev->at(stage_start_).disp;
                break;
            }
    if (st.damping_critical) {
        // 2 * omega_1 of the lowest shear mode of the deepest soil column, omega_1 = pi Vs / (2 H):
        // the P mode is then under-damped (xi = Vs/Vp) and both decay at about omega_1.
        const auto [vs_min, height] = shear_column(s);
        damping_ = 2.0 * std::numbers::pi * vs_min / (2.0 * height);
    }
    ray_ = rayleigh(s);
    phases_ = phases_for(ray_.beta > 0);
}

double RayleighDamping::ratio_at(double f) const {
    const double w = 2.0 * std::numbers::pi * f;
    return alpha / (2.0 * w) + beta * w / 2.0;
}

// C = alpha_M M + beta_K K with the ratio xi at w_a and w_b: xi(w) = alpha_M / (2 w) + beta_K w / 2
// equal to xi at both gives alpha_M = 2 xi w_a w_b / (w_a + w_b), beta_K = 2 xi / (w_a + w_b)
// (Chopra 2012, section 11.4.1); between them the ratio is lower, outside higher.
//
// Time step. The stiffness part is explicit: the viscous stress of step n is built from the
// strain rate of v_n (the last rates pass), so a mode w obeys
//   (x_{n+1} - 2 x_n + x_{n-1}) / dt^2 = -w^2 x_n - beta_K w^2 (x_n - x_{n-1}) / dt,
// whose roots stay in the unit circle (Jury) when (w dt)^2 + 2 beta_K w^2 dt <= 4, i.e.
//   w dt <= 2 (sqrt(1 + xi^2) - xi),  xi = beta_K w / 2,
// the central-difference limit with damping (Belytschko & Hughes 1983). The highest mode the
// lattice resolves is a P wave of wavelength 2 dx, w_max = 2 c_p / dx (a chain's Nyquist
// frequency; the SPH operator, two smoothed first derivatives, stays below it), so the CFL step
// is scaled by sqrt(1 + xi_max^2) - xi_max, xi_max = beta_K c_p / dx, keeping the case's safety
// factor cfl. For xi_max >> 1 the factor tends to 1 / (2 xi_max), dt -> cfl h dx / (2 beta_K
// c_p^2): the explicit diffusion limit of the viscous stress, falling as dx^2. The mass part is
// semi-implicit in the kick (stable for any alpha_M) and costs no step.
RayleighDamping Engine::rayleigh(int s) const {
    RayleighDamping r;
    const RayleighCase& rc = case_.stages[s].rayleigh;
    if (!rc.on) return r;
    r.on = true;
    r.ratio = rc.ratio;
    r.f_a = rc.auto_frequencies ? 1.0 / fundamental_period(s) : rc.f_a;
    r.f_b = rc.auto_frequencies ? rc.multiple * r.f_a : rc.f_b;
    const double wa = 2.0 * std::numbers::pi * r.f_a, wb = 2.0 * std::numbers::pi * r.f_b;
    r.alpha = 2.0 * rc.ratio * wa * wb / (wa + wb);
    r.beta = 2.0 * rc.ratio / (wa + wb);
    r.xi_max = r.beta * c_max_ / case_.dx;
    r.dt_factor = std::sqrt(1.0 + r.xi_max * r.xi_max) - r.xi_max;
    r.elastic_rate = rc.stiffness_elastic;
    return r;
}

double Engine::fundamental_period(int s) const {
    const auto [vs_min, height] = shear_column(s);
    return 4.0 * height / vs_min;
}

// Slowest shear-wave speed of the stage's models and height of the deepest body.
std::pair<double, double> Engine::shear_column(int s) const {
    const StageCase& st = case_.stages[s];
    double vs_min = std::numeric_limits<double>::infinity(), height = 0;
    for (std::size_t m = 0; m < case_.materials.size(); ++m) {
        std::string want = case_.materials[m].model;
        if (auto it = st.models.find(case_.materials[m].name); it != st.models.end())
            want = it->second;
        for (const auto& mm : models_[m])
            if (mm.model == want)
                vs_min = std::min(vs_min,
                                  std::sqrt(mm.impl->elastic().shear / case_.materials[m].density));
    }
    for (const auto& b : bodies_) height = std::max(height, b.hi[kDim - 1] - b.lo[kDim - 1]);
    return {vs_min, height};
}

double Engine::kinetic_energy() const {
    if (dist_ && dist_->active()) return global_kinetic_energy();
    // Fixed chunks summed in order: the same value whatever the thread count.
    const std::size_t n = ps_.owned(), chunk = 4096, nc = (n + chunk - 1) / chunk;
    std::vector<double> part(nc, 0.0);
    const double* m = ps_.data(f_mass_);
    const double* v[kDim];
    for (int d = 0; d < kDim; ++d) v[d] = ps_.data(f_vel_, d);
    const Kind* kind = ps_.kind.data();
#pragma omp parallel for schedule(static)
    for (std::size_t c = 0; c < nc; ++c) {
        double e = 0;
        for (std::size_t i = c * chunk; i < std::min(n, (c + 1) * chunk); ++i) {
            if (kind[i] != Kind::soil) continue;
            double v2 = 0;
            for (int d = 0; d < kDim; ++d) v2 += v[d][i] * v[d][i];
            e += 0.5 * m[i] * v2;
        }
        part[c] = e;
    }
    double e = 0;
    for (double x : part) e += x;
    return e;
}

void Engine::compute_dt(double until) {
    if (case_.fixed_dt) {
        dt_ = *case_.fixed_dt;
    } else {
        dt_ = case_.cfl * h_ / (c_max_ + vmax_);
        if (ray_.beta > 0) dt_ *= ray_.dt_factor;  // see Engine::rayleigh
        if (amax_ > 0) dt_ = std::min(dt_, case_.force_cfl * std::sqrt(h_ / amax_));
    }
    // Land on `until` exactly; avoid a sliver step by stretching the previous one slightly.
    const double left = until - t_;
    if (left < dt_ * 1.5 && left > 0) dt_ = left < dt_ ? left : 0.5 * left;
}

namespace {
// The pair modifier the boundaries declared (Boundary::pair_modifier, PairModifier::eq11): paper
// eq. 11 on the pairs (soil i, boundary particle j), sph::eq11_velocity_factor, from the
// fields the declaration names.
struct Eq11Pairs {
    const double* beta_max = nullptr;
    const double* d_wall = nullptr;
    const double* n[kDim] = {};
    Eq11Pairs(const ParticleStore& ps, FieldId beta, FieldId depth, FieldId normal) {
        if (beta < 0) return;
        beta_max = ps.data(beta), d_wall = ps.data(depth);
        for (int d = 0; d < kDim; ++d) n[d] = ps.data(normal, d);
    }
    double factor(const double (&xij)[kDim], std::uint32_t j) const {
        const double bm = beta_max[j];
        if (bm <= 0) return 1.0;  // soil, or a particle of a boundary without the modifier
        double nj[kDim];
        for (int d = 0; d < kDim; ++d) nj[d] = n[d][j];
        return sph::eq11_velocity_factor(bm, d_wall[j], xij, nj);
    }
};
}  // namespace

// Kernel-gradient correction matrices for momentum_correction, before pass 1 (positions at t_n):
// C_i = sum_j V_j (x_j - x_i) (x) grad_i W_ij over all neighbours (boundary particles included),
// stored inverted, row-major; a near-singular C (an isolated particle) stores the identity. Every
// particle gets one, walls too: pass 1 needs C_j of each neighbour, pass 2 reuses C_i.
template <class Shape>
void Engine::correction_matrices() {
    ScopedTimer timer{stats_.timers.seconds[PhaseTimers::interactions]};
    const KernelT<Shape> K(h_);
    const double sup2 = K.support() * K.support();
    const std::size_t n = ps_.owned();
    const double* x[kDim];
    for (int d = 0; d < kDim; ++d) x[d] = ps_.data(f_pos_, d);
    const double* rho = ps_.data(f_rho_);
    const double* m = ps_.data(f_mass_);
    double* B[kDim * kDim];
    for (int k = 0; k < kDim * kDim; ++k) B[k] = ps_.data(f_kc_, k);
    const std::uint32_t* off = search_->list().offset.data();
    const std::uint32_t* nbr = search_->list().index.data();
    if constexpr (kDim == 3) {  // second_order_correction is refused in 3D (setup_stabilisation)
#pragma omp parallel for schedule(static)
        for (std::size_t i = 0; i < n; ++i) {
            double C[3][3] = {};
            for (std::uint32_t k = off[i]; k < off[i + 1]; ++k) {
                const std::uint32_t j = nbr[k];
                double d[3], r2 = 0;
                for (int c = 0; c < 3; ++c) d[c] = x[c][i] - x[c][j], r2 += d[c] * d[c];
                if (r2 >= sup2) continue;
                const double w = -m[j] / rho[j] * K.F(std::sqrt(r2));
                for (int p = 0; p < 3; ++p)
                    for (int q = p; q < 3; ++q) C[p][q] += w * d[p] * d[q];
            }
            C[1][0] = C[0][1], C[2][0] = C[0][2], C[2][1] = C[1][2];
            double inv[3][3] = {{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}};
            sph::invert_correction(C, inv);  // the identity where C is singular
            for (int p = 0; p < 3; ++p)
                for (int q = 0; q < 3; ++q) B[3 * p + q][i] = inv[p][q];
        }
        return;
    } else {
#pragma omp parallel for schedule(static)
        for (std::size_t i = 0; i < n; ++i) {
            double C[2][2] = {};
            for (std::uint32_t k = off[i]; k < off[i + 1]; ++k) {
                const std::uint32_t j = nbr[k];
                const double dx0 = x[0][i] - x[0][j], dx1 = x[1][i] - x[1][j],
                             r2 = dx0 * dx0 + dx1 * dx1;
                if (r2 >= sup2) continue;
                sph::correction_matrix_pair_sym(C, -m[j] / rho[j] * K.F(std::sqrt(r2)), dx0, dx1);
            }
            C[1][0] = C[0][1];
            double inv[2][2] = {{1.0, 0.0}, {0.0, 1.0}};
            sph::invert_correction(C, inv);  // the identity where C is singular
            B[0][i] = inv[0][0], B[1][i] = inv[0][1], B[2][i] = inv[1][0], B[3][i] = inv[1][1];
            if (second_order_) {  // the moments T_i of second_order_stress(), soil only
                double T[3][2] = {};
                if (is_dynamic(ps_.kind[i]))
                    for (std::uint32_t k = off[i]; k < off[i + 1]; ++k) {
                        const std::uint32_t j = nbr[k];
                        const double d0 = x[0][i] - x[0][j], d1 = x[1][i] - x[1][j],
                                     r2 = d0 * d0 + d1 * d1;
                        if (r2 >= sup2) continue;
                        const double F = K.F(std::sqrt(r2)), Vj = m[j] / rho[j];
                        const double g0 = (d0 * inv[0][0] + d1 * inv[1][0]) * F,
                                     g1 = (d0 * inv[0][1] + d1 * inv[1][1]) * F;
                        const double xx[3] = {d0 * d0, d0 * d1, d1 * d1};
                        for (int bc = 0; bc < 3; ++bc)
                            T[bc][0] += Vj * xx[bc] * g0, T[bc][1] += Vj * xx[bc] * g1;
                    }
                for (int bc = 0; bc < 3; ++bc)
                    for (int d = 0; d < 2; ++d) so_T_[6 * i + 2 * bc + d] = T[bc][d];
            }
        }
    }
}

namespace {
// What the second-order passes read of each pair: positions, density, mass, C^-1 and the lists.
struct CorrectedPairs {
    const double* x[kDim];
    const double* rho;
    const double* m;
    const double* B[4];
    const std::uint32_t* off;
    const std::uint32_t* nbr;
    CorrectedPairs(const ParticleStore& ps, const NeighbourList& list, FieldId pos, FieldId density,
                   FieldId mass, FieldId kc)
        : rho(ps.data(density)), m(ps.data(mass)), off(list.offset.data()), nbr(list.index.data()) {
        for (int d = 0; d < kDim; ++d) x[d] = ps.data(pos, d);
        for (int k = 0; k < 4; ++k) B[k] = ps.data(kc, k);
    }
};
// Index of the symmetric pair (b, c) in the moments T (xx, xy, yy), as correction_matrices stores
// them.
constexpr int bcx[2][2] = {{0, 1}, {1, 2}};
}  // namespace

// second_order_correction. The corrected gradient G_i(phi) = sum_j V_j (phi_j - phi_i) g_ij,
// g_ij = C_i^-T grad_i W_ij, is exact for linear fields; for a quadratic one with Hessian A it
// returns grad phi(x_i) + T_i : A / 2, with the moments T_i^{bcd} = sum_j V_j x_ji^b x_ji^c g_ij^d
// (stored by correction_matrices). T vanishes in a regular bulk; at a free surface it is the
// gradient of a point about 0.3 dx inside the body, which in bending softens the outer rows, the
// ones that carry the stiffness (the oscillating plate's period is 3 points shorter with it,
// tests/verification/test_plate_spectrum.cpp). The rates take
//   L2_i = L_i - T_i : G_i(L) / 2,
// the Hessian estimated by the corrected gradient of the neighbours' L (soil neighbours only:
// boundary particles carry no L; next to a wall T is near zero anyway). For a symmetric
// stiffness the momentum equation must be its adjoint: the stress power sum_i V_i sigma_i : L2_i
// is sum_k (V_k sigma_k - R_k) : L_k, with Q_i^{acb} = V_i sum_d sigma_i^{ad} T_i^{bcd} / 2 and
//   R_k^{ac} = V_k sum_i Q_i^{acb} g_ik^b - Q_k^{acb} sum_j V_j g_kj^b   (soil pairs),
// so the corrected momentum term uses S_k = sigma_k - R_k / V_k (not symmetric) in place of
// sigma_k. Two more pair passes per step; a regular bulk is unchanged (T = 0 there).
template <class Shape>
void Engine::second_order_stress() {
    ScopedTimer timer{stats_.timers.seconds[PhaseTimers::interactions]};
    const KernelT<Shape> K(h_);
    const double sup2 = K.support() * K.support();
    const std::size_t n = ps_.owned();
    const CorrectedPairs g(ps_, search_->list(), f_pos_, f_rho_, f_mass_, f_kc_);
    const double* s[6] = {};
    for (int k = 0; k < kStressComponents; ++k) s[k] = ps_.data(f_stress_, k);
        // Q_i^{acb} = 1/2 V_i sum_d sigma^{ad} T^{bcd}
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        const double half_Vi =
            is_dynamic(ps_.kind[i]) ? 0.5 * g.m[i] / g.rho[i] : 0.0;  // soil only
        for (int a = 0; a < 2; ++a)
            for (int c = 0; c < 2; ++c)
                for (int b = 0; b < 2; ++b) {
                    double q = 0;
                    for (int d = 0; d < 2; ++d)
                        q += s[kVoigt[a][d]][i] * so_T_[6 * i + 2 * bcx[b][c] + d];
                    so_Q_[8 * i + 4 * a + 2 * c + b] = half_Vi * q;
                }
    }
    // R_k^{ac} = V_k sum_i sum_b Q_i^{acb} g_ik^b - sum_b Q_k^{acb} sum_j V_j g_kj^b
#pragma omp parallel for schedule(static)
    for (std::size_t k = 0; k < n; ++k) {
        for (int a = 0; a < 2; ++a)
            for (int c = 0; c < 2; ++c) so_S_[4 * k + 2 * a + c] = s[kVoigt[a][c]][k];
        if (!is_dynamic(ps_.kind[k])) continue;
        double R[2][2] = {}, sg[2] = {};
        const double Vk = g.m[k] / g.rho[k];
        for (std::uint32_t e = g.off[k]; e < g.off[k + 1]; ++e) {
            const std::uint32_t i = g.nbr[e];
            if (!is_dynamic(ps_.kind[i]))
                continue;  // the adjoint of second_order_rates' soil pairs
            const double d0 = g.x[0][i] - g.x[0][k], d1 = g.x[1][i] - g.x[1][k],
                         r2 = d0 * d0 + d1 * d1;
            if (r2 >= sup2) continue;
            const double F = K.F(std::sqrt(r2));
            // g_ik = C_i^-T grad_i W_ik, grad_i W_ik = (x_i - x_k) F
            const double gi0 = (d0 * g.B[0][i] + d1 * g.B[2][i]) * F,
                         gi1 = (d0 * g.B[1][i] + d1 * g.B[3][i]) * F;
            // g_kj with j = i: C_k^-T grad_k W_ki, grad_k = -(x_i - x_k) F
            const double gk0 = -(d0 * g.B[0][k] + d1 * g.B[2][k]) * F,
                         gk1 = -(d0 * g.B[1][k] + d1 * g.B[3][k]) * F;
            const double Vi = g.m[i] / g.rho[i];
            sg[0] += Vi * gk0, sg[1] += Vi * gk1;
            for (int a = 0; a < 2; ++a)
                for (int c = 0; c < 2; ++c)
                    R[a][c] += Vk * (so_Q_[8 * i + 4 * a + 2 * c] * gi0 +
                                     so_Q_[8 * i + 4 * a + 2 * c + 1] * gi1);
        }
        for (int a = 0; a < 2; ++a)
            for (int c = 0; c < 2; ++c) {
                R[a][c] -=
                    so_Q_[8 * k + 4 * a + 2 * c] * sg[0] + so_Q_[8 * k + 4 * a + 2 * c + 1] * sg[1];
                so_S_[4 * k + 2 * a + c] -= R[a][c] / Vk;
            }
    }
}

// L2 = L - T : G(L) / 2 after rates(), on the same geometry (see second_order_stress).
template <class Shape>
void Engine::second_order_rates() {
    ScopedTimer timer{stats_.timers.seconds[PhaseTimers::interactions]};
    const KernelT<Shape> K(h_);
    const double sup2 = K.support() * K.support();
    const std::size_t n = ps_.owned();
    const CorrectedPairs g(ps_, search_->list(), f_pos_, f_rho_, f_mass_, f_kc_);
    double* L[4];
    for (int k = 0; k < 4; ++k) L[k] = ps_.data(f_velgrad_, k);
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i)
        for (int k = 0; k < 4; ++k) so_L_[4 * i + k] = L[k][i];
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        if (!is_dynamic(ps_.kind[i])) continue;
        double G[4][2] = {};  // G^b of L^a_c (index a*2+c)
        for (std::uint32_t e = g.off[i]; e < g.off[i + 1]; ++e) {
            const std::uint32_t j = g.nbr[e];
            if (!is_dynamic(ps_.kind[j])) continue;
            const double d0 = g.x[0][i] - g.x[0][j], d1 = g.x[1][i] - g.x[1][j],
                         r2 = d0 * d0 + d1 * d1;
            if (r2 >= sup2) continue;
            const double F = K.F(std::sqrt(r2)), Vj = g.m[j] / g.rho[j];
            const double g0 = (d0 * g.B[0][i] + d1 * g.B[2][i]) * F,
                         g1 = (d0 * g.B[1][i] + d1 * g.B[3][i]) * F;
            for (int ac = 0; ac < 4; ++ac) {
                const double dl = so_L_[4 * j + ac] - so_L_[4 * i + ac];
                G[ac][0] += Vj * dl * g0, G[ac][1] += Vj * dl * g1;
            }
        }
        for (int a = 0; a < 2; ++a)
            for (int d = 0; d < 2; ++d) {
                double corr = 0;
                for (int b = 0; b < 2; ++b)
                    for (int c = 0; c < 2; ++c)
                        corr += so_T_[6 * i + 2 * bcx[b][c] + d] * G[2 * a + c][b];
                L[2 * a + d][i] = so_L_[4 * i + 2 * a + d] - 0.5 * corr;
            }
    }
}

namespace {
// g = C^-T grad W at particle i, B the row-major C^-1 fields (4 in 2D, 9 in 3D).
template <int D>
inline void corrected_gradient_at(double (&g)[D], const double* const* B, std::size_t i,
                                  const double (&gw)[D]) {
    if constexpr (D == 2) {
        sph::corrected_kernel_gradient(g, B[0][i], B[1][i], B[2][i], B[3][i], gw);
    } else {
        double Bi[9];
        for (int c = 0; c < 9; ++c) Bi[c] = B[c][i];
        sph::corrected_kernel_gradient(g, Bi, gw);
    }
}
// T += f^n (R_i + R_j), R_j from the artificial-stress fields (3 in 2D, 6 in 3D).
template <int D, int NR>
inline void add_artificial_stress_of(double (&T)[D][D], double fn, const double (&Ri)[NR],
                                     const double* const* R, std::uint32_t j) {
    double Rj[NR];
    for (int c = 0; c < NR; ++c) Rj[c] = R[c][j];
    sph::add_artificial_stress(T, fn, Ri, Rj);
}
}  // namespace

// Pass 1 (forces): paper eq. 5 from the stress at t_n, with Monaghan's artificial viscosity
// and, when on, the Monaghan (2000) / Gray et al. (2001) artificial stress
// sum_j m_j f_ij^n (R_i + R_j) grad W, f_ij = W(r_ij)/W(dx). The kernel factor F(r_ij) of
// every listed pair is kept for pass 2, which then needs no square root or kernel call.
// Corrected (momentum_correction): the stress terms use the corrected gradients C_i^-T grad W_ij
// and C_j^-T grad W_ij (Bonet & Lok 1999), sum_j m_j (sigma_i C_i^-1 / rho_i^2 + sigma_j C_j^-1 /
// rho_j^2) grad W_ij: still antisymmetric per pair (linear momentum conserved), and at a free
// surface the force sees the stress gradient that the corrected velocity gradient measures. The
// artificial viscosity and artificial stress keep the plain gradient.
template <class Shape, bool ArtificialStress, bool Morris, bool Corrected>
void Engine::forces() {
    ScopedTimer timer{stats_.timers.seconds[PhaseTimers::interactions]};
    const KernelT<Shape> K(h_);
    const double sup2 = K.support() * K.support();
    const double h = h_, eta2 = 0.01 * h_ * h_;
    const double alpha = case_.av_alpha, beta = case_.av_beta, c = c_max_;
    const Vec g = case_.gravity;
    const std::size_t n = ps_.owned();

    const double* x[kDim];
    const double* v[kDim];
    double* a[kDim];
    for (int d = 0; d < kDim; ++d)
        x[d] = ps_.data(f_pos_, d), v[d] = ps_.data(f_vel_, d), a[d] = ps_.data(f_acc_, d);
    const double* rho = ps_.data(f_rho_);
    const double* m = ps_.data(f_mass_);
    const double* s[6] = {};
    for (int k = 0; k < kStressComponents; ++k) s[k] = ps_.data(f_stress_, k);
    constexpr int nR = kDim == 2 ? 3 : 6;  // artificial stress: xx yy xy, or the Voigt six
    const double* R[nR] = {};
    if constexpr (ArtificialStress)
        for (int k = 0; k < nR; ++k) R[k] = ps_.data(f_art_, k);
    const Eq11Pairs pm(ps_, f_beta_, f_wdist_, f_normal_);
    const double* B[kDim * kDim] = {};
    if constexpr (Corrected)
        for (int k = 0; k < kDim * kDim; ++k) B[k] = ps_.data(f_kc_, k);
    const double* as_tab = as_table_.data();
    const double as_inv_dr = as_dr_ > 0 ? 1.0 / as_dr_ : 0.0;
    const Kind* kind = ps_.kind.data();
    const std::uint32_t* off = search_->list().offset.data();
    const std::uint32_t* nbr = search_->list().index.data();
    pair_f_.resize(search_->list().index.size());
    float* pf = pair_f_.data();
    const double* SO = (Corrected && second_order_) ? so_S_.data() : nullptr;

    const sph::MonaghanViscosity viscosity{alpha, beta, c, h, eta2};

    int bad = 0;
#pragma omp parallel for schedule(static) reduction(| : bad)
    for (std::size_t i = 0; i < n; ++i) {
        if (!is_dynamic(kind[i])) continue;
        double xi[kDim], vi[kDim], ai[kDim] = {}, si[kDim][kDim];
        for (int d = 0; d < kDim; ++d) xi[d] = x[d][i], vi[d] = v[d][i];
        const double rhoi = rho[i], iri2 = 1.0 / (rhoi * rhoi);
        for (int p = 0; p < kDim; ++p)
            for (int q = 0; q < kDim; ++q)
                si[p][q] = (SO ? SO[4 * i + 2 * p + q] : s[kVoigt[p][q]][i]) * iri2;
        double Ri[nR] = {};
        if constexpr (ArtificialStress) {
            if constexpr (kDim == 2)
                Ri[0] = R[0][i], Ri[1] = R[1][i], Ri[2] = R[2][i];
            else
                for (int c = 0; c < nR; ++c) Ri[c] = R[c][i];
        }
        for (std::uint32_t k = off[i]; k < off[i + 1]; ++k) {
            const std::uint32_t j = nbr[k];
            double dx[kDim], r2 = 0;
            for (int d = 0; d < kDim; ++d) dx[d] = xi[d] - x[d][j], r2 += dx[d] * dx[d];
            if (r2 >= sup2) {
                pf[k] = 0.0f;
                continue;
            }
            const double r = std::sqrt(r2);
            const double F = K.F(r);
            pf[k] = static_cast<float>(F);
            double gw[kDim], vr = 0;
            double bf = 1.0;
            if constexpr (Morris) bf = pm.factor(dx, j);
            for (int d = 0; d < kDim; ++d) gw[d] = dx[d] * F, vr += bf * (vi[d] - v[d][j]) * dx[d];
            const double rhoj = rho[j], mj = m[j], irj2 = 1.0 / (rhoj * rhoj);
            const double pi_ij = viscosity(vr, r2, rhoi, rhoj);
            // paper eq. 5: sum_j m_j (sigma_i/rho_i^2 + sigma_j/rho_j^2 - Pi_ij I) grad_i W_ij
            double T[kDim][kDim];
            double t_c[kDim] = {};  // corrected stress terms (Corrected only)
            if constexpr (Corrected) {
                // g = C^-T grad W (B row-major C^-1): the gradient rates() uses for L = L~ C^-1
                double gi[kDim], gj[kDim], sj[kDim][kDim];
                corrected_gradient_at(gi, B, i, gw);
                corrected_gradient_at(gj, B, j, gw);
                for (int p = 0; p < kDim; ++p)
                    for (int q = 0; q < kDim; ++q)
                        sj[p][q] = SO ? SO[4 * j + 2 * p + q] : s[kVoigt[p][q]][j];
                sph::corrected_stress_pair(t_c, si, gi, sj, irj2, gj);
                for (int p = 0; p < kDim; ++p)
                    for (int q = 0; q < kDim; ++q) T[p][q] = 0.0;
            } else {
                double sj[kDim][kDim];
                for (int p = 0; p < kDim; ++p)
                    for (int q = 0; q < kDim; ++q) sj[p][q] = s[kVoigt[p][q]][j];
                sph::stress_pair_tensor(T, si, sj, irj2);
            }
            if constexpr (ArtificialStress) {
                const double fn = sph::interpolate_table(as_tab, r * as_inv_dr);
                add_artificial_stress_of(T, fn, Ri, R, j);
            }
            sph::momentum_pair(ai, mj, T, pi_ij, t_c, gw);
        }
        double check = 0;
        for (int d = 0; d < kDim; ++d) a[d][i] = ai[d] + g[d], check += ai[d];
        bad |= std::isfinite(check) ? 0 : 1;
    }
    fail_together(bad != 0, [&] { report_nonfinite("acceleration", f_acc_); });
}

// Pass 2 (rates): velocity gradient and paper eq. 4 from the velocity at t_{n+1} (after the
// kick), on the geometry of pass 1. Using the new velocity is what makes the scheme
// symplectic (and stable at CFL-limited steps); using the old one is forward Euler.
// With XSPH on, the smoothed velocity correction eps sum_j (m_j / rho_ij)(v_j - v_i) W_ij too.
template <class Shape, bool Morris, bool Xsph>
void Engine::rates() {
    ScopedTimer timer{stats_.timers.seconds[PhaseTimers::interactions]};
    const KernelT<Shape> K(h_);
    const std::size_t n = ps_.owned();
    const double* x[kDim];
    const double* v[kDim];
    for (int d = 0; d < kDim; ++d) x[d] = ps_.data(f_pos_, d), v[d] = ps_.data(f_vel_, d);
    const double* rho = ps_.data(f_rho_);
    const double* m = ps_.data(f_mass_);
    double* drho = ps_.data(f_drho_);
    double* L[kDim * kDim];
    for (int k = 0; k < kDim * kDim; ++k) L[k] = ps_.data(f_velgrad_, k);
    double* xs[kDim] = {};
    if constexpr (Xsph)
        for (int d = 0; d < kDim; ++d) xs[d] = ps_.data(f_xsph_, d);
    const Eq11Pairs pm(ps_, f_beta_, f_wdist_, f_normal_);
    const double eps_x = case_.stabilisation.xsph;
    const bool correct = case_.gradient_correction;
    // With momentum_correction, C^-1 of these positions is stored already: no need to sum C here.
    const double* Bs[kDim * kDim] = {};
    if (f_kc_ >= 0)
        for (int k = 0; k < kDim * kDim; ++k) Bs[k] = ps_.data(f_kc_, k);
    const bool sum_c = correct && !Bs[0];
    const Kind* kind = ps_.kind.data();
    const std::uint32_t* off = search_->list().offset.data();
    const std::uint32_t* nbr = search_->list().index.data();
    const float* pf = pair_f_.data();
    int bad = 0;
#pragma omp parallel for schedule(static) reduction(| : bad)
    for (std::size_t i = 0; i < n; ++i) {
        if (!is_dynamic(kind[i])) continue;
        double xi[kDim], vi[kDim], Li[kDim][kDim] = {}, div = 0, xc[kDim] = {}, Ci[kDim][kDim] = {};
        for (int d = 0; d < kDim; ++d) xi[d] = x[d][i], vi[d] = v[d][i];
        for (std::uint32_t k = off[i]; k < off[i + 1]; ++k) {
            const std::uint32_t j = nbr[k];
            const double F = pf[k];
            const double Vj = m[j] / rho[j];
            double xij[kDim], r2 = 0;
            for (int d = 0; d < kDim; ++d) xij[d] = xi[d] - x[d][j], r2 += xij[d] * xij[d];
            double bf = 1.0;
            if constexpr (Morris) bf = pm.factor(xij, j);
            double gw[kDim], dv[kDim];
            for (int d = 0; d < kDim; ++d) gw[d] = xij[d] * F, dv[d] = bf * (vi[d] - v[d][j]);
            div += sph::continuity_pair(Vj, dv, gw);
            sph::velocity_gradient_pair(Li, Vj, dv, gw);
            if (sum_c) sph::correction_matrix_pair(Ci, Vj, xij, gw);
            if constexpr (Xsph) {
                if (F != 0.0 && is_dynamic(kind[j])) {
                    const double w = sph::xsph_weight(K.W(std::sqrt(r2)), m[j], rho[i], rho[j]);
                    for (int d = 0; d < kDim; ++d) xc[d] -= w * dv[d];
                }
            }
        }
        drho[i] = sph::continuity_rate(rho[i], div);  // paper eq. 4
        if (correct) {
            // Kernel gradient correction (Randles & Libersky 1996; Bonet & Lok 1999): L = L~ C^-1
            // with C = sum_j V_j (x_j - x_i) (x) grad W, so that a linear velocity field gives its
            // exact gradient, also where the support is cut by a free surface or a wall.
            double inv[kDim][kDim];
            bool use = true;  // C ~ I in the bulk; a near-singular C keeps L~
            if (sum_c)
                use = sph::invert_correction(Ci, inv);
            else if constexpr (kDim == 2)  // momentum_correction: C^-1 by correction_matrices()
                inv[0][0] = Bs[0][i], inv[0][1] = Bs[1][i], inv[1][0] = Bs[2][i],
                inv[1][1] = Bs[3][i];
            else
                for (int p = 0; p < kDim; ++p)
                    for (int q = 0; q < kDim; ++q) inv[p][q] = Bs[kDim * p + q][i];
            if (use) sph::correct_gradient(Li, inv);
        }
        double check = drho[i];
        for (int p = 0; p < kDim; ++p)
            for (int q = 0; q < kDim; ++q) L[p * kDim + q][i] = Li[p][q], check += Li[p][q];
        if constexpr (Xsph)
            for (int d = 0; d < kDim; ++d) xs[d][i] = eps_x * xc[d];
        bad |= std::isfinite(check) ? 0 : 1;
    }
    fail_together(bad != 0, [&] { report_nonfinite("velocity gradient", f_velgrad_); });
}

void Engine::dispatch_correction() {
    auto go = [&](auto shape) {
        using S = decltype(shape);
        if (second_order_) {
            const std::size_t n = ps_.size();
            so_T_.resize(6 * n), so_Q_.resize(8 * n), so_S_.resize(4 * n), so_L_.resize(4 * n);
        }
        correction_matrices<S>();
        if (second_order_) second_order_stress<S>();
    };
    if (case_.kernel == KernelType::cubic_spline)
        go(CubicSpline{});
    else
        go(WendlandC2{});
}

void Engine::dispatch_forces() {
    const bool morris = f_beta_ >= 0, corrected = f_kc_ >= 0;
    auto go = [&](auto shape) {
        using S = decltype(shape);
        if (corrected) {
            if (art_stress_)
                morris ? forces<S, true, true, true>() : forces<S, true, false, true>();
            else
                morris ? forces<S, false, true, true>() : forces<S, false, false, true>();
        } else {
            if (art_stress_)
                morris ? forces<S, true, true, false>() : forces<S, true, false, false>();
            else
                morris ? forces<S, false, true, false>() : forces<S, false, false, false>();
        }
    };
    if (case_.kernel == KernelType::cubic_spline)
        go(CubicSpline{});
    else
        go(WendlandC2{});
}

void Engine::dispatch_rates() {
    const bool morris = f_beta_ >= 0, xsph = f_xsph_ >= 0;
    auto go = [&](auto shape) {
        using S = decltype(shape);
        if (xsph)
            morris ? rates<S, true, true>() : rates<S, false, true>();
        else
            morris ? rates<S, true, false>() : rates<S, false, false>();
        if (second_order_) second_order_rates<S>();
    };
    if (case_.kernel == KernelType::cubic_spline)
        go(CubicSpline{});
    else
        go(WendlandC2{});
}

// R_i of the artificial stress (Gray, Monaghan & Swift 2001, eqs. 23-25): in the principal
// frame of the in-plane stress, R' = -eps sigma'/rho^2 for a tensile principal stress, else 0.
void Engine::compute_artificial_stress() {
    const std::size_t n = ps_.owned();
    const double* s[6] = {};
    for (int k = 0; k < kStressComponents; ++k) s[k] = ps_.data(f_stress_, k);
    const double* rho = ps_.data(f_rho_);
    const Kind* kind = ps_.kind.data();
    const double eps = case_.stabilisation.as_epsilon;
    if constexpr (kDim == 3) {
        // R = sum over the tensile principal stresses p_k of -eps p_k / rho^2 n_k (x) n_k
        double* R[6];
        for (int k = 0; k < 6; ++k) R[k] = ps_.data(f_art_, k);
#pragma omp parallel for schedule(static)
        for (std::size_t i = 0; i < n; ++i) {
            double Ri[6] = {};
            if (is_dynamic(kind[i])) {
                Eigen::Matrix3d S;
                S << s[0][i], s[3][i], s[4][i], s[3][i], s[1][i], s[5][i], s[4][i], s[5][i],
                    s[2][i];
                Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
                es.computeDirect(S);
                const double irho2 = 1.0 / (rho[i] * rho[i]);
                Eigen::Matrix3d Rm = Eigen::Matrix3d::Zero();
                for (int k = 0; k < 3; ++k) {
                    const double pk = es.eigenvalues()(k);
                    if (pk > 0) {
                        const Eigen::Vector3d nk = es.eigenvectors().col(k);
                        Rm += (-eps * pk * irho2) * (nk * nk.transpose());
                    }
                }
                Ri[0] = Rm(0, 0), Ri[1] = Rm(1, 1), Ri[2] = Rm(2, 2);
                Ri[3] = Rm(0, 1), Ri[4] = Rm(0, 2), Ri[5] = Rm(1, 2);
            }
            for (int k = 0; k < 6; ++k) R[k][i] = Ri[k];
        }
        return;
    }
    double* R[3];
    for (int k = 0; k < 3; ++k) R[k] = ps_.data(f_art_, k);
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        if (!is_dynamic(kind[i])) {
            R[0][i] = R[1][i] = R[2][i] = 0;
            continue;
        }
        double Ri[3];
        sph::gray_artificial_stress(s[0][i], s[1][i], s[3][i], rho[i], eps, Ri);
        R[0][i] = Ri[0], R[1][i] = Ri[1], R[2][i] = Ri[2];
    }
}

// Stress regularisation over soil of the same material, j including i, every N steps
// (Nguyen et al. 2017 use N = 40):
//   Shepard: sigma_i = sum_j sigma_j V_j W_ij / sum_j V_j W_ij;
//   MLS (first order, Dilts 1999): the same with W_ij corrected by a linear basis so that a
//   linear stress field is reproduced exactly, also next to walls and free surfaces.
// A zeroth-order (Shepard) filter is biased wherever the support is truncated, and nothing
// restores a statically indeterminate component (sigma_xx of a confined column drifts by 16 %
// in the geostatic check); MLS does not have this bias, so "auto" picks MLS.
void Engine::regularise_stress() {
    ScopedTimer timer{stats_.timers.seconds[PhaseTimers::constitutive]};
    const std::size_t n = ps_.owned();
    const Kernel K(case_.kernel, h_);
    const double sup2 = K.support() * K.support(), w0 = K.W(0.0);
    const bool mls = case_.stabilisation.regularisation != Regularisation::shepard;
    const double* x[kDim];
    for (int d = 0; d < kDim; ++d) x[d] = ps_.data(f_pos_, d);
    double* s[6] = {};
    for (int k = 0; k < kStressComponents; ++k) s[k] = ps_.data(f_stress_, k);
    const double* rho = ps_.data(f_rho_);
    const double* m = ps_.data(f_mass_);
    const Kind* kind = ps_.kind.data();
    const std::uint8_t* mat = ps_.material.data();
    const NeighbourList& nl = search_->list();
    constexpr int nc = kStressComponents;
    reg_buf_.resize(nc * n);
    double* out = reg_buf_.data();
    if constexpr (kDim == 3) {  // the 3D linear basis p = (1, x, y, z)
#pragma omp parallel for schedule(static)
        for (std::size_t i = 0; i < n; ++i) {
            if (!is_dynamic(kind[i])) continue;
            auto same = [&](std::uint32_t j) { return is_dynamic(kind[j]) && mat[j] == mat[i]; };
            auto weight = [&](std::uint32_t j, double(&d)[3]) {
                double r2 = 0;
                for (int c = 0; c < 3; ++c) d[c] = x[c][i] - x[c][j], r2 += d[c] * d[c];
                return r2 < sup2 ? K.W(std::sqrt(r2)) * m[j] / rho[j] : 0.0;
            };
            double beta[4] = {1.0, 0.0, 0.0, 0.0};
            if (mls) {
                double A[4][4] = {};
                A[0][0] = m[i] / rho[i] * w0;
                for (std::uint32_t j : nl.of(i)) {
                    if (!same(j)) continue;
                    double d[3];
                    const double w = weight(j, d);
                    sph::mls_moment_pair(A, w, d);
                }
                sph::mls_linear_correction(A, beta);  // Shepard where A is singular
            }
            const double wi = m[i] / rho[i] * w0 * (mls ? beta[0] : 1.0);
            double sw = wi, acc[nc];
            for (int c = 0; c < nc; ++c) acc[c] = s[c][i] * wi;
            for (std::uint32_t j : nl.of(i)) {
                if (!same(j)) continue;
                double d[3];
                double w = weight(j, d);
                if (mls) w = sph::mls_weight(beta, w, d);
                sw += w;
                for (int c = 0; c < nc; ++c) acc[c] += s[c][j] * w;
            }
            for (int c = 0; c < nc; ++c) out[nc * i + c] = acc[c] / sw;
        }
    } else {
#pragma omp parallel for schedule(static)
        for (std::size_t i = 0; i < n; ++i) {
            if (!is_dynamic(kind[i])) continue;
            auto same = [&](std::uint32_t j) { return is_dynamic(kind[j]) && mat[j] == mat[i]; };
            auto weight = [&](std::uint32_t j, double& dxo, double& dyo) {
                dxo = x[0][i] - x[0][j], dyo = x[1][i] - x[1][j];
                const double r2 = dxo * dxo + dyo * dyo;
                return r2 < sup2 ? K.W(std::sqrt(r2)) * m[j] / rho[j] : 0.0;
            };
            // beta: the MLS correction (1, dx, dy) . beta, from A beta = e1 (A = sum V W p p^T)
            double beta[3] = {1.0, 0.0, 0.0};
            if (mls) {
                double A[3][3] = {};
                const double vi = m[i] / rho[i] * w0;
                A[0][0] = vi;
                for (std::uint32_t j : nl.of(i)) {
                    if (!same(j)) continue;
                    double dx, dy;
                    const double w = weight(j, dx, dy);
                    sph::mls_moment_pair(A, w, dx, dy);
                }
                // Cramer's rule for the first column of A^-1; Shepard where A is singular.
                sph::mls_linear_correction(A, beta);
            }
            const double wi = m[i] / rho[i] * w0 * (mls ? beta[0] : 1.0);
            double sw = wi, acc[nc];
            for (int c = 0; c < nc; ++c) acc[c] = s[c][i] * wi;
            for (std::uint32_t j : nl.of(i)) {
                if (!same(j)) continue;
                double dx, dy;
                double w = weight(j, dx, dy);
                if (mls) w = sph::mls_weight(beta, w, dx, dy);
                sw += w;
                for (int c = 0; c < nc; ++c) acc[c] += s[c][j] * w;
            }
            // MLS weights already sum to one; dividing by sw keeps Shepard's normalisation too.
            for (int c = 0; c < nc; ++c) out[nc * i + c] = acc[c] / sw;
        }
    }
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i)
        if (is_dynamic(kind[i]))
            for (int c = 0; c < nc; ++c) s[c][i] = out[nc * i + c];
}

void Engine::report_nonfinite(const char* what, FieldId f) const {
    const std::size_t n = ps_.owned();
    for (std::size_t i = 0; i < n; ++i) {
        if (!is_dynamic(ps_.kind[i])) continue;
        bool ok = true;
        for (int k = 0; k < ps_.components(f); ++k) ok = ok && std::isfinite(ps_.data(f, k)[i]);
        if (!ok) {
            std::ostringstream os;
            os << "non-finite " << what << " at t = " << t_ << " s, step " << stats_.steps
               << ", particle " << ps_.id[i] << " at (" << ps_.data(f_pos_, 0)[i] << ", "
               << ps_.data(f_pos_, 1)[i] << ")";
            throw NumericalError(os.str());
        }
    }
    throw NumericalError(std::string("non-finite ") + what + " (particle not located)");
}

void Engine::update_stress() {
    ScopedTimer timer{stats_.timers.seconds[PhaseTimers::constitutive]};
    StressBatch b;
    b.store = &ps_;
    b.dt = dt_;
    for (int k = 0; k < kStressComponents; ++k) b.s[k] = ps_.data(f_stress_, k);
    for (int k = 0; k < kDim * kDim; ++k) b.L[k] = ps_.data(f_velgrad_, k);
    b.rho = ps_.data(f_rho_);
    for (std::size_t mat = 0; mat < material_index_.size(); ++mat) {
        const auto& idx = material_index_[mat];
        if (idx.empty()) continue;
        // Jaumann rotation (kinematic, the same for every model), then the model's material rate.
        const double dt = dt_;
        double* const* s = b.s;
        const double* const* L = b.L;
#pragma omp parallel for schedule(static)
        for (std::size_t k = 0; k < idx.size(); ++k) {
            const std::uint32_t i = idx[k];
            double Li[kDim * kDim];
            for (int c = 0; c < kDim * kDim; ++c) Li[c] = L[c][i];
            const Spin w = spin_of<kDim>(Li);
            Sym3 t{s[0][i], s[1][i], s[2][i], s[3][i], 0, 0};
            if constexpr (kDim == 3) t.xz = s[4][i], t.yz = s[5][i];
            jaumann_rotate(t, w.xy, w.xz, w.yz, dt);
            s[0][i] = t.xx, s[1][i] = t.yy, s[3][i] = t.xy;
            if constexpr (kDim == 3) s[2][i] = t.zz, s[4][i] = t.xz, s[5][i] = t.yz;
        }
        // The rotated stress, so that the rate below is the model's own (co-rotational) one.
        if (f_srate_ >= 0)
            for (int c = 0; c < kStressComponents; ++c) {
                double* r = ps_.data(f_srate_, c);
                const double* sc = s[c];
#pragma omp parallel for schedule(static)
                for (std::size_t k = 0; k < idx.size(); ++k) r[idx[k]] = sc[idx[k]];
            }
        b.index = idx;
        active_[mat]->update(b);
        if (f_srate_ >= 0)
            for (int c = 0; c < kStressComponents; ++c) {
                double* r = ps_.data(f_srate_, c);
                const double* sc = s[c];
#pragma omp parallel for schedule(static)
                for (std::size_t k = 0; k < idx.size(); ++k)
                    r[idx[k]] = (sc[idx[k]] - r[idx[k]]) / dt;
            }
    }
}

// Rayleigh stiffness part: sigma += beta_K (lambda tr(D) I + 2 mu D), the elastic stiffness
// (the active model's elastic moduli, also for Drucker-Prager) times the strain rate D of the
// last rates pass (v_n). Only the momentum equation sees it: restore_stress() puts the stored
// stress back after the forces, so the constitutive state never accumulates it.
void Engine::add_viscous_stress() {
    ScopedTimer timer{stats_.timers.seconds[PhaseTimers::constitutive]};
    constexpr int nc = kStressComponents;
    ray_saved_.resize(nc * ps_.owned());
    double* saved = ray_saved_.data();
    double* s[6] = {};
    for (int k = 0; k < nc; ++k) s[k] = ps_.data(f_stress_, k);
    const double* L[kDim * kDim];
    for (int k = 0; k < kDim * kDim; ++k) L[k] = ps_.data(f_velgrad_, k);
    for (std::size_t mat = 0; mat < material_index_.size(); ++mat) {
        const auto& idx = material_index_[mat];
        if (idx.empty()) continue;
        const ElasticModuli el = active_[mat]->elastic();
        const double bl = ray_.beta * (el.bulk - 2.0 * el.shear / 3.0),
                     b2m = ray_.beta * 2.0 * el.shear;
        if constexpr (kDim == 3) {
            // the full strain rate D = (L + L^T) / 2; beta_K C : D, or beta_K C : D_e capped as
            // in 2D below
            const bool elastic_rate = ray_.elastic_rate && f_srate_ >= 0;
            const double* r[6] = {};
            if (elastic_rate)
                for (int c = 0; c < 6; ++c) r[c] = ps_.data(f_srate_, c);
            const double beta = ray_.beta;
#pragma omp parallel for schedule(static)
            for (std::size_t k = 0; k < idx.size(); ++k) {
                const std::uint32_t i = idx[k];
                for (int c = 0; c < nc; ++c) saved[nc * i + c] = s[c][i];
                const double dxx = L[0][i], dyy = L[4][i], dzz = L[8][i],
                             dxy = 0.5 * (L[1][i] + L[3][i]), dxz = 0.5 * (L[2][i] + L[6][i]),
                             dyz = 0.5 * (L[5][i] + L[7][i]);
                const double tr = bl * (dxx + dyy + dzz);
                double t[6] = {tr + b2m * dxx, tr + b2m * dyy, tr + b2m * dzz,
                               b2m * dxy,      b2m * dxz,      b2m * dyz};
                if (elastic_rate) {
                    double e[6], nt = 0, ne = 0;
                    for (int c = 0; c < 6; ++c) {
                        e[c] = beta * r[c][i];
                        const double wc = c < 3 ? 1.0 : 2.0;
                        nt += wc * t[c] * t[c], ne += wc * e[c] * e[c];
                    }
                    const double f = ne > nt ? (ne > 0 ? std::sqrt(nt / ne) : 0.0) : 1.0;
                    for (int c = 0; c < 6; ++c) t[c] = e[c] * f;
                }
                for (int c = 0; c < 6; ++c) s[c][i] += t[c];
            }
            continue;
        }
        if (ray_.elastic_rate && f_srate_ >= 0) {
            // beta_K C : D_e with C : D_e the co-rotational stress rate the model returned in the
            // last update: equal to C : D while the particle is elastic, smaller (tangent to the
            // yield surface) while it flows, so the damping does not act as a viscosity on the
            // plastic flow. Its norm is capped at |beta_K C : D|: a return that drops a particle's
            // stress at once (tension cut-off) would otherwise give a one-step spike.
            const double* r[4] = {ps_.data(f_srate_, 0), ps_.data(f_srate_, 1),
                                  ps_.data(f_srate_, 2), ps_.data(f_srate_, 3)};
            const double beta = ray_.beta;
#pragma omp parallel for schedule(static)
            for (std::size_t k = 0; k < idx.size(); ++k) {
                const std::uint32_t i = idx[k];
                for (int c = 0; c < nc; ++c) saved[nc * i + c] = s[c][i];
                const double dxx = L[0][i], dyy = L[3][i], dxy = 0.5 * (L[1][i] + L[2][i]);
                const double tr = bl * (dxx + dyy);
                const double t0 = tr + b2m * dxx, t1 = tr + b2m * dyy, t2 = tr, t3 = b2m * dxy;
                double e0 = beta * r[0][i], e1 = beta * r[1][i], e2 = beta * r[2][i],
                       e3 = beta * r[3][i];
                const double nt = t0 * t0 + t1 * t1 + t2 * t2 + 2 * t3 * t3,
                             ne = e0 * e0 + e1 * e1 + e2 * e2 + 2 * e3 * e3;
                if (ne > nt) {
                    const double f = ne > 0 ? std::sqrt(nt / ne) : 0.0;
                    e0 *= f, e1 *= f, e2 *= f, e3 *= f;
                }
                s[0][i] += e0;
                s[1][i] += e1;
                s[2][i] += e2;
                s[3][i] += e3;
            }
            continue;
        }
#pragma omp parallel for schedule(static)
        for (std::size_t k = 0; k < idx.size(); ++k) {
            const std::uint32_t i = idx[k];
            for (int c = 0; c < nc; ++c) saved[nc * i + c] = s[c][i];
            const double dxx = L[0][i], dyy = L[3][i], dxy = 0.5 * (L[1][i] + L[2][i]);
            const double tr = bl * (dxx + dyy);  // plane strain: D_zz = 0
            s[0][i] += tr + b2m * dxx;
            s[1][i] += tr + b2m * dyy;
            s[2][i] += tr;
            s[3][i] += b2m * dxy;
        }
    }
}

void Engine::restore_stress() {
    constexpr int nc = kStressComponents;
    const double* saved = ray_saved_.data();
    double* s[6] = {};
    for (int k = 0; k < nc; ++k) s[k] = ps_.data(f_stress_, k);
    for (const auto& idx : material_index_) {
#pragma omp parallel for schedule(static)
        for (std::size_t k = 0; k < idx.size(); ++k) {
            const std::uint32_t i = idx[k];
            for (int c = 0; c < nc; ++c) s[c][i] = saved[nc * i + c];
        }
    }
}

// Kick: v_{n+1} = (v_n + dt a_n) / (1 + c dt). The semi-implicit damping is stable for
// any damping coefficient c.
//
// With Rayleigh damping its mass part acts on the velocity relative to the base motion,
// a = ... - alpha_M (v - v_base): a rigid-body motion with the shaking base is not damped, only
// the soil's motion relative to it (the relative-coordinate form of site response codes); with no
// ground motion v_base = 0 and it is the absolute velocity. Semi-implicit as the other term:
//   v_{n+1} = (v_n + dt a_n + alpha_M dt v_base(t_{n+1})) / (1 + (c + alpha_M) dt).
void Engine::kick() {
    ScopedTimer timer{stats_.timers.seconds[PhaseTimers::integration]};
    if (ray_.alpha > 0) {
        kick_rayleigh();
        return;
    }
    const std::size_t n = ps_.owned();
    double* v[kDim];
    const double* a[kDim];
    for (int d = 0; d < kDim; ++d) v[d] = ps_.data(f_vel_, d), a[d] = ps_.data(f_acc_, d);
    const Kind* kind = ps_.kind.data();
    const double dt = dt_, damp = 1.0 / (1.0 + damping_ * dt_);
    double vmax2 = 0, amax2 = 0;
#pragma omp parallel for schedule(static) reduction(max : vmax2, amax2)
    for (std::size_t i = 0; i < n; ++i) {
        if (!is_dynamic(kind[i])) continue;
        double v2 = 0, a2 = 0;
        for (int d = 0; d < kDim; ++d) {
            const double vn = (v[d][i] + dt * a[d][i]) * damp;
            v[d][i] = vn;
            v2 += vn * vn;
            a2 += a[d][i] * a[d][i];
        }
        vmax2 = std::max(vmax2, v2);
        amax2 = std::max(amax2, a2);
    }
    set_kick_maxima(vmax2, amax2);
}

// The largest speed and acceleration of the kick (the next dt's and the health check's), from
// the squares its loop found; across ranks the global maxima.
void Engine::set_kick_maxima(double vmax2, double amax2) {
    vmax_ = std::sqrt(vmax2);
    amax_ = std::sqrt(amax2);
    if (dist_) {
        ScopedTimer t{dist_->report.reduce_s};
        vmax_ = dist_->comm->max(vmax_), amax_ = dist_->comm->max(amax_);
    }
}

// The kick with Rayleigh's mass part (see kick()).
void Engine::kick_rayleigh() {
    const std::size_t n = ps_.owned();
    double* v[kDim];
    const double* a[kDim];
    for (int d = 0; d < kDim; ++d) v[d] = ps_.data(f_vel_, d), a[d] = ps_.data(f_acc_, d);
    const Kind* kind = ps_.kind.data();
    const double dt = dt_, damp = 1.0 / (1.0 + (damping_ + ray_.alpha) * dt_);
    const Vec vb = base_motion(t_ + dt_).vel;
    double pull[kDim];
    for (int d = 0; d < kDim; ++d) pull[d] = ray_.alpha * dt * vb[d];
    double vmax2 = 0, amax2 = 0;
#pragma omp parallel for schedule(static) reduction(max : vmax2, amax2)
    for (std::size_t i = 0; i < n; ++i) {
        if (!is_dynamic(kind[i])) continue;
        double v2 = 0, a2 = 0;
        for (int d = 0; d < kDim; ++d) {
            const double vn = (v[d][i] + dt * a[d][i] + pull[d]) * damp;
            v[d][i] = vn;
            v2 += vn * vn;
            a2 += a[d][i] * a[d][i];
        }
        vmax2 = std::max(vmax2, v2);
        amax2 = std::max(amax2, a2);
    }
    set_kick_maxima(vmax2, amax2);
}

// Drift: x_{n+1} = x_n + dt v_{n+1}, rho_{n+1} = rho_n + dt drho; a particle leaving the
// domain or a velocity beyond 10 c_p is a numerical failure.
void Engine::drift() {
    ScopedTimer timer{stats_.timers.seconds[PhaseTimers::integration]};
    const std::size_t n = ps_.owned();
    double* x[kDim];
    const double* v[kDim];
    for (int d = 0; d < kDim; ++d) x[d] = ps_.data(f_pos_, d), v[d] = ps_.data(f_vel_, d);
    double* rho = ps_.data(f_rho_);
    const double* drho = ps_.data(f_drho_);
    const Kind* kind = ps_.kind.data();
    const double dt = dt_;
    const Vec lo = case_.domain_lo, hi = case_.domain_hi;
    const double* xs[kDim] = {};
    if (f_xsph_ >= 0)
        for (int d = 0; d < kDim; ++d) xs[d] = ps_.data(f_xsph_, d);
    int outside = 0;
#pragma omp parallel for schedule(static) reduction(| : outside)
    for (std::size_t i = 0; i < n; ++i) {
        if (!is_dynamic(kind[i])) continue;
        for (int d = 0; d < kDim; ++d) {
            x[d][i] += dt * (xs[0] ? v[d][i] + xs[d][i] : v[d][i]);
            outside |= (x[d][i] < lo[d] || x[d][i] > hi[d]) ? 1 : 0;
        }
        rho[i] += dt * drho[i];
    }
    fail_together(outside || vmax_ > 10.0 * c_max_, [&] {
        for (std::size_t i = 0; i < n; ++i) {
            if (!is_dynamic(kind[i])) continue;
            double v2 = 0;
            bool out = false;
            for (int d = 0; d < kDim; ++d)
                v2 += v[d][i] * v[d][i], out = out || x[d][i] < lo[d] || x[d][i] > hi[d];
            if (out && std::sqrt(v2) <= kLeavingSpeed * c_max_) throw domain_exit(i);
            if (out || std::sqrt(v2) > 10.0 * c_max_) {
                std::ostringstream os;
                os << (out ? "particle left the domain" : "velocity blow-up (|v| > 10 c_p)")
                   << " at t = " << t_ << " s, step " << stats_.steps << ", particle " << ps_.id[i]
                   << " at (" << x[0][i] << ", " << x[1][i] << "), |v| = " << std::sqrt(v2)
                   << " m/s";
                throw NumericalError(os.str());
            }
        }
    });
}

// Soil leaving [domain] at no more than a quarter of the P-wave speed (kLeavingSpeed) is not a
// blow-up (that flings particles out near or beyond c_p): it is soil that went where the model
// has no ground, e.g. off the end of a floor. Say which body, where, past which side, and the
// boundary nearest to it.
DomainExitError Engine::domain_exit(std::size_t i) const {
    const std::size_t nb = case_.bodies.size();
    const double* x[kDim];
    const double* v[kDim];
    for (int d = 0; d < kDim; ++d) x[d] = ps_.data(f_pos_, d), v[d] = ps_.data(f_vel_, d);
    const double* x0[kDim];
    for (int d = 0; d < kDim; ++d) x0[d] = ps_.data(f_pos0_, d);
    const Vec lo = case_.domain_lo, hi = case_.domain_hi;
    static const char* const kLow[] = {"left", kDim == 2 ? "bottom" : "front", "bottom"};
    static const char* const kHigh[] = {"right", kDim == 2 ? "top" : "back", "top"};
    std::ostringstream os;
    os.precision(6);
    const std::size_t g = ps_.group[i];
    const std::string owner = g < nb ? "bodies." + case_.bodies[g].name
                              : g - nb < boundaries_.size()
                                  ? "boundaries." + boundaries_[g - nb].name
                                  : std::string("a soil particle");
    double v2 = 0;
    for (int d = 0; d < kDim; ++d) v2 += v[d][i] * v[d][i];
    os << "soil of " << owner << " left the domain at t = " << t_ << " s, step " << stats_.steps
       << ": particle " << ps_.id[i] << " (from (" << x0[0][i] << ", " << x0[kDim - 1][i]
       << ")) at (" << x[0][i] << ", " << x[kDim - 1][i] << "), |v| = " << std::sqrt(v2)
       << " m/s, past the domain's ";
    bool first = true;
    for (int d = 0; d < kDim; ++d) {
        const bool below = x[d][i]<lo[d], above = x[d][i]> hi[d];
        if (!below && !above) continue;
        os << (first ? "" : " and ") << (below ? kLow[d] : kHigh[d]) << " side ("
           << (below ? "domain.min[" : "domain.max[") << d << "] = " << (below ? lo[d] : hi[d])
           << " m)";
        first = false;
    }
    // The boundary nearest to where it left, with its extent: soil falls off its end.
    double best = std::numeric_limits<double>::infinity();
    std::size_t best_k = boundaries_.size();
    std::vector<Vec> blo(boundaries_.size()), bhi(boundaries_.size());
    for (auto& b : blo) b.fill(std::numeric_limits<double>::infinity());
    for (auto& b : bhi) b.fill(-std::numeric_limits<double>::infinity());
    for (std::size_t j = 0; j < ps_.size(); ++j) {
        if (is_dynamic(ps_.kind[j]) || ps_.group[j] < nb || ps_.group[j] - nb >= boundaries_.size())
            continue;
        const std::size_t k = ps_.group[j] - nb;
        double r2 = 0;
        for (int d = 0; d < kDim; ++d) {
            r2 += (x[d][j] - x[d][i]) * (x[d][j] - x[d][i]);
            blo[k][d] = std::min(blo[k][d], x[d][j]);
            bhi[k][d] = std::max(bhi[k][d], x[d][j]);
        }
        if (r2 < best) best = r2, best_k = k;
    }
    if (best_k < boundaries_.size()) {
        const BoundaryInstance& b = boundaries_[best_k];
        os << "; the nearest boundary, boundaries." << b.name << " (" << b.type << "), spans x = ["
           << blo[best_k][0] << ", " << bhi[best_k][0] << "] m, y = [" << blo[best_k][kDim - 1]
           << ", " << bhi[best_k][kDim - 1] << "] m";
    }
    os << " (soil that leaves the model's ground, not a blow-up: extend the boundary or "
          "[domain], or shorten the run)";
    return DomainExitError(os.str());
}

void Engine::check_state() {
    const std::size_t n = ps_.owned();
    const double* s[6] = {};
    for (int k = 0; k < kStressComponents; ++k) s[k] = ps_.data(f_stress_, k);
    int bad = 0;
#pragma omp parallel for schedule(static) reduction(| : bad)
    for (std::size_t i = 0; i < n; ++i) {
        double sum = 0;
        for (int k = 0; k < kStressComponents; ++k) sum += s[k][i];
        bad |= std::isfinite(sum) ? 0 : 1;
    }
    fail_together(bad != 0, [&] {
        for (std::size_t i = 0; i < n; ++i) {
            double sum = 0;
            for (int k = 0; k < kStressComponents; ++k) sum += s[k][i];
            if (!std::isfinite(sum)) {
                std::ostringstream os;
                os << "non-finite stress from the constitutive model of material '"
                   << case_.materials[ps_.material[i]].name << "' at t = " << t_ << " s, step "
                   << stats_.steps << ", particle " << ps_.id[i];
                throw NumericalError(os.str());
            }
        }
    });
}

void Engine::boundary_phase(unsigned phase) {
    if (boundaries_.empty()) return;
    ScopedTimer timer{stats_.timers.seconds[PhaseTimers::boundaries]};
    const Kernel kernel(case_.kernel, h_);
    for (auto& b : boundaries_) {
        if (!(b.phases & phase)) continue;
        // Positions after the drift belong to t + dt; everything before to t.
        const double t = phase == kPhasePostIntegration ? t_ + dt_ : t_;
        const BoundaryStep st{ps_,     search_->list(), kernel,     b.own,    t, dt_, case_.gravity,
                              motion_, base_motion(t),  ray_.alpha, ray_.beta};
        if (phase == kPhasePreInteraction)
            b.impl->pre_interaction(st);
        else if (phase == kPhaseAfterKick)
            b.impl->after_kick(st);
        else
            b.impl->post_integration(st);
    }
}

const char* step_phase_name(StepPhase p) {
    switch (p) {
        case StepPhase::neighbour_search:
            return "neighbour_search";
        case StepPhase::time_step:
            return "time_step";
        case StepPhase::viscous_stress:
            return "viscous_stress";
        case StepPhase::boundaries_pre:
            return "boundaries_pre";
        case StepPhase::artificial_stress:
            return "artificial_stress";
        case StepPhase::gradient_correction:
            return "gradient_correction";
        case StepPhase::forces:
            return "forces";
        case StepPhase::restore_stress:
            return "restore_stress";
        case StepPhase::kick:
            return "kick";
        case StepPhase::boundaries_after_kick:
            return "boundaries_after_kick";
        case StepPhase::rates:
            return "rates";
        case StepPhase::stress:
            return "stress";
        case StepPhase::regularisation:
            return "regularisation";
        case StepPhase::check_state:
            return "check_state";
        case StepPhase::drift:
            return "drift";
        case StepPhase::boundaries_post:
            return "boundaries_post";
    }
    return "?";
}

// The step's phase list, the one place that decides what a step does: symplectic Euler,
// forces from (x_n, sigma_n); kick; rates from v_{n+1}; stress and positions to t_{n+1}.
// Rayleigh's stiffness part (viscous): the viscous stress is in the soil's stress from
// viscous_stress to the forces (so that the boundaries extrapolate and the artificial stress
// sees the stress the momentum equation uses), then restore_stress puts the stored state back
// bit for bit.
std::vector<StepPhase> Engine::phases_for(bool viscous) const {
    auto declared = [&](unsigned phase) {
        for (const auto& b : boundaries_)
            if (b.phases & phase) return true;
        return false;
    };
    using P = StepPhase;
    std::vector<P> ph{P::neighbour_search, P::time_step};
    if (viscous) ph.push_back(P::viscous_stress);
    if (declared(kPhasePreInteraction)) ph.push_back(P::boundaries_pre);
    if (art_stress_) ph.push_back(P::artificial_stress);
    if (f_kc_ >= 0) ph.push_back(P::gradient_correction);
    ph.push_back(P::forces);
    if (viscous) ph.push_back(P::restore_stress);
    ph.push_back(P::kick);
    if (declared(kPhaseAfterKick)) ph.push_back(P::boundaries_after_kick);
    ph.push_back(P::rates);
    ph.push_back(P::stress);
    if (regularise_) ph.push_back(P::regularisation);
    ph.push_back(P::check_state);
    ph.push_back(P::drift);
    if (declared(kPhasePostIntegration)) ph.push_back(P::boundaries_post);
    return ph;
}

std::vector<StepPhase> Engine::step_phases(int s) const {
    return phases_for(rayleigh(s).beta > 0);
}

void Engine::run_phase(StepPhase p, double until) {
    if (dist_) sync_before(p);
    switch (p) {
        case StepPhase::neighbour_search:
            if (dist_ ? needs_rebuild_distributed() : search_->needs_rebuild(ps_))
                rebuild_neighbours();
            break;
        case StepPhase::time_step:
            compute_dt(until);
            break;
        case StepPhase::viscous_stress:
            add_viscous_stress();
            break;
        case StepPhase::boundaries_pre:
            boundary_phase(kPhasePreInteraction);
            break;
        case StepPhase::artificial_stress:
            compute_artificial_stress();
            break;
        case StepPhase::gradient_correction:
            dispatch_correction();
            break;
        case StepPhase::forces:
            dispatch_forces();
            break;
        case StepPhase::restore_stress:
            restore_stress();
            break;
        case StepPhase::kick:
            kick();
            break;
        case StepPhase::boundaries_after_kick:
            boundary_phase(kPhaseAfterKick);
            break;
        case StepPhase::rates:
            dispatch_rates();
            break;
        case StepPhase::stress:
            update_stress();
            break;
        case StepPhase::regularisation:
            if ((stats_.steps + 1) % case_.stabilisation.regularisation_every == 0)
                regularise_stress();
            break;
        case StepPhase::check_state:
            check_state();
            break;
        case StepPhase::drift:
            drift();
            break;
        case StepPhase::boundaries_post:
            boundary_phase(kPhasePostIntegration);
            break;
    }
    if (dist_) sync_after(p);
}

// One step: the phases of the current stage (phases_for), in order.
void Engine::step(double until) {
    if (dist_) dist_->state_synced = dist_->vel_synced = false;
    for (const StepPhase p : phases_) run_phase(p, until);
    t_ += dt_;
    ++stats_.steps;
    stats_.sim_time = t_;
    stats_.min_dt = stats_.steps == 1 ? dt_ : std::min(stats_.min_dt, dt_);
    stats_.max_dt = std::max(stats_.max_dt, dt_);
}

// stop_at_rest: the stage ends once the soil's kinetic energy has stayed below `fraction` of
// its stage peak for `window` of simulated time (half the fundamental shear period 4 H / Vs,
// a full cycle of the energy of the slowest mode) and at least 20 consecutive steps.
void Engine::check_rest(double fraction, double window) {
    const double ke = kinetic_energy();
    ke_peak_ = std::max(ke_peak_, ke);
    if (ke_peak_ > 0 && ke < fraction * ke_peak_) {
        if (rest_since_ < 0) rest_since_ = t_, rest_steps_ = 0;
        ++rest_steps_;
        if (t_ - rest_since_ >= window && rest_steps_ >= 20) stage_done_ = true;
    } else {
        rest_since_ = -1, rest_steps_ = 0;
    }
    StageReport& r = stage_reports_.back();
    r.peak_kinetic_energy = ke_peak_, r.end_kinetic_energy = ke;
}

RunEnd Engine::run(RunObserver& obs, const RunControl& ctl) {
    const auto wall0 = Clock::now();
    run_wall0_ = wall0;
    stats_.dynamic_particles = count(Kind::soil);
    auto timed = [&](auto&& f) {
        ScopedTimer timer{stats_.timers.seconds[PhaseTimers::output]};
        if (dist_)
            with_global_view(f);  // across ranks: the observers run on rank 0, on every particle
        else
            f();
    };
    const OutputCase& out = case_.output;
    timed([&] { obs.on_start(*this); });
    const double total = end_time();
    bool continuing = resumed_;  // inside a stage that a checkpoint left off
    if (!resumed_) {
        next_monitor_ = 0, next_snapshot_ = out.snapshot_interval,
        next_checkpoint_ = out.checkpoint_interval;
        stage_start_ = 0, stage_ = 0;
        stage_reports_.clear();
        timed([&] { obs.on_monitor_sample(*this); });
    }
    struct WallClock {
        RunStats& st;
        Clock::time_point t0;
        double before;
        ~WallClock() {
            st.wall_s = before + std::chrono::duration<double>(Clock::now() - t0).count();
        }
    } wall{stats_, wall0, wall_before_};
    const bool checkpointing = out.checkpoint_interval > 0 || out.checkpoint_wall_s > 0;
    auto last_checkpoint = Clock::now();
    auto stop_requested = [&] {
        return (ctl.stop && ctl.stop->load() != 0) ||
               (ctl.stop_after_steps > 0 && stats_.steps >= ctl.stop_after_steps);
    };
    const int last = static_cast<int>(case_.stages.size()) - 1;
    for (int s = stage_; s <= last; ++s) {
        const StageCase& sc = case_.stages[s];
        if (!continuing) {
            stage_done_ = false, ke_peak_ = 0, rest_since_ = -1, rest_steps_ = 0;
            stage_reports_.push_back({sc.name, stage_start_, stage_start_});
        }
        continuing = false;
        begin_stage(s);
        const double stage_end = stage_start_ + sc.duration;
        const double rest_window = sc.stop_at_rest > 0 ? 0.5 * fundamental_period(s) : 0.0;
        while (!stage_done_ && t_ < stage_end * (1 - 1e-12)) {
            // The adaptive step is clipped so that the stage ends on time.
            step(stage_end);
            if (ctl.after_step) ctl.after_step(*this);
            if (out.monitor_interval <= 0 ||
                t_ >= next_monitor_ + out.monitor_interval * (1 - 1e-9)) {
                next_monitor_ = t_;
                timed([&] { obs.on_monitor_sample(*this); });
            }
            if (out.snapshot_interval > 0 && t_ >= next_snapshot_ * (1 - 1e-12)) {
                next_snapshot_ += out.snapshot_interval;
                timed([&] { obs.on_snapshot(*this); });
            }
            if (sc.stop_at_rest > 0) check_rest(sc.stop_at_rest, rest_window);
            stage_reports_.back().t_end = t_;
            if (stats_.steps % 64 == 0 && rank() == 0) obs.on_progress(*this, t_ / total);
            const bool due_sim =
                out.checkpoint_interval > 0 && t_ >= next_checkpoint_ * (1 - 1e-12);
            const bool due_wall =
                out.checkpoint_wall_s > 0 &&
                std::chrono::duration<double>(Clock::now() - last_checkpoint).count() >=
                    out.checkpoint_wall_s;
            if (stop_requested()) {
                timed([&] { obs.on_checkpoint(*this); });
                return RunEnd::interrupted;
            }
            if (due_sim || due_wall) {
                while (out.checkpoint_interval > 0 && next_checkpoint_ <= t_ * (1 + 1e-12))
                    next_checkpoint_ += out.checkpoint_interval;
                last_checkpoint = Clock::now();
                timed([&] { obs.on_checkpoint(*this); });
            }
        }
        // A run that checkpoints leaves one at its very end (before the last stage closes), so
        // that it can be resumed with a longer last stage.
        if (checkpointing && s == last) timed([&] { obs.on_checkpoint(*this); });
        if (sc.reset_displacement) {
            for (int d = 0; d < kDim; ++d)
                std::copy_n(ps_.data(f_pos_, d), ps_.size(), ps_.data(f_ref_, d));
        }
        stage_reports_.back().t_end = t_;
        stage_reports_.back().stopped_at_rest = stage_done_;
        timed([&] { obs.on_stage_end(*this, s); });
        stage_start_ = stage_done_ ? t_ : stage_end;
    }
    if (rank() == 0) obs.on_progress(*this, 1.0);
    return RunEnd::finished;
}

}  // namespace seisph
