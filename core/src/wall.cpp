#include "seisph/wall.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace seisph {

namespace {
const char* kSideNames[6] = {"bottom", "top", "left", "right", "front", "back"};
}

const char* wall_side_name(int side) {
    return kSideNames[side];
}

int wall_side_from_name(const std::string& name) {
    for (int k = 0; k < wall_side_count; ++k)
        if (name == kSideNames[k]) return k;
    return -1;
}

void wall_box(const std::vector<double>& lo_param, const std::vector<double>& hi_param,
              const SceneInfo& scene, Vec& lo, Vec& hi) {
    if (lo_param.size() == static_cast<std::size_t>(kDim) &&
        hi_param.size() == static_cast<std::size_t>(kDim)) {
        for (int d = 0; d < kDim; ++d) lo[d] = lo_param[d], hi[d] = hi_param[d];
        return;
    }
    lo.fill(INFINITY), hi.fill(-INFINITY);
    for (const auto& b : scene.bodies)
        for (int d = 0; d < kDim; ++d)
            lo[d] = std::min(lo[d], b.lo[d]), hi[d] = std::max(hi[d], b.hi[d]);
}

std::vector<ParamSpec> wall_box_params(std::vector<std::string> default_sides,
                                       const std::string& sides_doc) {
    auto layers =
        int_param("layers", 0, "boundary layers (0 = enough to cover the kernel support)");
    layers.range(0, 20);
    return {
        reals_param("min", "m", std::vector<double>{}, -1,
                    "lower-left inner corner of the box (default: around all bodies)"),
        reals_param("max", "m", std::vector<double>{}, -1,
                    "upper-right inner corner of the box (default: around all bodies)"),
        strings_param(
            "sides", std::move(default_sides),
            kDim == 2 ? std::vector<std::string>{"bottom", "top", "left", "right"}
                      : std::vector<std::string>{"bottom", "top", "left", "right", "front", "back"},
            sides_doc),
        layers,
        real_param("density", "kg/m^3", 0.0,
                   "density of the boundary particles (0 = the densest body's)")
            .range(0, INFINITY),
    };
}

int wall_layer_count(int requested, const SceneInfo& scene) {
    return requested > 0 ? requested : static_cast<int>(std::ceil(scene.support / scene.dx - 1e-9));
}

double wall_density(double requested, const SceneInfo& scene) {
    double rho = requested;
    if (!(rho > 0))
        for (const auto& b : scene.bodies) rho = std::max(rho, b.density);
    return rho;
}

