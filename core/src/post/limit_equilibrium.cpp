// The limit equilibrium of the slope (Bishop) and the Newmark family beside SPH: the rigid
// block on the applied base motion, the empirical predictors, and where the sliding mass's
// displacement comes from (shares below a_y, after the strong phase).
#include <algorithm>
#include <cmath>
#include <ostream>
#include <numbers>
#include <string>
#include <vector>

#include "metric.hpp"
#include "seisph/case.hpp"
#include "seisph/intensity.hpp"
#include "seisph/motion.hpp"
#include "seisph/newmark.hpp"

namespace seisph::post {

namespace {

// y(t) linear between samples (t increasing), clamped at the ends.
double at_time(const std::vector<double>& t, const std::vector<double>& y, double tq) {
    if (t.empty()) return NAN;
    if (tq <= t.front()) return y.front();
    if (tq >= t.back()) return y.back();
    const auto j = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), tq) - t.begin());
    const double w = t[j] > t[j - 1] ? (tq - t[j - 1]) / (t[j] - t[j - 1]) : 1.0;
    return (1 - w) * y[j - 1] + w * y[j];
}

// The empirical Newmark-type predictors beside the rigid block (seisph/newmark.hpp), from the
// input's PGA, PGV and Sa(1.5 Ts). Ts = 4 H / Vs with H the largest thickness of the mass
// above the critical circle at k_y (Bray & Travasarou 2007, for a shallow sliding mass).
void empirical_predictors(Json& nm, const Case& c, const SlopeLimitEquilibrium& le,
                          const motion::InputMotion& in, const motion::IntensityMeasures& im) {
    Json& em = nm["empirical"];
    const double g = motion::kStandardGravity, pga_g = in.pga_horizontal() / g;
    auto put = [](const EmpiricalDisplacement& e) {
        Json j = Json::object();
        j["model"] = e.model;
        j["median_m"] = e.median_m;
        j["sigma_ln"] = e.sigma_ln;
        j["p_zero"] = e.p_zero;
        j["percentile_16_m"] = e.percentile(0.16);
        j["percentile_84_m"] = e.percentile(0.84);
        return j;
    };
    em["jibson_2007"] = put(jibson_2007(pga_g, le.k_y));
    em["saygili_rathje_2008"] = put(saygili_rathje_2008(pga_g, im.pgv, le.k_y));
    double H = 0;
    if (le.yield.ok()) {
        const SlipCircle& cc = le.yield.circle;
        for (int k = 0; k <= 200; ++k) {
            const double x = le.yield.x_entry + (le.yield.x_exit - le.yield.x_entry) * k / 200.0;
            const double arc =
                cc.yc - std::sqrt(std::max(0.0, cc.R * cc.R - (x - cc.xc) * (x - cc.xc)));
            H = std::max(H, le.section.surface_y(x) - arc);
        }
    }
    const double vs = slowest_vs(c);
    if (c.post.magnitude > 0 && H > 0 && std::isfinite(vs)) {
        const double ts = 4 * H / vs;
        const double sa = motion::spectral_acceleration(in.ax, in.dt, 1.5 * ts) / g;
        Json j = put(bray_travasarou_2007(le.k_y, ts, sa, c.post.magnitude));
        j["ts_s"] = ts;
        j["sliding_mass_height_m"] = H;
        j["sa_1_5ts_g"] = sa;
        j["magnitude"] = c.post.magnitude;
        em["bray_travasarou_2007"] = j;
    } else {
        em["bray_travasarou_2007"] = Json();
        em["bray_travasarou_2007_note"] = "needs [post] magnitude (the event's moment magnitude)";
    }
}

