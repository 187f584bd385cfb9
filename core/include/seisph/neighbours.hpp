// Cell linked-list neighbour search with CSR neighbour lists and a Verlet skin.
//
// At each rebuild the particles are sorted by cell (so that neighbours are close in memory)
// and every particle gets the list of all others within support + skin. Lists stay valid
// until some particle has moved more than skin/2 since the rebuild; the pair loop still
// checks r < support, so a stale-but-valid list gives the exact same sums.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "seisph/particles.hpp"

namespace seisph {

/// CSR neighbour lists: the neighbours of i are index[offset[i] .. offset[i+1]).
struct NeighbourList {
    std::vector<std::uint32_t> offset;
    std::vector<std::uint32_t> index;
    std::span<const std::uint32_t> of(std::size_t i) const {
        return {index.data() + offset[i], index.data() + offset[i + 1]};
    }
    std::size_t bytes() const {
        return (offset.capacity() + index.capacity()) * sizeof(std::uint32_t);
    }
};

class NeighbourSearch {
  public:
    /// radius: kernel support; skin: extra radius kept in the lists.
    NeighbourSearch(double radius, double skin) : radius_(radius), skin_(skin) {}

    /// True when the lists must be rebuilt (first call, or a particle moved > skin/2).
    bool needs_rebuild(const ParticleStore& ps) const;

    /// Sort the store by cell (permuting every field) and rebuild the lists. The particles'
    /// `id` says where each came from; the permutation itself is not kept (4 B per particle).
    void rebuild(ParticleStore& ps, bool reorder = true);

    /// Lists built elsewhere (a rank's owned particles over owned + ghosts, Engine::distribute),
    /// with the owned positions they were built at (kDim * owned, interleaved); `count` says
    /// whether it counts as a rebuild.
    void adopt(NeighbourList&& list, std::vector<double>&& positions, bool count);

    const NeighbourList& list() const { return list_; }
    std::size_t rebuilds() const { return rebuilds_; }
    double radius() const { return radius_; }
    double skin() const { return skin_; }
    std::size_t bytes() const;
    /// Positions at the last rebuild (kDim * n, interleaved, in the current particle order):
    /// what needs_rebuild() measures the motion from (checkpoints save them).
    const std::vector<double>& positions_at_build() const { return pos_at_build_; }

  private:
    double radius_, skin_;
    NeighbourList list_;
    std::vector<std::uint32_t> order_, cell_of_, cell_start_;
    std::vector<double> pos_at_build_;  // kDim * n, interleaved
    std::size_t rebuilds_ = 0;
};

/// Brute-force reference used by the tests: all j != i with |x_i - x_j| < radius.
NeighbourList brute_force_neighbours(const ParticleStore& ps, double radius);

}  // namespace seisph
