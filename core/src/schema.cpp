// The core's case-file schema: one declaration per key (see seisph/schema.hpp). The docs are
// the ones the parser's error messages quote ("... -- <doc>"), so a change here shows there.
#include "seisph/schema.hpp"

#include <limits>
#include <sstream>
#include <stdexcept>

#include "seisph/json.hpp"
#include "seisph/types.hpp"

namespace seisph::schema {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

ParamSpec positive(std::string name, std::string unit, std::optional<double> def, std::string doc) {
    auto s = real_param(std::move(name), std::move(unit), def, std::move(doc));
    s.range(0, kInf, true);
    return s;
}

Key k(ParamSpec s, std::string default_text = {}, std::string when = {}) {
    return Key{std::move(s), std::move(default_text), std::move(when)};
}
Key when(std::string condition, ParamSpec s, std::string default_text = {}) {
    return Key{std::move(s), std::move(default_text), std::move(condition)};
}

std::vector<Section> build() {
    std::vector<double> gravity(kDim, 0.0);
    gravity[kDim - 1] = -9.81;
    std::vector<Section> s;

    s.push_back(
        {"case",
         "the case's identity",
         {k(int_param("dimension", 2, "spatial dimension: 2 (plane strain) or 3").range(2, 3)),
          k(string_param("name", "case", {}, "case name"),
            "the case file's name without .toml (the output folder runs/<name>)"),
          k(string_param("description", "", {}, "free text"))},
         ""});

    s.push_back(
        {"discretisation",
         "the particle lattice, the kernel and the gradient corrections",
         {k(positive("spacing", "m", std::nullopt, "initial particle spacing dx")),
          k(real_param("h_factor", "-", 1.2, "smoothing length h = h_factor * spacing")
                .range(1.0, 2.0)),
          k(string_param("kernel", "cubic_spline", {"cubic_spline", "wendland_c2"},
                         "smoothing kernel")),
          k(real_param("skin", "-", 0.1, "Verlet skin of the neighbour lists, as a fraction of h")
                .range(0.0, 1.0)),
          k(bool_param("gradient_correction", true,
                       "velocity gradient with the corrected kernel gradient (exact for "
                       "linear fields at free surfaces); "
                       "false = the paper's plain SPH sum")),
          k(bool_param("momentum_correction", false,
                       "stress term of the momentum equation with the corrected kernel gradient, "
                       "sum_j m_j (sigma_i C_i^-1 / rho_i^2 + sigma_j C_j^-1 / rho_j^2) grad W_ij "
                       "(conserves linear momentum): "
                       "free-surface rows then feel the stress gradient the velocity gradient "
                       "measures "
                       "(bending)")),
          k(bool_param("second_order_correction", false,
                       "subtract the corrected gradient's second-order bias, L - T : grad L / 2 "
                       "with T = sum_j "
                       "V_j (x_j - x_i)^2 "
                       "C_i^-T grad W_ij (zero in a regular bulk; at a free surface the "
                       "first-order gradient is "
                       "that of a point "
                       "about 0.3 dx inside), with its adjoint in the momentum term; costs two "
                       "more pair passes")),
          k(real_param("jitter", "-", 0.0, "random initial position offsets, fraction of spacing")
                .range(0, 0.2)),
          k(int_param("jitter_seed", 1, "seed of the jitter").range(0, 1e15))},
         ""});

    s.push_back({"physics",
                 "body force",
                 {k(reals_param("gravity", "m/s^2", gravity, kDim, "gravitational acceleration"))},
                 ""});
    s.push_back({"physics.artificial_viscosity",
                 "Monaghan's artificial viscosity",
                 {k(real_param("alpha", "-", 0.1, "Monaghan artificial viscosity, linear term")
                        .range(0, 10)),
                  k(real_param("beta", "-", 0.0, "Monaghan artificial viscosity, quadratic term")
                        .range(0, 10))},
                 ""});

    s.push_back(
        {"time",
         "the time step",
         {k(real_param("cfl", "-", 0.2, "dt <= cfl * h / (c_p + |v|max)").range(0, 1, true)),
          k(real_param("force_cfl", "-", 0.25, "dt <= force_cfl * sqrt(h / |a|max)")
                .range(0, 1, true)),
          k(positive("dt", "s", std::nullopt, "fixed time step (checked against the stable limit)"),
            "none: the adaptive step from cfl and force_cfl")},
         ""});

    s.push_back({"materials.NAME",
                 "a material (at least one)",
                 {k(string_param("model", std::nullopt, {}, "constitutive model (a plugin name)")),
                  k(positive("density", "kg/m^3", std::nullopt, "mass density"))},
                 "and the parameters of its model (`seisph plugins --describe MODEL`); parameters "
                 "of another constitutive model are kept with a warning, so a case can swap "
                 "models by changing only `model`"});

    s.push_back(
        {"stages[i]",
         "the stages, run in order (at least one: [[stages]])",
         {k(string_param("name", "stage", {}, "stage name"), "stage1, stage2, ..."),
          k(positive("duration", "s", std::nullopt, "simulated time of the stage")),
          when("a number",
               real_param("damping", "1/s", 0.0,
                          "mass-proportional damping: a -= damping * v (quasi-static stages)")
                   .range(0, kInf)),
          when("a word",
               string_param("damping", std::nullopt, {"critical"},
                            "2 omega_1 of the deepest column (quasi-static stages)"),
               "0 (the number)"),
          k(bool_param("reset_displacement", false,
                       "measure displacement from the end of this stage")),
          when("a name",
               string_param("ground_motion", "", {},
                            "name of a [ground_motions.NAME] table shaking the base in this "
                            "stage, or a list of names whose sum does")),
          when("a list",
               strings_param("ground_motion", std::nullopt, {},
                             "names of [ground_motions.NAME] tables shaking the base together"),
               "\"\" (the name: no shaking)"),
          k(real_param("stop_at_rest", "-", 0.0,
                       "end the stage once the soil's kinetic energy stays below this fraction "
                       "of its stage peak for half a fundamental period (0 = off)")
                .range(0, 1, false, true))},
         ""});
    s.push_back(
        {"stages[i].rayleigh",
         "Rayleigh damping C = alpha_M M + beta_K K, as a ratio at two frequencies (absent = off)",
         {k(real_param("ratio", "-", std::nullopt, "damping ratio xi at the two frequencies")
                .range(0, 1, true, true)),
          when("a word", string_param("frequencies", "auto", {"auto"},
                                      "\"auto\": f1 of the model and multiple * f1 (or give "
                                      "[f_a, f_b] in Hz)")),
          when("a list",
               reals_param("frequencies", "Hz", std::nullopt, 2,
                           "the two frequencies [f_a, f_b] at which the damping ratio is `ratio`"),
               "\"auto\" (the word)"),
          when("frequencies = \"auto\"",
               real_param("multiple", "-", 3.0,
                          "frequencies = \"auto\": f_a = f1 of the model (seisph check's "
                          "T1), f_b = multiple * f1")
                   .range(1, 100, false, false)),
          k(string_param("stiffness", "elastic", {"elastic", "total"},
                         "the strain rate the stiffness part beta_K K acts on: \"elastic\" (the "
                         "elastic part, C^-1 of the co-rotational stress rate, so plastic flow is "
                         "not resisted) or \"total\" (the whole strain rate D, as a linear "
                         "model's)"))},
         ""});
    s.push_back({"stages[i].models",
                 "the constitutive model of a material in this stage (absent: its own `model`)",
                 {},
                 "MATERIAL = \"MODEL\", one per material to switch"});

    s.push_back(
        {"bodies.NAME",
         "a body of soil (at least one)",
         {k(string_param("material", std::nullopt, {}, "material name")),
          k(string_param("shape", "rectangle", {"rectangle", "polygon", "slope"}, "geometry")),
          when("shape = \"rectangle\"",
               reals_param("min", "m", std::nullopt, kDim, "lower corner")),
          when("shape = \"rectangle\"",
               reals_param("max", "m", std::nullopt, kDim, "upper corner")),
          when("shape = \"polygon\"",
               reals_param("vertices", "m", std::nullopt, -1,
                           "the polygon's corners [[x, y], ...] in order (at least three)")),
          when("shape = \"slope\"",
               positive("height", "m", std::nullopt, "height of the slope face")),
          when("shape = \"slope\"",
               real_param("angle", "deg", std::nullopt, "inclination of the face")
                   .range(0, 90, true, true)),
          when("shape = \"slope\"",
               positive("crest_length", "m", 0.0, "level ground behind the crest"), "2 * height"),
          when(
              "shape = \"slope\"",
              real_param("toe_length", "m", 0.0, "level ground in front of the toe").range(0, kInf),
              "height"),
          when("shape = \"slope\"",
               real_param("base_thickness", "m", 0.0, "soil layer under the whole model")
                   .range(0, kInf)),
          when("shape = \"slope\"", real_param("x0", "m", 0.0, "x of the model's left edge")),
          k(reals_param("velocity", "m/s", std::vector<double>(kDim, 0.0), kDim,
                        "initial velocity"))},
         ""});

    s.push_back({"boundaries.NAME",
                 "a boundary treatment",
                 {k(string_param("type", std::nullopt, {}, "boundary plugin name"))},
                 "and the plugin's parameters (`seisph plugins --describe TYPE`)"});
    s.push_back({"ground_motions.NAME",
                 "a ground motion, named by the stages that shake with it",
                 {k(string_param("type", std::nullopt, {}, "ground-motion plugin name"))},
                 "and the plugin's parameters (`seisph plugins --describe TYPE`)"});

    s.push_back(
        {"stabilisation",
         "numerical stabilisation",
         {k(string_param("artificial_stress", "auto", {"auto", "on", "off"},
                         "Monaghan/Gray artificial stress against the tensile instability "
                         "(auto: on when a model declares tension)")),
          k(real_param("artificial_stress_epsilon", "-", 0.3, "epsilon of the artificial stress")
                .range(0, 1)),
          k(real_param("artificial_stress_n", "-", 0.0,
                       "exponent n of f = W(r)/W(dx); 0 = W(0)/W(dx)")
                .range(0, 10)),
          k(string_param("artificial_stress_form", "gray", {"gray", "consistent"},
                         "gray: f^n (R_i + R_j) (Gray et al. 2001), which also softens a smoothly "
                         "stressed body in tension by epsilon kappa; consistent: (f^n - kappa) "
                         "(R_i + R_j), no force from a linear stress field")),
          k(string_param("stress_regularisation", "auto", {"auto", "mls", "shepard", "off"},
                         "stress filter every regularisation_every steps (auto: MLS when a "
                         "model declares plastic flow)")),
          k(int_param("regularisation_every", 40, "steps between stress regularisations")
                .range(1, 100000)),
          k(real_param("xsph", "-", 0.0, "XSPH velocity smoothing epsilon (0 = off)").range(0, 1))},
         ""});

    s.push_back({"initial",
                 "initial conditions",
                 {k(string_param("stress", "zero", {"zero", "k0"},
                                 "initial stress: zero, or geostatic with sigma_h = K0 sigma_v")),
                  k(real_param("k0", "-", std::nullopt, "K0 (default nu/(1-nu))").range(0, 10),
                    "nu / (1 - nu) of the material")},
                 ""});
    s.push_back(
        {"initial.velocity_pulse",
         "a Gaussian velocity pulse (the wave-speed checks)",
         {k(string_param("axis", "x", {"x", "y", "z"}, "direction the pulse varies along")),
          k(string_param("component", "x", {"x", "y", "z"},
                         "velocity component (default the axis: a P wave; across it: an S wave)"),
            "the axis"),
          k(real_param("centre", "m", std::nullopt, "centre of the Gaussian pulse")),
          k(positive("width", "m", std::nullopt, "standard deviation of the pulse")),
          k(real_param("amplitude", "m/s", std::nullopt, "peak velocity"))},
         ""});
    s.push_back({"initial.cantilever_mode",
                 "the first bending mode of a cantilever as initial velocity (Gray et al. 2001)",
                 {k(real_param("clamp_x", "m", 0.0, "x of the clamped end")),
                  k(positive("length", "m", std::nullopt, "free length L")),
                  k(real_param("amplitude", "m/s", std::nullopt, "V_f c_0 (Gray et al. 2001)"))},
                 ""});

    s.push_back({"monitors.NAME",
                 "a monitor: the soil particle nearest to it is followed",
                 {k(reals_param("position", "m", std::nullopt, kDim, "monitor point"))},
                 ""});

    s.push_back({"output",
                 "what is written, and how often",
                 {k(real_param("snapshot_interval", "s", 0.0,
                               "simulated time between VTK snapshots (0 = final only)")
                        .range(0, kInf)),
                  k(real_param("monitor_interval", "s", 1e-3,
                               "simulated time between monitor samples (0 = every step)")
                        .range(0, kInf)),
                  k(string_param("png_field", "displacement",
                                 {"displacement", "ux", "uy", "vx", "vy", "speed", "density", "sxx",
                                  "syy", "szz", "sxy", "pressure", "eps_p"},
                                 "field that colours the final-state picture")),
                  k(bool_param("particles_csv", true, "write particles/final.csv")),
                  k(real_param("checkpoint_interval", "s", 0.0,
                               "simulated time between checkpoints (RUN_DIR/checkpoint.bin, "
                               "for seisph run --resume); 0 = off")
                        .range(0, kInf)),
                  k(real_param("checkpoint_wall_s", "s", 0.0,
                               "wall-clock time between checkpoints; 0 = off")
                        .range(0, kInf))},
                 ""});

    s.push_back(
        {"verification",
         "a closed-form check run after the case",
         {k(string_param("kind", "none",
                         {"none", "geostatic", "p_wave", "s_wave", "cantilever_period",
                          "harmonic_amplification", "resonance"},
                         "closed-form check run after the case")),
          k(real_param("tolerance", "-", 0.02, "relative error allowed").range(0, 1, true)),
          when("kind = \"p_wave\" or \"s_wave\"",
               strings_param("monitors", std::nullopt, {}, "two monitors along the wave path")),
          when("kind = \"harmonic_amplification\" or \"resonance\"",
               strings_param("monitors", std::nullopt, {}, "the monitor at the surface")),
          when("kind = \"cantilever_period\"",
               strings_param("monitors", std::nullopt, {}, "the monitor at the free end")),
          when("kind = \"harmonic_amplification\"",
               reals_param("window", "s", std::nullopt, 2,
                           "time window [t0, t1] of the steady-state response")),
          when("kind = \"resonance\"",
               reals_param("window", "Hz", std::nullopt, 2,
                           "frequency band [f0, f1] searched for the peak")),
          k(real_param("surface_margin", "h", 2.0,
                       "geostatic: interior = farther than this many h from a surface")
                .range(0, 20)),
          k(real_param("surface_tolerance", "", 0.05,
                       "geostatic: relative L2 error allowed within the margin of the base, its "
                       "corners and the side walls (VERIFICATION.md A.1: 5 %)")
                .range(0, 1))},
         ""});

    {
        auto front = reals_param("front_thickness", "m", std::vector<double>{}, -1,
                                 "deposit thicknesses at which front_at_thickness_m reports the "
                                 "deposit's "
                                 "front (the thickness is the soil area per unit length in bins of "
                                 "front_bin); runout_m is the end of the coherent mass, whose "
                                 "thickness "
                                 "scales with the spacing");
        front.range(0, kInf, true);
        auto thresholds = reals_param("thresholds", "m", std::vector<double>{0.1, 0.2, 0.3, 0.4},
                                      -1, "displacement thresholds of the sliding volume");
        thresholds.range(0, kInf, true);
        s.push_back(
            {"post",
             "post-processing (also `seisph post RUN_DIR --set post.KEY=VALUE`)",
             {k(bool_param("failure_angle", false,
                           "report the angle of the line between moved and static soil")),
              k(real_param("moved_threshold", "m", 0.0,
                           "displacement that counts as moved (0 = one spacing)")
                    .range(0, kInf)),
              k(real_param("runout_origin", "m", 0.0, "x from which runout_m is measured")),
              k(front),
              k(real_param("front_bin", "m", 0.0,
                           "bin width of front_at_thickness_m (0 = 4 spacings)")
                    .range(0, kInf)),
              k(thresholds),
              k(real_param("pga_lowpass_hz", "Hz", 50.0,
                           "monitor PGA is read from monitor velocities low-passed at this "
                           "frequency, as an accelerometer would, or at Vs / (10 dx) where "
                           "that is lower (0 = only the latter)")
                    .range(0, kInf)),
              k(real_param("slip_threshold", "m", 0.2,
                           "the slip surface by displacement bounds the soil moved more "
                           "than this (also the sliding-mass picture)")
                    .range(0, kInf, true)),
              k(real_param("slip_strain", "-", 0.0,
                           "shear strain bounding the sheared region of the slip surface by "
                           "strain (0 = half the 99th percentile over the soil)")
                    .range(0, kInf)),
              k(real_param("seismic_coefficient", "-", 0.0,
                           "horizontal seismic coefficient k_h of the pseudo-static "
                           "Bishop factor of safety (0 = skip)")
                    .range(0, 2, false, true)),
              k(real_param("magnitude", "-", 0.0,
                           "moment magnitude of the event, for the Bray & Travasarou (2007) "
                           "displacement predictor (0 = not given: that predictor is left out)")
                    .range(0, 10)),
              k(string_param("pga_amplification_reference_source", "", {},
                             "where pga_amplification_reference comes from (shown in report.md)"))},
             ""});
    }
    {
        auto th = reals_param("thresholds", "-", std::vector<double>{0.05, 0.1, 0.2}, -1,
                              "speeds, as fractions of the soil's peak speed at that time, "
                              "above which soil counts as moving; one angle each");
        th.range(0, 1, true, true);
        s.push_back({"post.primary_slip",
                     "the primary slip surface: the line between moving and resting soil at a "
                     "stated time (absent = not reported)",
                     {k(positive("time", "s", std::nullopt,
                                 "time at which the line between moving and resting soil is "
                                 "read (the first monitor sample at or after it)")),
                      k(th)},
                     ""});
    }
    s.push_back({"post.pga_amplification_reference",
                 "published PGA amplifications at monitors, reported beside the run's",
                 {},
                 "MONITOR = amplification (> 0), one per monitor compared"});

    s.push_back({"domain",
                 "the region soil may not leave (leaving it ends the run: status left_domain)",
                 {k(reals_param("min", "m", std::vector<double>(kDim, 0.0), kDim,
                                "lower corner of the allowed region"),
                    "the bodies' bounding box less twice its extent (at least 1 m)"),
                  k(reals_param("max", "m", std::vector<double>(kDim, 0.0), kDim,
                                "upper corner of the allowed region"),
                    "the bodies' bounding box plus twice its extent (at least 1 m)")},
                 ""});
    return s;
}

bool selected(const Section& s, const std::vector<std::string>& only) {
    if (only.empty()) return true;
    for (const auto& o : only)
        if (s.path.compare(0, o.size(), o) == 0) return true;
    return false;
}

std::string default_of(const Key& k) {
    if (!k.default_text.empty()) return k.default_text;
    if (!k.spec.fallback) return "required";
    return format_value(*k.spec.fallback);
}

std::string valid_of(const ParamSpec& p) {
    std::string v = p.range_text();
    if (!p.choices.empty()) {
        std::string c;
        for (const auto& ch : p.choices) c.append(c.empty() ? "" : ", ").append("\"" + ch + "\"");
        v.append(v.empty() ? "" : "; ").append(c);
    }
    if (p.length >= 0) v.append(v.empty() ? "" : "; ").append(std::to_string(p.length) + " values");
    return v;
}

std::string unit_of(const ParamSpec& p) {
    return p.unit.empty() || p.unit == "-" ? "" : p.unit;
}

std::string table_header(const Section& s) {
    // stages[i] is an array of tables; its sub-tables are inline tables of a stage.
    if (s.path == "stages[i]") return "[[stages]]";
    if (s.path.rfind("stages[i].", 0) == 0) return "[[stages]] " + s.path.substr(10) + " = { ... }";
    if (s.path == "physics.artificial_viscosity") return "[physics] artificial_viscosity = { ... }";
    return "[" + s.path + "]";
}

}  // namespace

