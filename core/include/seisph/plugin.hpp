// The plugin SDK: the three plugin interfaces and the entry point a plugin library exports.
//
// A plugin is one shared library that exports
//   int  seisph_plugin_api_version();          // must equal kPluginApiVersion
//   int  seisph_plugin_dimension();            // kDim it was built for: 2 or 3
//   const char* seisph_plugin_layout();        // plugin_layout() it was built with
//   void seisph_register_plugin(Registry&);    // adds its factories to *this* registry
// (write SEISPH_PLUGIN(registry) { ... } to get all four). The same sources are built once per
// dimension (seisph_add_plugin): seisph_<name>.so for 2D, seisph_<name>.3d.so for 3D; the
// loader refuses a library whose dimension or layout is not its core's, naming both. Objects a
// plugin creates keep their library loaded. Calls cross the library boundary once per batch of
// particles or once per step, never per particle; only core types cross it.
//
// Bump kPluginApiVersion on any change to these interfaces or the types they use.
#pragma once

#include <cstdint>
#include <cstring>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "seisph/kernel.hpp"
#include "seisph/neighbours.hpp"
#include "seisph/params.hpp"
#include "seisph/particles.hpp"
#include "seisph/types.hpp"

#define SEISPH_EXPORT __attribute__((visibility("default")))

