// What `seisph check` prints of a set-up engine: the step plan, the planned step count and the
// keys that set the step.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "seisph/engine.hpp"

namespace seisph {

double Engine::planned_steps() const {
    double steps = 0;
    for (std::size_t s = 0; s < case_.stages.size(); ++s) {
        double dt = case_.fixed_dt ? *case_.fixed_dt : case_.cfl * h_ / c_max_;
        if (!case_.fixed_dt) {
            const RayleighDamping r = rayleigh(static_cast<int>(s));
            if (r.beta > 0) dt *= r.dt_factor;
        }
        steps += case_.stages[s].duration / dt;
    }
    return steps;
}

std::string Engine::step_keys() const {
    std::ostringstream os;
    os.precision(4);
    if (case_.fixed_dt) {
        os << "time.dt = " << *case_.fixed_dt << " s";
        return os.str();
    }
    // The material with the fastest P wave sets c_p.
    std::size_t best = 0;
    double cp = -1;
    for (std::size_t m = 0; m < case_.materials.size(); ++m)
        for (const auto& mm : models_[m]) {
            const ElasticModuli el = mm.impl->elastic();
            const double c =
                std::sqrt((el.bulk + 4.0 * el.shear / 3.0) / case_.materials[m].density);
            if (c > cp) cp = c, best = m;
        }
    os << "the adaptive step time.cfl * h / c_p = " << case_.cfl << " * " << h_ << " m / " << c_max_
       << " m/s";
    if (cp > 0)
        os << ", c_p from materials." << case_.materials[best].name
           << " (its elastic moduli, e.g. young_modulus, and density = "
           << case_.materials[best].density << " kg/m^3)";
    return os.str();
}

// One line of the plan for phase p of stage s (the list itself is Engine::step_phases).
std::string Engine::describe_phase(StepPhase p, int s) const {
    const StageCase& st = case_.stages[static_cast<std::size_t>(s)];
    std::ostringstream os;
    os.precision(4);
    auto boundaries_with = [&](unsigned phase) {
        std::string names;
        for (const auto& b : boundaries_)
            if (b.phases & phase) names += " " + b.name + " (" + b.type + ")";
        return names;
    };
    switch (p) {
        case StepPhase::neighbour_search:
            os << "neighbour search (cell lists, rebuilt when a particle moved > skin/2)";
            break;
        case StepPhase::time_step:
            if (case_.fixed_dt)
                os << "time step: fixed dt = " << *case_.fixed_dt << " s";
            else
                os << "time step: cfl h / (c_p + |v|max)"
                   << (rayleigh(s).beta > 0 ? " x the Rayleigh factor" : "")
                   << ", and force_cfl sqrt(h / |a|max); clipped to the stage's end";
            break;
        case StepPhase::viscous_stress:
            os << (st.rayleigh.stiffness_elastic
                       ? "Rayleigh viscous stress added to sigma_n: beta_K C : D_e, D_e the "
                         "elastic part of the last strain rate (the model's co-rotational stress "
                         "rate, capped at |beta_K C : D|; not stored)"
                       : "Rayleigh viscous stress added to sigma_n: beta_K (lambda tr(D) I + 2 mu "
                         "D) of the last strain rate (not stored)");
            break;
        case StepPhase::boundaries_pre:
            os << "boundaries, virtual state:" << boundaries_with(kPhasePreInteraction);
            break;
        case StepPhase::artificial_stress:
            os << "artificial stress R_i from the principal stresses (Gray et al. 2001)";
            break;
        case StepPhase::gradient_correction:
            os << "kernel-gradient correction matrices C^-1 (momentum_correction)"
               << (second_order_
                       ? ", second-order moments T and the adjoint stress S = sigma - R / V"
                       : "");
            break;
        case StepPhase::forces:
            os << "forces: momentum (eq. 5) from sigma_n"
               << (f_kc_ >= 0 ? " with corrected kernel gradients" : "")
               << ", artificial viscosity alpha = " << case_.av_alpha
               << ", beta = " << case_.av_beta << (art_stress_ ? ", artificial stress" : "")
               << (pair_modifier_boundaries_.empty() ? "" : ", eq. 11 virtual velocity")
               << ", gravity (" << case_.gravity[0] << ", " << case_.gravity[kDim - 1] << ") m/s^2";
            break;
        case StepPhase::restore_stress:
            os << "the stored stress back (the viscous part only acted on the forces)";
            break;
        case StepPhase::kick:
            os << "kick: v += dt a";
            if (st.damping_critical)
                os << ", damping \"critical\" (2 omega_1 of the deepest column's shear mode)";
            else if (st.damping > 0)
                os << ", damping " << st.damping << " 1/s";
            else if (!st.rayleigh.on)
                os << ", no damping";
            if (st.rayleigh.on)
                os << (st.damping > 0 ? " and" : ",")
                   << " Rayleigh mass part -alpha_M (v - v_base) (semi-implicit)";
            break;
        case StepPhase::boundaries_after_kick:
            os << "boundaries, virtual velocity from the kicked soil:"
               << boundaries_with(kPhaseAfterKick);
            break;
        case StepPhase::rates:
            os << "rates: velocity gradient and continuity (eq. 4) from v_{n+1}"
               << (case_.gradient_correction ? ", corrected gradient L = L~ C^-1" : "")
               << (f_xsph_ >= 0 ? ", XSPH velocity" : "")
               << (second_order_
                       ? ", second-order correction L - T : grad L / 2 (second_order_correction)"
                       : "");
            break;
        case StepPhase::stress:
            os << "stress: Jaumann rotation, then";
            for (std::size_t m = 0; m < case_.materials.size(); ++m) {
                std::string want = case_.materials[m].model;
                if (auto it = st.models.find(case_.materials[m].name); it != st.models.end())
                    want = it->second;
                os << ' ' << case_.materials[m].name << " -> " << want;
            }
            break;
        case StepPhase::regularisation:
            os << "stress regularisation ("
               << (case_.stabilisation.regularisation == Regularisation::shepard ? "Shepard" : "MLS")
               << ") every " << case_.stabilisation.regularisation_every << " steps";
            break;
        case StepPhase::check_state:
            os << "check: a non-finite stress stops the run";
            break;
        case StepPhase::drift:
            os << "drift: x += dt v_{n+1}, rho += dt drho (symplectic Euler)";
            break;
        case StepPhase::boundaries_post:
            os << "boundaries, motion:" << boundaries_with(kPhasePostIntegration);
            break;
    }
    return os.str();
}

std::string Engine::plan() const {
    std::ostringstream os;
    os.precision(4);
    os << "particles: " << ps_.size() << " (soil " << count(Kind::soil) << ", wall "
       << count(Kind::wall) << ", fixity " << count(Kind::fixity) << ", free_field "
       << count(Kind::free_field) << ")\n";
    os << "kernel: " << kernel_name(case_.kernel) << ", h = " << h_ << " m (" << case_.h_factor
       << " dx), support " << 2 * h_ << " m, Verlet skin " << case_.skin_factor * h_ << " m\n";
    os << "P-wave speed (max over models): " << c_max_ << " m/s; ";
    if (case_.fixed_dt)
        os << "fixed dt = " << *case_.fixed_dt << " s\n";
    else
        os << "adaptive dt = " << case_.cfl << " h/(c_p + |v|max) = " << case_.cfl * h_ / c_max_
           << " s at rest\n";
    {
        const double np = static_cast<double>(std::max<std::size_t>(1, ps_.size()));
        // The pair cache (F per listed pair, float) is allocated at the first step: count it as it
        // will be.
        const std::size_t lists = search_->list().bytes(),
                          pairs = search_->list().index.size() * sizeof(float);
        // So are the second-order correction's buffers (6 + 8 + 4 + 4 doubles per particle).
        const std::size_t so =
            second_order_ && so_T_.empty() ? 22 * sizeof(double) * ps_.size() : 0;
        const std::size_t other =
            bytes() + so - ps_.bytes() - lists - pair_f_.capacity() * sizeof(float);
        os << "memory: " << std::lround((ps_.bytes() + lists + pairs + other) / np)
           << " bytes per particle (fields " << std::lround(ps_.bytes() / np)
           << ", neighbour lists " << std::lround(lists / np) << ", pair cache "
           << std::lround(pairs / np) << ", cells and other " << std::lround(other / np) << "; "
           << std::setprecision(3) << search_->list().index.size() / np
           << " neighbours per particle)\n";
        os << "fields:";
        for (FieldId f = 0; f < ps_.field_count(); ++f)
            os << ' ' << ps_.name(f)
               << (ps_.components(f) > 1
                       ? std::string("[").append(std::to_string(ps_.components(f))).append("]")
                       : std::string());
        os << "\n";
    }
    for (const auto& b : boundary_plans_) os << "boundary " << b << "\n";
    double t0 = 0;
    for (std::size_t s = 0; s < case_.stages.size(); ++s) {
        const auto& st = case_.stages[s];
        os << "stage " << s + 1 << " '" << st.name << "': t = " << t0 << " .. " << t0 + st.duration
           << " s\n";
        t0 += st.duration;
        // The phases step() runs in this stage, from the same list (Engine::step_phases).
        int k = 1;
        for (const StepPhase p : step_phases(static_cast<int>(s)))
            os << "  " << k++ << ". " << describe_phase(p, static_cast<int>(s)) << "\n";
        os << "  ground motion: "
           << (st.ground_motions.empty() ? std::string("none (base-motion phase skipped)")
                                         : st.motion_label())
           << "\n";
        if (st.rayleigh.on) {
            const RayleighDamping rd = rayleigh(static_cast<int>(s));
            const double f1 = 1.0 / fundamental_period(static_cast<int>(s));
            os << std::setprecision(4) << "  Rayleigh damping: xi = " << rd.ratio
               << " at f_a = " << rd.f_a << " Hz and f_b = " << rd.f_b << " Hz";
            if (st.rayleigh.auto_frequencies)
                os << " (auto: f1 = Vs/(4H) and " << st.rayleigh.multiple << " f1)";
            os << ": alpha_M = " << rd.alpha << " 1/s, beta_K = " << rd.beta << " s; xi(f1 = " << f1
               << " Hz) = " << rd.ratio_at(f1) << "; stable step x " << rd.dt_factor
               << " (sqrt(1 + xi_max^2) - xi_max, xi_max = beta_K c_p / dx = " << rd.xi_max
               << ")\n";
            bool ff = false;
            for (const auto& b : boundaries_) ff = ff || b.type == "free_field";
            if (ff) os << "  free-field columns damped the same way\n";
        }
        if (st.stop_at_rest > 0)
            os << "  early stop (stop_at_rest): the stage ends once the soil's kinetic energy has "
                  "stayed below "
               << st.stop_at_rest
               << " x its stage peak for T1/2 = " << 0.5 * fundamental_period(static_cast<int>(s))
               << " s (T1 = 4 H / Vs of the deepest column) and at least 20 steps\n";
        os << "  output gathered only when due\n";
    }
    os << "stabilisation: artificial stress " << (art_stress_ ? "on" : "off");
    if (art_stress_) {
        os << " (epsilon " << case_.stabilisation.as_epsilon << ", n " << as_n_;
        if (case_.stabilisation.as_form == ArtificialStressForm::consistent) os << ", consistent: f^n - " << as_kappa_;
        os << ")";
    }
    os << "; stress regularisation "
       << (regularise_
               ? std::string(case_.stabilisation.regularisation == Regularisation::shepard
                                 ? "Shepard"
                                 : "MLS") +
                     " every " + std::to_string(case_.stabilisation.regularisation_every) + " steps"
               : std::string("off"));
    os << "; XSPH ";
    if (f_xsph_ >= 0)
        os << "epsilon " << case_.stabilisation.xsph;
    else
        os << "off";
    os << "; eq. 11 boundary velocity ";
    if (pair_modifier_boundaries_.empty()) {
        os << "off (no boundary declares it)";
    } else {
        os << "on (declared by";
        for (const auto& b : pair_modifier_boundaries_) os << ' ' << b;
        os << ")";
    }
    os << "\n";
    if (case_.initial.stress == "k0")
        os << "initial stress: K0 (direct geostatic initialisation)\n";
    if (case_.output.checkpoint_interval > 0 || case_.output.checkpoint_wall_s > 0) {
        os << "checkpoints: RUN_DIR/checkpoint.bin";
        if (case_.output.checkpoint_interval > 0)
            os << " every " << case_.output.checkpoint_interval << " s simulated";
        if (case_.output.checkpoint_wall_s > 0)
            os << " every " << case_.output.checkpoint_wall_s << " s of wall time";
        os << ", and at the end (seisph run --resume RUN_DIR)\n";
    } else {
        os << "checkpoints: on SIGINT/SIGTERM only (set [output] checkpoint_interval for periodic "
              "ones)\n";
    }
    if (case_.verification.kind != "none")
        os << "verification: " << case_.verification.kind << "\n";
    return os.str();
}

}  // namespace seisph