// Where a shaken slope's displacement comes from: the sliding mass's displacement history
// against the input (its yield exceedances, its Arias build-up) and the decoupled Newmark
// block driven by the mass's own mean acceleration (Makdisi & Seed 1978; Bray & Rathje 1998).
void displacement_origin(PostResult& r, Json& m, const motion::InputMotion& in,
                         const motion::IntensityMeasures& im, const MonitorSeries& mass,
                         const MonitorSeries& base, double a_y, double dir, double lowpass_hz) {
    auto& o = r.origin;
    o.a_y = a_y, o.t0 = in.t0, o.dt = in.dt, o.a_in = in.ax;
    // The mass's motion relative to the base (the whole model moves with the base, and a
    // sliding block's displacement is relative to it).
    MonitorSeries s = mass;
    const std::size_t n = s.t.size();
    if (!base.t.empty())
        for (std::size_t k = 0; k < n; ++k) {
            s.ux[k] -= at_time(base.t, base.ux, s.t[k]),
                s.uy[k] -= at_time(base.t, base.uy, s.t[k]);
            s.vx[k] -= at_time(base.t, base.vx, s.t[k]),
                s.vy[k] -= at_time(base.t, base.vy, s.t[k]);
        }
    Json& j = m["displacement_origin"];
    j["sliding_mass"] =
        "soil inside the critical Bishop circle at k_h = k_y (the mass the Newmark block stands "
        "for), in the initial configuration; its mass-weighted mean motion (monitor "
        "sliding_mass) relative to the base";
    j["a_y_m_s2"] = a_y;
    const double ux = s.ux.back(), uy = s.uy.back(), uf = std::hypot(ux, uy);
    j["final_displacement_m"] = uf;
    // Peak speed from the start of the shaking (not the geostatic settling before it).
    double vpk = 0;
    std::size_t kpk = 0;
    for (std::size_t k = 0; k < n; ++k)
        if (const double v = std::hypot(s.vx[k], s.vy[k]); s.t[k] >= in.t0 && v > vpk)
            vpk = v, kpk = k;
    j["peak_velocity_m_s"] = vpk;
    j["peak_velocity_time_s"] = s.t[kpk];
    // From when on the mass's mean speed stays below 1 % of its peak (null: it never does).
    std::size_t ks = n;
    for (std::size_t k = n; k-- > kpk;) {
        if (std::hypot(s.vx[k], s.vy[k]) > 0.01 * vpk) break;
        ks = k;
    }
    j["below_1pct_of_peak_velocity_from_s"] = ks < n ? Json(s.t[ks]) : Json();
    j["final_velocity_m_s"] = std::hypot(s.vx.back(), s.vy.back());

    // The input's Husid curve (Arias intensity build-up), normalised, and its 5-95 % times.
    o.husid = motion::husid(in.ax, in.dt);
    const double ia = im.arias, t5 = im.t5, t95 = im.t95;
    if (ia > 0)
        for (double& h : o.husid) h /= ia;
    j["input_arias_intensity_m_s"] = ia;
    j["input_arias_t5_s"] = in.t0 + t5;
    j["input_arias_t95_s"] = in.t0 + t95;
    // Last time the base acceleration reached the yield acceleration.
    double t_last = NAN;
    for (std::size_t k = in.ax.size(); k-- > 0;)
        if (std::abs(in.ax[k]) >= a_y) {
            t_last = in.t0 + static_cast<double>(k) * in.dt;
            break;
        }
    j["input_last_exceedance_of_a_y_s"] = num(t_last);

    // The decoupled block: k_ave g from the mass's mean velocity, low-passed and differenced as
    // the monitors' accelerations are (at lowpass_hz: a stiff mass rings at frequencies the
    // block does not feel), on the input's grid, downslope positive.
    o.k_ave.assign(in.ax.size(), 0.0);
    const motion::Series acc = motion::acceleration_from_velocity(mass.t, mass.vx, lowpass_hz);
    for (std::size_t k = 0; k < in.ax.size() && acc.size() > 1; ++k) {
        // acc.x[i] is the mean over [t0 + i dt, t0 + (i + 1) dt]: read it at interval centres.
        const double tau = in.t0 + static_cast<double>(k) * in.dt - mass.t.front() - 0.5 * acc.dt;
        if (tau < 0 || tau > acc.dt * static_cast<double>(acc.size() - 1)) continue;
        o.k_ave[k] = dir * motion::interpolate(acc.x, acc.dt, tau);
    }
    double kmax = 0;
    for (double a : o.k_ave) kmax = std::max(kmax, std::abs(a));
    j["peak_mean_acceleration_m_s2"] = kmax;
    j["peak_mean_acceleration_over_pga"] =
        in.pga_horizontal() > 0 ? Json(kmax / in.pga_horizontal()) : Json();
    if (kmax > a_y && o.k_ave.size() > 1) {
        const NewmarkResult nr = newmark_sliding_block(o.k_ave, in.dt, a_y);
        o.decoupled = nr.d_rel;
        j["decoupled_newmark_displacement_m"] = nr.d_permanent;
    } else {
        o.decoupled.assign(in.ax.size(), 0.0);
        j["decoupled_newmark_displacement_m"] = 0.0;
    }

    if (!(uf > 0)) return;
    // Displacement along its final direction; shares of the final value accrued after the
    // last yield exceedance, while |a_base| < a_y (at each interval's midpoint), and after the
    // input's 95 % Arias time.
    o.t = s.t;
    o.d_sph.resize(n);
    for (std::size_t k = 0; k < n; ++k) o.d_sph[k] = (s.ux[k] * ux + s.uy[k] * uy) / uf;
    const double D = o.d_sph.back();
    double below = 0;
    const double t_in_end = in.t0 + static_cast<double>(in.ax.size() - 1) * in.dt;
    for (std::size_t k = 1; k < n; ++k) {
        const double tm = 0.5 * (s.t[k - 1] + s.t[k]);
        const double a = tm < in.t0 || tm > t_in_end
                             ? 0.0
                             : std::abs(motion::interpolate(in.ax, in.dt, tm - in.t0));
        if (a < a_y) below += o.d_sph[k] - o.d_sph[k - 1];
    }
    j["share_while_base_below_a_y"] = below / D;
    j["share_after_last_exceedance"] =
        std::isfinite(t_last) ? (D - at_time(s.t, o.d_sph, t_last)) / D : 1.0;
    j["share_after_input_arias_t95"] = (D - at_time(s.t, o.d_sph, in.t0 + t95)) / D;
}

}  // namespace