namespace seisph {

inline constexpr int kPluginApiVersion = 9;

class Registry;

enum class PluginKind { constitutive, boundary, ground_motion };
const char* plugin_kind_name(PluginKind k);

// ---------------------------------------------------------------- checkpoint state

/// Plugins with internal state (not kept in ParticleStore fields) write it into checkpoints
/// through save_state and read it back through load_state. These helpers append and read
/// plain values; a reader that runs past the end throws std::runtime_error.
struct StateWriter {
    std::vector<std::uint8_t>& out;
    template <class T>
    void put(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
        out.insert(out.end(), p, p + sizeof(T));
    }
    template <class T>
    void put_vector(const std::vector<T>& v) {
        put(static_cast<std::uint64_t>(v.size()));
        const auto* p = reinterpret_cast<const std::uint8_t*>(v.data());
        out.insert(out.end(), p, p + v.size() * sizeof(T));
    }
    void put_string(const std::string& v) {
        put(static_cast<std::uint64_t>(v.size()));
        out.insert(out.end(), v.begin(), v.end());
    }
};

struct StateReader {
    std::span<const std::uint8_t> in;
    std::size_t at = 0;
    template <class T>
    T get() {
        static_assert(std::is_trivially_copyable_v<T>);
        need(sizeof(T));
        T v;
        std::memcpy(&v, in.data() + at, sizeof(T));
        at += sizeof(T);
        return v;
    }
    template <class T>
    std::vector<T> get_vector() {
        const auto n = get<std::uint64_t>();
        if (n > (in.size() - at) / sizeof(T))
            throw std::runtime_error("checkpoint state is truncated");
        std::vector<T> v(n);
        if (n) std::memcpy(v.data(), in.data() + at, n * sizeof(T));
        at += n * sizeof(T);
        return v;
    }
    std::string get_string() {
        const auto n = get<std::uint64_t>();
        need(n);
        std::string v(reinterpret_cast<const char*>(in.data() + at), n);
        at += n;
        return v;
    }
    bool done() const { return at == in.size(); }
    void need(std::size_t n) const {
        if (in.size() - at < n) throw std::runtime_error("checkpoint state is truncated");
    }
};

// ---------------------------------------------------------------- constitutive models

struct ElasticModuli {
    double bulk = 0;   ///< K (Pa)
    double shear = 0;  ///< G (Pa)
    double p_wave_modulus() const { return bulk + 4.0 * shear / 3.0; }
    double poisson() const { return (3 * bulk - 2 * shear) / (2 * (3 * bulk + shear)); }
};

/// Mohr-Coulomb shear strength of a model (for boundaries that stand for more of the same
/// soil, e.g. free-field columns). `defined` is false for a model without one (elastic).
/// Angles are radians on this side of the config (configs declare degrees; ParamValues holds
/// radians).
struct ShearStrength {
    bool defined = false;
    double cohesion = 0;        ///< Pa
    double friction_angle = 0;  ///< rad
};

/// A batch of particles of one material whose stress is to be advanced by dt.
/// The engine has applied the Jaumann (spin) rotation already (Jaumann rate is kinematic,
/// the same for every model); the model adds the material part from the strain rate.
struct StressBatch {
    ParticleStore* store = nullptr;        ///< for model-specific fields (resolved in bind)
    std::span<const std::uint32_t> index;  ///< particles to update
    double dt = 0;
    double* s[6] = {};                  ///< stress xx yy zz xy xz yz, in/out; xz, yz are null in 2D
    const double* L[kDim * kDim] = {};  ///< velocity gradient dv_a/dx_b, row-major
    const double* rho = nullptr;
};

/// The stress of particle i as a full symmetric tensor (2D: xz = yz = 0) ...
inline Sym3 load_stress(const StressBatch& b, std::uint32_t i) {
    Sym3 t{b.s[0][i], b.s[1][i], b.s[2][i], b.s[3][i], 0, 0};
    if constexpr (kDim == 3) t.xz = b.s[4][i], t.yz = b.s[5][i];
    return t;
}
/// ... and back (2D: the out-of-plane shears are not stored; plane strain keeps them zero).
inline void store_stress(const StressBatch& b, std::uint32_t i, const Sym3& t) {
    b.s[0][i] = t.xx, b.s[1][i] = t.yy, b.s[2][i] = t.zz, b.s[3][i] = t.xy;
    if constexpr (kDim == 3) b.s[4][i] = t.xz, b.s[5][i] = t.yz;
}

/// Strain rate D = sym(L) of particle i as a 3x3 symmetric tensor (plane strain: D_zz = 0).
inline Sym3 strain_rate(const StressBatch& b, std::uint32_t i) {
    Sym3 d;
    d.xx = b.L[0][i];
    if constexpr (kDim == 2) {
        d.yy = b.L[3][i];
        d.xy = 0.5 * (b.L[1][i] + b.L[2][i]);
    } else {
        d.yy = b.L[4][i];
        d.zz = b.L[8][i];
        d.xy = 0.5 * (b.L[1][i] + b.L[3][i]);
        d.xz = 0.5 * (b.L[2][i] + b.L[6][i]);
        d.yz = 0.5 * (b.L[5][i] + b.L[7][i]);
    }
    return d;
}

/// What a model asks of the engine; the engine turns on the matching stabilisation unless the
/// case says otherwise (`seisph check` shows the result).
struct ModelTraits {
    bool tensile_instability = false;  ///< tension occurs: wants Monaghan/Gray artificial stress
    bool stress_noise = false;         ///< plastic flow: wants periodic stress regularisation
};

class ConstitutiveModel {
  public:
    virtual ~ConstitutiveModel() = default;
    virtual ModelTraits traits() const { return {}; }
    /// Register the per-particle state the model keeps (e.g. eps_p). Called once.
    virtual void bind(ParticleStore&) {}
    /// Elastic moduli: they set the P-wave speed (time step, viscosity) and the K0 state.
    virtual ElasticModuli elastic() const = 0;
    /// Mohr-Coulomb strength, where the model has one (default: none).
    virtual ShearStrength strength() const { return {}; }
    /// Advance the stress of every particle in the batch.
    virtual void update(const StressBatch& batch) = 0;
    /// Internal state that is not in ParticleStore fields, for checkpoints (default: none).
    virtual void save_state(std::vector<std::uint8_t>&) const {}
    virtual void load_state(std::span<const std::uint8_t>) {}
};

// ---------------------------------------------------------------- ground motion

struct BaseMotion {
    Vec acc{}, vel{}, disp{};
};

/// Where a motion given by samples (a record, a sweep, a synthetic) has them: its acceleration
/// is linear between the case times origin + k dt, so its peak and its intensity measures are
/// read exactly at those times. dt = 0: an analytic motion (harmonic, ricker).
struct SampleGrid {
    double origin = 0, dt = 0;
};

class GroundMotion {
  public:
    virtual ~GroundMotion() = default;
    /// Base acceleration, velocity and displacement at time t (s, case time).
    virtual BaseMotion at(double t) const = 0;
    /// The sample grid of a sampled motion (default: none, an analytic motion).
    virtual SampleGrid sample_grid() const { return {}; }
    /// Internal state for checkpoints (default: none; a motion is a function of t).
    virtual void save_state(std::vector<std::uint8_t>&) const {}
    virtual void load_state(std::span<const std::uint8_t>) {}
};

// ---------------------------------------------------------------- boundaries

/// What the engine knows of the scene when boundaries generate their particles.
struct BodyInfo {
    std::string name;
    Vec lo{}, hi{};      ///< bounding box of the body's particles' cells
    double density = 0;  ///< of the body's material
    std::uint8_t material = 0;
    ElasticModuli elastic{};   ///< of the material's first-stage model
    ShearStrength strength{};  ///< of the first of the material's models that has one
    std::vector<Vec> polygon;  ///< the body's outline as configured
};

struct SceneInfo {
    double dx = 0;       ///< lattice spacing
    double h = 0;        ///< smoothing length
    double support = 0;  ///< kernel support radius
    Vec gravity{};
    std::span<const BodyInfo> bodies;
};

/// Everything a boundary phase may use in one step.
struct BoundaryStep {
    ParticleStore& store;
    const NeighbourList& neighbours;
    const Kernel& kernel;
    std::span<const std::uint32_t> own;  ///< this boundary's particles (current indices)
    double t = 0, dt = 0;
    Vec gravity{};
    const GroundMotion* motion = nullptr;  ///< null when the stage has no shaking
    BaseMotion base{};                     ///< motion->at(t), zero without shaking
    /// Rayleigh damping of the stage (both 0 when off): a boundary that stands for more of the
    /// soil (free_field) damps its own motion the same way, alpha_M on the velocity relative to
    /// the base (1/s) and beta_K times the elastic stress rate as a viscous stress (s).
    double rayleigh_alpha = 0, rayleigh_beta = 0;
};

/// Phases a boundary takes part in; the engine calls only the declared ones.
/// A step: [pre_interaction] forces from sigma_n -> kick v -> [after_kick] velocity gradient
/// and density rate from v_{n+1} -> stress -> drift x -> [post_integration].
enum BoundaryPhase : unsigned {
    kPhasePreInteraction = 1u << 0,   ///< set the virtual state (stress, velocity) for the forces
    kPhaseAfterKick = 1u << 1,        ///< update the virtual velocity from the kicked soil
    kPhasePostIntegration = 1u << 2,  ///< move boundary particles after the soil moved
};

/// How a boundary changes the pair terms between soil and its particles, declared to the engine
/// (Boundary::pair_modifier) rather than recognised by it. The engine applies the declared
/// modifier in its pair loops (seisph/sph_terms.hpp); a boundary declaring none is seen through
/// the plain pair terms (its particles' own velocity and stress).
struct PairModifier {
    enum class Type {
        none,
        /// Paper eq. 11 (after Hiraoka et al.): a pair (soil i, boundary particle j) sees the
        /// velocity difference scaled by beta = min(beta_max_j, 1 + d_B,j / d_A), d_A the soil
        /// particle's distance to the boundary surface (sph::eq11_velocity_factor), in the
        /// momentum (viscosity) and rate (velocity gradient, continuity) loops.
        eq11_virtual_velocity,
    };
    Type type = Type::none;
    /// eq11_virtual_velocity: the boundary's fields (registered in bind): beta_max (1; 0 on
    /// particles it does not act through), the depth d_B below the surface (1) and the unit
    /// normal into the soil (kDim). Boundaries declaring eq. 11 share the fields (one layout).
    FieldId beta_max = -1, wall_distance = -1, normal = -1;
};

class Boundary {
  public:
    virtual ~Boundary() = default;
    virtual unsigned phases() const = 0;
    /// The pair modifier this boundary declares (default: none). Asked once, after bind().
    virtual PairModifier pair_modifier() const { return {}; }
    /// Create the boundary's particles: append to the store with this group and set pos
    /// (and any field the boundary registered). Called once, after the bodies exist.
    virtual void generate(ParticleStore& store, const SceneInfo& scene, std::uint16_t group) = 0;
    /// Register fields the boundary needs (called before generate).
    virtual void bind(ParticleStore&) {}
    virtual void pre_interaction(const BoundaryStep&) {}
    virtual void after_kick(const BoundaryStep&) {}
    virtual void post_integration(const BoundaryStep&) {}
    /// One line for `seisph check`'s plan.
    virtual std::string describe() const { return {}; }
    /// Internal state that is not in ParticleStore fields (e.g. free_field's 1D columns),
    /// written into checkpoints and read back on --resume (default: none). load_state gets
    /// exactly the bytes save_state wrote, after generate() on a store with the same layout.
    virtual void save_state(std::vector<std::uint8_t>&) const {}
    virtual void load_state(std::span<const std::uint8_t>) {}
};

/// Helper for boundary plugins: append one particle of `kind` at `x` with the given density
/// and volume dx^kDim; returns its index. pos, pos0, rho, mass are set.
std::size_t add_boundary_particle(ParticleStore& store, Kind kind, std::uint16_t group,
                                  const Vec& x, double density, double dx);

/// The data layout a plugin and the core must share, as text: the dimension, the vector and
/// stress sizes and the sizes of the structs that cross the library boundary. A plugin exports
/// the text it was compiled with (seisph_plugin_layout); the loader compares it with its own.
/// Hidden: every library keeps its own copy, so that a plugin built without hidden visibility
/// still reports its own layout (a shared inline copy would be the first loaded core's).
__attribute__((visibility("hidden"))) inline std::string plugin_layout() {
    return std::to_string(kDim) + "D: Vec " + std::to_string(sizeof(Vec)) + " B, " +
           std::to_string(kStressComponents) + " stress components, StressBatch " +
           std::to_string(sizeof(StressBatch)) + " B, BoundaryStep " +
           std::to_string(sizeof(BoundaryStep)) + " B, BodyInfo " +
           std::to_string(sizeof(BodyInfo)) + " B, SceneInfo " + std::to_string(sizeof(SceneInfo)) +
           " B, BaseMotion " + std::to_string(sizeof(BaseMotion)) + " B";
}

}  // namespace seisph

#define SEISPH_PLUGIN(registry_arg)                                \
    extern "C" SEISPH_EXPORT int seisph_plugin_api_version() {     \
        return seisph::kPluginApiVersion;                          \
    }                                                              \
    extern "C" SEISPH_EXPORT int seisph_plugin_dimension() {       \
        return seisph::kDim;                                       \
    }                                                              \
    extern "C" SEISPH_EXPORT const char* seisph_plugin_layout() {  \
        static const std::string layout = seisph::plugin_layout(); \
        return layout.c_str();                                     \
    }                                                              \
    extern "C" SEISPH_EXPORT void seisph_register_plugin(seisph::Registry& registry_arg)