const std::vector<Section>& sections() {
    static const std::vector<Section> all = build();
    return all;
}

const ParamSpec& key(std::string_view section, std::string_view name, std::string_view when) {
    for (const auto& s : sections()) {
        if (s.path != section) continue;
        for (const auto& k : s.keys)
            if (k.spec.name == name && k.when == when) return k.spec;
    }
    throw std::logic_error("seisph::schema::key: [" + std::string(section) + "] " +
                           std::string(name) +
                           (when.empty() ? "" : " (when " + std::string(when) + ")") +
                           " is not declared in core/src/schema.cpp");
}

std::vector<ParamSpec> section_specs(std::string_view section) {
    for (const auto& s : sections()) {
        if (s.path != section) continue;
        std::vector<ParamSpec> out;
        for (const auto& k : s.keys) {
            if (!k.when.empty())
                throw std::logic_error("seisph::schema::section_specs: [" + std::string(section) +
                                       "] has conditional keys");
            out.push_back(k.spec);
        }
        return out;
    }
    throw std::logic_error("seisph::schema::section_specs: no section [" + std::string(section) +
                           "]");
}

std::string describe_text(const std::vector<std::string>& only) {
    std::ostringstream os;
    bool first = true;
    for (const auto& s : sections()) {
        if (!selected(s, only)) continue;
        if (!first) os << "\n";
        first = false;
        os << table_header(s) << "  " << s.doc << "\n";
        for (const auto& k : s.keys) {
            const auto& p = k.spec;
            os << "  " << p.name;
            if (!k.when.empty()) os << " (" << k.when << ")";
            os << ": " << param_type_name(p.type);
            if (auto u = unit_of(p); !u.empty()) os << ", " << u;
            os << ", default " << default_of(k);
            if (auto v = valid_of(p); !v.empty()) os << ", valid " << v;
            os << "\n      " << p.doc << "\n";
        }
        if (!s.more.empty()) os << "  " << s.more << "\n";
    }
    return os.str();
}