std::size_t add_wall_layers(ParticleStore& ps, const WallLayers& w, std::uint16_t group, double dx,
                            FieldId normal_field) {
    const std::size_t before = ps.size();
    const FieldId fd = ps.find(field::wall_distance);
    const int L = w.layers;
    if constexpr (kDim == 3) {
        // Every lattice cell within L layers outside the box that lies beyond a set S of its
        // faces belongs to the face of S that comes first in the order vertical, x, y (as in 2D
        // the base and lid span the corners, the side walls stop at them) when that face is
        // built; its normal is the normalised sum of the normals of the faces of S that are
        // built, its depth that below the first face.
        long nc[3];
        for (int d = 0; d < 3; ++d) nc[d] = std::lround((w.hi[d] - w.lo[d]) / dx);
        constexpr int order[3] = {2, 0, 1};
        for (long k = -L; k < nc[2] + L; ++k)
            for (long j = -L; j < nc[1] + L; ++j)
                for (long i = -L; i < nc[0] + L; ++i) {
                    const long c[3] = {i, j, k};
                    double nv[3] = {};
                    int first = -1, depth = 0;
                    for (int a : order) {
                        if (c[a] >= 0 && c[a] < nc[a]) continue;
                        const bool low = c[a] < 0;
                        const int side = wall_side_of_axis(a, low);
                        if (first < 0) {
                            first = side;
                            depth = static_cast<int>(low ? -c[a] - 1 : c[a] - nc[a]);
                            if (!w.sides[side]) break;
                        }
                        if (w.sides[side]) nv[a] = low ? 1.0 : -1.0;
                    }
                    if (first < 0 || !w.sides[first]) continue;
                    Vec p;
                    for (int d = 0; d < 3; ++d) p[d] = w.lo[d] + (c[d] + 0.5) * dx;
                    const std::size_t q =
                        add_boundary_particle(ps, w.kind, group, p, w.density, dx);
                    const double nn = std::sqrt(nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2]);
                    if (normal_field >= 0)
                        for (int d = 0; d < 3; ++d) ps.data(normal_field, d)[q] = nv[d] / nn;
                    if (wall_side_of_normal(nv[0] / nn, nv[1] / nn, nv[2] / nn) != first)
                        throw std::logic_error(
                            "add_wall_layers: a particle's normal does not identify its side");
                    if (fd >= 0) ps.data(fd)[q] = (depth + 0.5) * dx;
                }
        return ps.size() - before;
    } else {
        const long nx = std::lround((w.hi[0] - w.lo[0]) / dx),
                   ny = std::lround((w.hi[1] - w.lo[1]) / dx);
        auto put = [&](double x, double y, double nxv, double nyv, int side, int layer) {
            const std::size_t i = add_boundary_particle(ps, w.kind, group, {x, y}, w.density, dx);
            const double nn = std::hypot(nxv, nyv);
            if (normal_field >= 0)
                ps.data(normal_field, 0)[i] = nxv / nn, ps.data(normal_field, 1)[i] = nyv / nn;
            if (wall_side_of_normal(nxv / nn, nyv / nn) !=
                side)  // per-side settings are found this way
                throw std::logic_error(
                    "add_wall_layers: a particle's normal does not identify its side");
            if (fd >= 0) ps.data(fd)[i] = (layer + 0.5) * dx;
        };
        for (int side : {wall_bottom, wall_top}) {
            if (!w.sides[side]) continue;
            const double ny_sign = side == wall_bottom ? 1.0 : -1.0;
            for (int k = 0; k < L; ++k) {
                const double y =
                    side == wall_bottom ? w.lo[1] - (k + 0.5) * dx : w.hi[1] + (k + 0.5) * dx;
                for (long i = -L; i < nx + L; ++i) {
                    double nxv = 0;
                    if (i < 0 && w.sides[wall_left]) nxv = 1.0;
                    if (i >= nx && w.sides[wall_right]) nxv = -1.0;
                    put(w.lo[0] + (i + 0.5) * dx, y, nxv, ny_sign, side, k);
                }
            }
        }
        for (int side : {wall_left, wall_right}) {
            if (!w.sides[side]) continue;
            for (int k = 0; k < L; ++k) {
                const double x =
                    side == wall_left ? w.lo[0] - (k + 0.5) * dx : w.hi[0] + (k + 0.5) * dx;
                for (long j = 0; j < ny; ++j)
                    put(x, w.lo[1] + (j + 0.5) * dx, side == wall_left ? 1.0 : -1.0, 0.0, side, k);
            }
        }
        return ps.size() - before;
    }
}

