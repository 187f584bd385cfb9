// Structure-of-arrays particle store.
//
// Every per-particle quantity is one contiguous array of doubles per component, registered
// by name on demand: a field that no active part of the scene asks for is never allocated.
// Field handles (FieldId) are looked up once, outside hot loops; inside a loop code works on
// raw pointers.
//
// Integer attributes every particle has (kind, material, group, original id) are plain
// members because they are needed everywhere and are small.
//
// Ghost (halo) particles: the store holds owned particles in [0, n_owned) and ghosts in
// [n_owned, size()). A run across MPI ranks (Engine::distribute) appends them after each
// neighbour rebuild; loops that update state run over the owned range only.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "seisph/types.hpp"

namespace seisph {

using FieldId = int;

class ParticleStore {
  public:
    /// Register a field (or return the existing one, which must have the same width).
    FieldId add_field(const std::string& name, int components = 1, double initial = 0.0);
    /// -1 when the field is not registered.
    FieldId find(std::string_view name) const;
    bool has(std::string_view name) const { return find(name) >= 0; }
    FieldId require(std::string_view name) const;  // throws std::logic_error if absent

    double* data(FieldId f, int component = 0) { return fields_[f].data[component].data(); }
    const double* data(FieldId f, int component = 0) const {
        return fields_[f].data[component].data();
    }
    int components(FieldId f) const { return static_cast<int>(fields_[f].data.size()); }
    const std::string& name(FieldId f) const { return fields_[f].name; }
    int field_count() const { return static_cast<int>(fields_.size()); }

    std::size_t size() const { return kind.size(); }
    std::size_t owned() const { return n_owned_; }

    /// Append one particle; every field gets its initial value. Returns its index.
    std::size_t append(Kind k, std::uint8_t material, std::uint16_t group);
    void reserve(std::size_t n);

    /// Reorder: new particle i is old particle order[i]. All fields move together.
    void permute(std::span<const std::uint32_t> order);
    /// Domain decomposition: keep the first n particles (or append slots with every field's
    /// initial value), and say how many of them are owned (the rest are ghosts).
    void resize(std::size_t n);
    void set_owned(std::size_t n);

    /// Release the capacity that appending particles one by one left beyond size().
    void shrink_to_fit();
    /// Bytes held by particle data (fields and attributes), for the memory budget.
    std::size_t bytes() const;

    std::vector<Kind> kind;
    std::vector<std::uint8_t> material;
    std::vector<std::uint16_t> group;  ///< which body or boundary plugin made the particle
    std::vector<std::uint32_t> id;     ///< original index, stable across reordering

  private:
    struct Field {
        std::string name;
        double initial = 0;
        std::vector<std::vector<double>> data;
    };
    std::vector<Field> fields_;
    std::size_t n_owned_ = 0;
    std::vector<double> scratch_;
};

/// Names of the fields the engine always registers (positions, velocity, ...).
namespace field {
inline constexpr const char* pos = "pos";          // kDim
inline constexpr const char* pos0 = "pos0";        // kDim, position at the reference time
inline constexpr const char* vel = "vel";          // kDim
inline constexpr const char* acc = "acc";          // kDim
inline constexpr const char* rho = "rho";          // 1
inline constexpr const char* drho = "drho";        // 1, d rho / dt
inline constexpr const char* mass = "mass";        // 1
inline constexpr const char* stress = "stress";    // kStressComponents: xx yy zz xy (xz yz)
inline constexpr const char* velgrad = "velgrad";  // kDim*kDim: L_ab = d v_a / d x_b, row-major
inline constexpr const char* normal = "normal";    // kDim, boundary particles: into the soil
inline constexpr const char* eps_p = "eps_p";      // 1, accumulated plastic shear strain
// kDim*kDim, row-major: C^-1 of the kernel-gradient correction,
// C = sum_j V_j (x_j - x_i) (x) grad W_ij (momentum_correction only)
inline constexpr const char* kernel_correction = "kernel_correction";
// Boundary particles whose velocity acts on soil through eq. 11 of the paper (Morris-type):
// for a soil particle A at distance d_A from the boundary surface, the pair sees
// V_B = (1 - beta) V_A + beta V_wall with beta = min(beta_max, 1 + d_B / d_A).
inline constexpr const char* beta_max = "beta_max";            // 1, 0 = plain boundary particle
inline constexpr const char* wall_distance = "wall_distance";  // 1, d_B: depth below the surface
}  // namespace field

}  // namespace seisph