std::string describe_markdown(const std::vector<std::string>& only) {
    // A table cell holds no '|' and no line break.
    auto cell = [](std::string t) {
        std::string o;
        for (char ch : t)
            o += ch == '|'    ? std::string("\\|")
                 : ch == '\n' ? std::string(" ")
                              : std::string(1, ch);
        return o;
    };
    std::ostringstream os;
    bool first = true;
    for (const auto& s : sections()) {
        if (!selected(s, only)) continue;
        if (!first) os << "\n";
        first = false;
        os << "`" << table_header(s) << "` " << s.doc << "\n\n";
        if (!s.keys.empty()) {
            os << "| key | type | unit | default | valid | meaning |\n|---|---|---|---|---|---|\n";
            for (const auto& k : s.keys) {
                const auto& p = k.spec;
                os << "| `" << p.name << "`" << (k.when.empty() ? "" : " (" + cell(k.when) + ")")
                   << " | " << param_type_name(p.type) << " | " << cell(unit_of(p)) << " | "
                   << cell(default_of(k)) << " | " << cell(valid_of(p)) << " | " << cell(p.doc)
                   << " |\n";
            }
        }
        if (!s.more.empty()) os << (s.keys.empty() ? "" : "\n") << "Also: " << s.more << ".\n";
    }
    return os.str();
}

std::string describe_json(const std::vector<std::string>& only) {
    Json root = Json::object();
    Json secs = Json(Json::Array{});
    for (const auto& s : sections()) {
        if (!selected(s, only)) continue;
        Json js = Json::object();
        js["path"] = s.path;
        js["doc"] = s.doc;
        Json keys = Json(Json::Array{});
        for (const auto& k : s.keys) {
            const auto& p = k.spec;
            Json jk = Json::object();
            jk["name"] = p.name;
            jk["type"] = std::string(param_type_name(p.type));
            jk["unit"] = p.unit;
            jk["default"] = default_of(k);
            jk["required"] = !p.fallback && k.default_text.empty();
            jk["valid"] = valid_of(p);
            jk["when"] = k.when;
            jk["doc"] = p.doc;
            keys.push_back(std::move(jk));
        }
        js["keys"] = std::move(keys);
        js["more"] = s.more;
        secs.push_back(std::move(js));
    }
    root["sections"] = std::move(secs);
    return root.dump() + "\n";
}

}  // namespace seisph::schema