void extrapolate_wall(const BoundaryStep& st, const WallExtrapolation& wx, bool with_stress) {
    ParticleStore& ps = st.store;
    const FieldId fp = ps.require(field::pos), fv = ps.require(field::vel),
                  fr = ps.require(field::rho), fs = ps.require(field::stress);
    const double* x[kDim];
    double* v[kDim];
    const double* n[kDim];
    for (int d = 0; d < kDim; ++d)
        x[d] = ps.data(fp, d), v[d] = ps.data(fv, d), n[d] = ps.data(wx.normal, d);
    constexpr int nc = kStressComponents;
    double* s[nc];
    for (int k = 0; k < nc; ++k) s[k] = ps.data(fs, k);
    const double* rho = ps.data(fr);
    const Kind* kind = ps.kind.data();
    const double sup2 = st.kernel.support() * st.kernel.support();
    Vec ga{};
    for (int d = 0; d < kDim; ++d) ga[d] = st.gravity[d] - wx.wall_acceleration[d];
    const Vec vw = wx.wall_velocity;
    const std::size_t nw = st.own.size();
    const std::uint32_t* own = st.own.data();
    const Kernel& K = st.kernel;
    const NeighbourList& nl = st.neighbours;
#pragma omp parallel for schedule(static)
    for (std::size_t k = 0; k < nw; ++k) {
        const std::uint32_t w = own[k];
        double sw = 0, ss[6] = {}, sv[kDim] = {}, rr = 0;  // ss: xx yy zz xy (xz yz)
        for (std::uint32_t f : nl.of(w)) {
            if (!is_dynamic(kind[f])) continue;
            double r2 = 0, gr = 0;
            for (int d = 0; d < kDim; ++d) {
                const double dd = x[d][w] - x[d][f];
                r2 += dd * dd;
                gr += ga[d] * dd;
            }
            if (r2 >= sup2) continue;
            const double W = K.W(std::sqrt(r2));
            sw += W;
            for (int c = 0; c < nc; ++c) ss[c] += s[c][f] * W;
            for (int d = 0; d < kDim; ++d) sv[d] += v[d][f] * W;
            rr += rho[f] * gr * W;
        }
        if (sw <= 0) {
            if (with_stress)
                for (int c = 0; c < nc; ++c) s[c][w] = 0;
            for (int d = 0; d < kDim; ++d) v[d][w] = vw[d];
            continue;
        }
        const double inv = 1.0 / sw;
        if constexpr (kDim == 3) {
            // The image through every face the particle lies beyond (S: the axes of its normal's
            // non-zero components; one for a face, two for an edge, three for a corner), the 2D
            // corner rule generalised: the component normal to a face of S is mirrored, a
            // tangential one too unless every face of S is free-slip; a shear sigma_pq changes
            // sign once for each free-slip face of S across p or q. Normal stresses are even.
            bool in_s[3], free_a[3];
            bool all_free = true;
            for (int a = 0; a < 3; ++a) {
                in_s[a] = std::abs(n[a][w]) > 0.3;
                free_a[a] = in_s[a] && wx.free_slip[wall_side_of_axis(a, n[a][w] > 0)];
                if (in_s[a] && !free_a[a]) all_free = false;
            }
            if (wx.copy_velocity) {
                for (int d = 0; d < 3; ++d) v[d][w] = sv[d] * inv;
            } else if (!wx.mirror_velocity) {
                for (int d = 0; d < 3; ++d) v[d][w] = vw[d];
            } else {
                for (int d = 0; d < 3; ++d) {
                    const double vt = sv[d] * inv - vw[d];
                    v[d][w] = vw[d] + (in_s[d] || !all_free ? -vt : vt);
                }
            }
            if (!with_stress) continue;
            double t[6];
            for (int c = 0; c < 6; ++c) t[c] = ss[c] * inv;
            constexpr int shear[3][3] = {{3, 0, 1}, {4, 0, 2}, {5, 1, 2}};  // xy, xz, yz
            for (const auto& sh : shear)
                if (free_a[sh[1]] != free_a[sh[2]]) t[sh[0]] = -t[sh[0]];
            const double p_corr = rr * inv;
            for (int c = 0; c < 3; ++c) s[c][w] = t[c] - p_corr;
            for (int c = 3; c < 6; ++c) s[c][w] = t[c];
            continue;
        }
        int x_face = 0, y_face = 0;
        const bool corner = wall_corner_of_normal(n[0][w], n[1][w], x_face, y_face);
        const bool free = !corner && wx.free_slip[wall_side_of_normal(n[0][w], n[1][w])];
        // velocity
        if (wx.copy_velocity) {
            for (int d = 0; d < kDim; ++d) v[d][w] = sv[d] * inv;
        } else if (!wx.mirror_velocity) {
            for (int d = 0; d < kDim; ++d) v[d][w] = vw[d];
        } else {
            double vt[kDim], vn = 0;
            for (int d = 0; d < kDim; ++d) vt[d] = sv[d] * inv - vw[d], vn += vt[d] * n[d][w];
            for (int d = 0; d < kDim; ++d)
                v[d][w] = vw[d] + (free ? vt[d] - 2.0 * vn * n[d][w] : -vt[d]);
        }
        if (!with_stress) continue;
        Sym3 t{ss[0] * inv, ss[1] * inv, ss[2] * inv, ss[3] * inv, ss[4] * inv, ss[5] * inv};
        if (corner) {
            // The image through both faces (wall.hpp): sigma_xy is odd across a free-slip face.
            if (wx.free_slip[x_face] != wx.free_slip[y_face]) t.xy = -t.xy;
        } else if (free) {
            // sigma -= 2 sigma_nt (n (x) t + t (x) n): the wall mirrors the shear traction away
            const double nx = n[0][w], ny = n[1][w], tx = -ny, ty = nx;
            const double snt = tx * (t.xx * nx + t.xy * ny) + ty * (t.xy * nx + t.yy * ny);
            t.xx -= 2 * snt * (2 * nx * tx);
            t.yy -= 2 * snt * (2 * ny * ty);
            t.xy -= 2 * snt * (nx * ty + tx * ny);
        }
        const double p_corr = rr * inv;
        s[0][w] = t.xx - p_corr, s[1][w] = t.yy - p_corr, s[2][w] = t.zz - p_corr;
        s[3][w] = t.xy;
        if constexpr (kDim == 3) s[4][w] = t.xz, s[5][w] = t.yz;
    }
}

}  // namespace seisph
