// Domain decomposition for MPI (issue 21 section 1): weighted recursive coordinate bisection
// (RCB) of a point set into any number of parts, the ghost (halo) lists of each part for a
// halo width, the per-pair message sizes, migration plans and the rebalance criterion.
//
// Pure C++ (no MPI, no Eigen): the MPI layer and `seisph decompose` stand on it. The dimension
// is a runtime value (1..3), so the 2D core, the 3D core and a generated 3D particle set all
// use the same code; coordinates are float or double (explicit instantiations).
//
// Determinism: every result is a function of the input alone, the same on any thread count.
// The bisection orders points by (coordinate, index), a strict total order, so the set on each
// side of a cut is unique; subtrees run as OpenMP tasks but each writes only its own range.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace seisph::decomp {

/// A point set as structure-of-arrays columns, x[d][i] for d < dim (as ParticleStore keeps
/// positions). weight: nullptr = every point weighs 1; otherwise positive and finite.
template <class T>
struct Points {
    int dim = 0;
    std::size_t n = 0;
    std::array<const T*, 3> x{};
    const T* weight = nullptr;
};

/// Axis-aligned box; an empty one has lo = +inf, hi = -inf.
struct Box {
    std::array<double, 3> lo{}, hi{};
};

/// One node of the cut tree. A node covers parts [first, first + parts); an inner node sends
/// x[dim] < cut to its left child (the first `left_parts` parts) and x[dim] > cut to its
/// right child. A plane cut (by_index false) sends x[dim] == cut right too. `by_index`: equal
/// coordinates straddle the weighted median (a lattice plane, or all points equal) and moving
/// them to one side would cost more than RcbOptions::plane_tolerance, so the cut orders them
/// by point index: x[dim] == cut goes left when the index is below cut_index.
struct CutNode {
    int first = 0, parts = 1;
    int dim = -1;  ///< -1: a leaf (parts == 1)
    double cut = 0;
    bool by_index = false;
    std::uint32_t cut_index = 0;
    int left_parts = 0;
    int left = -1, right = -1;  ///< child node indices
};

struct Decomposition {
    int dim = 0;
    int parts = 0;
    std::vector<std::int32_t> owner;   ///< per point: its part
    std::vector<std::uint64_t> count;  ///< points per part
    std::vector<double> weight;        ///< weight per part
    std::vector<Box> box;              ///< tight bounding box of each part's points
    std::vector<CutNode> tree;         ///< tree[0] is the root
    int cuts_by_index = 0;             ///< inner nodes with by_index

    /// max part weight / mean part weight (1 = perfect).
    double imbalance() const;
    /// The part whose cut region holds point x (x[0..dim)): the owner a point that has moved
    /// would get under the same cuts. `index` decides at by_index cuts (the point's index in
    /// the decomposed set reproduces `owner` exactly; the default sends such ties right).
    int owner_of(const double* x, std::uint32_t index = 0xffffffffu) const;
};

struct RcbOptions {
    /// A cut that falls inside a run of equal coordinates moves to the nearer side of the run
    /// (a plane between lattice lines) when that shifts at most this fraction of the weight it
    /// divides; otherwise the run is split by index at the exact weighted median. 0: always
    /// the exact median (counts equal to one point); 1: a plane wherever one exists.
    double plane_tolerance = 0.001;
};

/// Weighted RCB into `parts` parts: each cut lies across the longest extent of the points it
/// divides, at the weighted median scaled to the parts on each side (a set going to 7 parts is
/// cut 3 : 4), moved off a run of equal coordinates to the nearer side (a plane) within
/// opt.plane_tolerance. Throws std::invalid_argument for parts < 1, more parts than points, dim
/// outside 1..3, n >= 2^32, or a weight that is not positive and finite.
template <class T>
Decomposition rcb(const Points<T>& pts, int parts, const RcbOptions& opt = {});

/// The ghosts of each part for halo width w: the points of other parts that lie strictly
/// within w (Euclidean, r < w) of at least one point of the part, found by a cell search with
/// cells of at least w (exact, not by box overlap). For SPH, w = kernel support + Verlet skin.
struct Halo {
    struct Message {
        int from = 0, to = 0;     ///< `from` owns the points, `to` holds them as ghosts
        std::uint64_t count = 0;  ///< points in the message
    };
    double width = 0;
    std::vector<std::uint64_t>
        offset;  ///< parts + 1: part p's ghosts are index[offset[p], offset[p+1])
    std::vector<std::uint32_t> index;  ///< point indices, ascending within each part
    std::vector<Message> messages;     ///< sorted by (from, to), count > 0

    std::size_t ghosts(int part) const { return offset[part + 1] - offset[part]; }
    std::span<const std::uint32_t> ghosts_of(int part) const {
        return {index.data() + offset[part], ghosts(part)};
    }
};

/// Throws std::invalid_argument when w is not positive and finite or d does not fit pts.
template <class T>
Halo halo(const Points<T>& pts, const Decomposition& d, double w);

/// One rank's view of a Halo, for the exchange: its owned points are local [0, owned), in
/// ascending point index, and its ghosts follow in slots [owned, owned + ghosts), grouped by
/// the rank that owns them (ascending), ascending point index within a group, which is the
/// order in which that rank sends them.
struct RankPlan {
    struct Peer {
        int rank = 0;
        std::vector<std::uint32_t> local;  ///< send: owned local indices; receive: ghost slots
    };
    int rank = 0;
    std::size_t owned = 0;
    std::vector<std::uint32_t> global;  ///< point index of each local slot (owned, then ghosts)
    std::vector<Peer> send, recv;       ///< ascending rank
    std::size_t size() const { return global.size(); }
};
/// Throws std::invalid_argument when owner does not fit h or rank is outside it.
RankPlan rank_plan(const Halo& h, std::span<const std::int32_t> owner, int rank);

/// Who sends which points where when the assignment changes (at a neighbour rebuild or a
/// rebalance): one message per (from, to) pair with from != to.
struct Migration {
    std::vector<Halo::Message> messages;  ///< sorted by (from, to)
    std::vector<std::uint64_t> offset;    ///< messages.size() + 1
    std::vector<std::uint32_t>
        index;  ///< points of message k: index[offset[k], offset[k+1]), ascending
    std::uint64_t moved() const { return index.size(); }
};

/// Throws std::invalid_argument when the sizes differ or an owner is outside [0, parts).
Migration migration_plan(std::span<const std::int32_t> old_owner,
                         std::span<const std::int32_t> new_owner, int parts);

/// Sum of the weights (nullptr = 1 each) of each part's points.
std::vector<double> part_weights(std::span<const std::int32_t> owner, const double* weight,
                                 int parts);
/// max / mean of part weights (1 when all are equal; +inf when the mean is 0).
double imbalance(std::span<const double> part_weight);
/// The rebalance criterion: imbalance above threshold (e.g. 1.1 = 10 % above the mean).
bool needs_rebalance(std::span<const double> part_weight, double threshold);

}  // namespace seisph::decomp