namespace {
void compute(const Inputs& x, [[maybe_unused]] Shared& sh, PostResult& r) {
    [[maybe_unused]] const auto& [c, p, monitors, base, le, sliding, input, shaken] = x;
    Json& m = r.metrics;
    const motion::InputMotion* in = sh.in;
    const double pga_in = sh.pga_in;
    const motion::IntensityMeasures& im_in = sh.im_in;
    const std::size_t n_moved = sh.n_moved;
    const double umax_moved = sh.umax_moved, usum_moved = sh.usum_moved;
    // ---- limit equilibrium and the Newmark sliding block
    if (le.applicable) {
        Json& l = m["limit_equilibrium"];
        l["applicable"] = true;
        l["body"] = le.body;
        l["height_m"] = le.height;
        l["angle_deg"] = le.angle_deg;
        l["cohesion_Pa"] = le.section.c;
        l["friction_angle_deg"] = le.section.phi * 180.0 / std::numbers::pi;
        l["unit_weight_N_m3"] = le.section.gamma;
        l["fs_static"] = le.critical.fs;
        l["k_h"] = le.k_h;
        l["fs_pseudo_static"] = le.pseudo && le.pseudo->ok() ? Json(le.pseudo->fs) : Json();
        l["k_y"] = le.k_y;
        l["circle"]["xc"] = le.critical.circle.xc;
        l["circle"]["yc"] = le.critical.circle.yc;
        l["circle"]["R"] = le.critical.circle.R;
        l["circle"]["x_entry"] = le.critical.x_entry;
        l["circle"]["x_exit"] = le.critical.x_exit;
        l["culmann_critical_height_m"] = num(le.culmann_height);

        Json& nm = m["newmark"];
        const double g = std::abs(c.gravity[kDim - 1]);
        const double a_y = le.k_y * g;
        // Horizontal base acceleration; the inertial force -m a pushes the block towards the
        // toe when a points away from it.
        const double dir = le.section.rises_to_the_right() ? 1.0 : -1.0;
        nm["k_y"] = le.k_y;
        nm["a_y_m_s2"] = a_y;
        nm["pga_input_g"] = pga_in / motion::kStandardGravity;
        Json d;  // null: n/a
        std::string note;
        if (!(le.critical.fs > 1)) {
            note = "n/a: FS_static <= 1, the slope fails under gravity alone";
        } else if (!shaken || !in) {
            d = 0.0, note = "no ground motion";
        } else if (a_y >= pga_in) {
            d = 0.0, note = "k_y >= PGA/g: the block never slides";
        } else if (in->ax.size() < 2) {
            note = "n/a: base record too short";
        } else {
            std::vector<double> a(in->ax.size());
            for (std::size_t k = 0; k < a.size(); ++k) a[k] = dir * in->ax[k];
            const NewmarkResult nr = newmark_sliding_block(a, in->dt, a_y);
            d = nr.d_permanent;
            nm["episodes"] = nr.episodes;
            note = "one-way (downslope) sliding on the applied horizontal base acceleration";
            r.origin.rigid = nr.d_rel;
        }
        if (shaken && in && le.k_y > 0 && pga_in > 0 && in->ax.size() > 2)
            empirical_predictors(nm, c, le, *in, im_in);
        if (shaken && in && sliding.t.size() > 2 && a_y > 0)
            displacement_origin(r, m, *in, im_in, sliding, base, a_y, dir, monitor_lowpass_hz(c));
        nm["note"] = note;
        r.newmark_note = note;
        nm["sph_sliding_mass_max_displacement_m"] = n_moved ? Json(umax_moved) : Json(0.0);
        nm["sph_sliding_mass_mean_displacement_m"] =
            n_moved ? Json(usum_moved / static_cast<double>(n_moved)) : Json();
        m["newmark_displacement_m"] = d;
        m["sliding_mass_max_displacement_m"] = umax_moved;
    } else {
        m["limit_equilibrium"]["applicable"] = false;
        m["limit_equilibrium"]["reason"] = le.reason;
    }
}

void section(std::ostream& os, [[maybe_unused]] const Case& c, const PostResult& r) {
    [[maybe_unused]] const Json& m = r.metrics;
    const SlopeLimitEquilibrium& le = r.le;
    const Json& s = *m.find("slip_surface");
    os << "\n## Limit equilibrium (Bishop simplified, critical circle by grid search)\n\n";
    if (!le.applicable) {
        os << "Not applicable: " << le.reason << ".\n";
        return;
    }
    os << "Body `" << le.body << "`: H = " << fmt(le.height) << " m at " << fmt(le.angle_deg)
       << " deg, c = " << fmt(le.section.c)
       << " Pa, phi = " << fmt(le.section.phi * 180 / std::numbers::pi)
       << " deg, gamma = " << fmt(le.section.gamma) << " N/m^3.\n\n| result | value |\n|---|---|\n";
    os << "| FS static | " << fmt(le.critical.fs) << " |\n";
    os << "| FS pseudo-static (k_h = " << fmt(le.k_h) << ") | "
       << (le.pseudo && le.pseudo->ok() ? fmt(le.pseudo->fs) : std::string("n/a")) << " |\n";
    os << "| k_y (FS = 1) | " << fmt(le.k_y) << " |\n";
    os << "| critical circle centre (m) | (" << fmt(le.critical.circle.xc) << ", "
       << fmt(le.critical.circle.yc) << ") |\n| radius (m) | " << fmt(le.critical.circle.R)
       << " |\n| enters / exits at x (m) | " << fmt(le.critical.x_entry) << " / "
       << fmt(le.critical.x_exit) << " |\n";
    os << "| Culmann critical height (m) | " << fmt(le.culmann_height) << " |\n";
    os << "\n## SPH against limit equilibrium\n\n";
    const double umax = metric(m, "max_displacement_m");
    // A shaken run's displacement is the motion's doing as much as gravity's: say so, so that
    // "stands" and a large displacement do not read as a contradiction.
    const bool shaken = m.find("pga_input_m_s2") != nullptr;
    os << "Bishop says the slope " << (le.critical.fs > 1 ? "stands" : "fails")
       << " under gravity alone (FS " << fmt(le.critical.fs) << "); SPH's largest displacement"
       << (shaken ? ", with the ground motion," : "") << " is " << fmt(umax) << " m ("
       << fmt(100 * umax / le.height, "%.3g")
       << " % of H). The SPH slip surface by displacement lies on average "
       << fmt(metric(s, "bishop_mean_vertical_distance_m"))
       << " m from the critical circle; IoU of the two "
       << "slip masses " << fmt(metric(s, "bishop_iou")) << ".\n";
    os << "\n## Newmark sliding block against SPH\n\n";
    const Json& nm = *m.find("newmark");
    const Json* nd = m.find("newmark_displacement_m");
    os << "| quantity | value |\n|---|---|\n";
    os << "| Newmark displacement (m) | " << fmt(nd ? nd->number() : NAN) << " |\n";
    os << "| SPH sliding mass (|u| > " << fmt(c.post.slip_threshold)
       << " m): max / mean displacement (m) | "
       << fmt(metric(nm, "sph_sliding_mass_max_displacement_m")) << " / "
       << fmt(metric(nm, "sph_sliding_mass_mean_displacement_m")) << " |\n";
    os << "| k_y, PGA/g of the input | " << fmt(le.k_y) << ", " << fmt(metric(nm, "pga_input_g"))
       << " |\n";
    std::string note = r.newmark_note;
    if (!note.empty())
        note[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(note[0])));
    os << "\n"
       << note
       << ". The Newmark block is rigid and slides on one surface with k_y from the "
          "critical circle, driven by the base motion without the slope's amplification; SPH's "
          "mass deforms and is shaken by the amplified motion, so the two agree at best in order "
          "of magnitude.";
    const double sph_max = metric(nm, "sph_sliding_mass_max_displacement_m");
    if (const double nmd = nd ? nd->number() : NAN; nmd > 0 && sph_max > 0)
        os << " Here SPH's largest displacement is " << fmt(sph_max / nmd, "%.3g")
           << " times Newmark's.";
    os << "\n";
    if (const Json* em = nm.find("empirical")) {
        os << "\n| the Newmark family | displacement (m): median [16 %, 84 %] |\n|---|---|\n";
        os << "| SPH, the sliding mass's mean (relative to the base) | ";
        const Json* o = m.find("displacement_origin");
        os << fmt(o ? metric(*o, "final_displacement_m") : NAN) << " |\n";
        os << "| rigid block on the input | " << fmt(nd ? nd->number() : NAN) << " |\n";
        os << "| decoupled block on the mass's mean acceleration | "
           << fmt(o ? metric(*o, "decoupled_newmark_displacement_m") : NAN) << " |\n";
        for (const char* key : {"jibson_2007", "saygili_rathje_2008", "bray_travasarou_2007"}) {
            const Json* e = em->find(key);
            if (!e || !e->find("model")) {
                os << "| " << key << " | n/a ("
                   << "needs [post] magnitude) |\n";
                continue;
            }
            os << "| " << *e->find("model")->string() << " | " << fmt(metric(*e, "median_m"))
               << " [" << fmt(metric(*e, "percentile_16_m")) << ", "
               << fmt(metric(*e, "percentile_84_m")) << "]";
            if (metric(*e, "p_zero") > 0) os << ", P(D = 0) " << fmt(metric(*e, "p_zero"));
            os << " |\n";
        }
        os << "\nThe predictors are regressions of rigid and decoupled sliding blocks on recorded "
              "motions (their spread is the 16-84 % range); they, the rigid block and the "
              "decoupled block should agree with SPH where the slope slides as a block on one "
              "surface with little deformation (small displacements, a few centimetres); they "
              "should not where the mass deforms, flows or loses its strength, which is where "
              "SPH is needed.\n";
    }
    if (const Json* o = m.find("displacement_origin")) {
        const double D = metric(*o, "final_displacement_m");
        os << "\n## Where the displacement comes from\n\n"
           << "The sliding mass here is the soil inside the critical circle at k_y (the mass the "
              "Newmark block stands for); its mean motion is the monitor `sliding_mass`, and "
              "sliding_mass.png draws it beside the input.\n\n";
        os << "| quantity | value |\n|---|---|\n";
        os << "| mean displacement of the mass, SPH (m) | " << fmt(D) << " |\n";
        os << "| peak mean acceleration of the mass / input PGA | "
           << fmt(metric(*o, "peak_mean_acceleration_over_pga")) << " |\n";
        os << "| yield acceleration a_y (m/s^2); last time the base reached it (s) | "
           << fmt(metric(*o, "a_y_m_s2")) << "; "
           << fmt(metric(*o, "input_last_exceedance_of_a_y_s")) << " |\n";
        os << "| input Arias intensity (m/s); 5-95 % times (s) | "
           << fmt(metric(*o, "input_arias_intensity_m_s")) << "; "
           << fmt(metric(*o, "input_arias_t5_s")) << " - " << fmt(metric(*o, "input_arias_t95_s"))
           << " |\n";
        os << "| share of the displacement after the last exceedance of a_y | "
           << fmt(metric(*o, "share_after_last_exceedance")) << " |\n";
        os << "| share accrued while the base acceleration was below a_y | "
           << fmt(metric(*o, "share_while_base_below_a_y")) << " |\n";
        os << "| share after the input's 95 % Arias time | "
           << fmt(metric(*o, "share_after_input_arias_t95")) << " |\n";
        os << "| peak mean velocity (m/s) at t (s); below 1 % of it from t (s) | "
           << fmt(metric(*o, "peak_velocity_m_s")) << " at "
           << fmt(metric(*o, "peak_velocity_time_s")) << "; "
           << fmt(metric(*o, "below_1pct_of_peak_velocity_from_s")) << " |\n";
        const double late = metric(*o, "share_after_last_exceedance");
        os << "\nA rigid block moves only while the base exceeds a_y. ";
        if (std::isfinite(late) && late > 0.2)
            os << fmt(100 * late, "%.3g")
               << " % of this mass's displacement came after the base last reached a_y: it is "
                  "driven by the slope's own response (amplification in a softened, yielded mass, "
                  "or a mass that has lost its strength and flows), or it is numerical drift; "
                  "the decoupled block, driven by the mass's own mean acceleration, shows how much "
                  "of it a sliding-block reading of that response explains.\n";
        else
            os << "Most of this mass's displacement accrued before the base last reached a_y, in "
                  "the strong phase, as a sliding block's does (though it moves between the "
                  "instants of exceedance too: a deforming mass is not a rigid block).\n";
    }
}
}  // namespace

const Metric limit_equilibrium = {"limit_equilibrium",
    "limit_equilibrium, newmark, newmark_displacement_m, sliding_mass_max_displacement_m",
    "the input motion (input_motion), the sliding mass monitor, the moved soil (slip_surface)", compute, nullptr, section};

}  // namespace seisph::post
