#pragma once
/// \file packet_traverse.h
/// Packet traversal of the wide BVH: N = 8 or 16 rays walk the tree together, one ray per SIMD
/// lane, with an active mask per stack entry (Wald-style packets over BVH-W, as Embree's hybrid
/// kernels do). Templated on W, N and the lane operations L (ScalarLanes below: the readable
/// twin; AVX2 and AVX-512 in packet_avx2.cpp / packet_avx512.cpp), so every ISA runs the same
/// algorithm. Each ISA's translation unit defines BOXWOOD_WIDE_TARGET before including this.
///
/// Exactness (bit-identical to the single-ray kernels and brute force):
///  - Lane constants are the single-ray ones: RayBoxPrecomp's reciprocals and (watertight)
///    WatertightRay's permutation and shear, the same IEEE operations lane by lane (checked in
///    debug builds).
///  - A node's children are culled for the whole group by an interval test that bounds every
///    lane's own slab test (frustum_test(): it only removes children no lane could enter); a
///    leaf's triangles are tested for the lanes whose own slab test (intersect_box()'s operations,
///    the lane's closest hit as tmax) enters the leaf's box; where the lanes diverge
///    (divergent_children) inner children get that per-lane test too. Without usable intervals
///    every child gets the per-lane test. Entries (pushed or descended into) drop the lanes whose
///    closest hit is nearer than a lower bound of their entry distance, the single-ray kernel's
///    skip rule.
///  - An inner entry of at most N/4 lanes is handed over (walk_alone): each lane walks that
///    subtree with the single-ray kernel itself (WideBvh::intersect_from / occluded_from, over
///    [tmin, the lane's closest hit so far]), which folds its hits in with keep_closest() too.
///  - Triangles, watertight: the float inside/outside part of intersect_watertight() per lane;
///    lanes the ray passes through get the scalar test's double-precision t, u, v (the float
///    decision being the same), lanes with an edge function exactly 0 or a non-finite sum the
///    scalar test itself. Moller-Trumbore: intersect_moller_trumbore()'s float operations per
///    lane, all in SIMD. Hits fold in with keep_closest() (closer t, then lower prim), which
///    does not depend on the order triangles are met in.
///  - Lanes are grouped so that a group shares its direction signs (which planes are near) and,
///    watertight, its axis permutation; mixed packets run one traversal per group. Invalid rays
///    miss; rays that needs_single_ray() (tmin < 0, a direction component below 1e-37) take the single-ray
///    kernel, which owns that case.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <utility>

#include "../../closest_hit.h"
#include "boxwood/accel/bvh/wide_bvh.h"
#include "boxwood/core/check.h"
#include "builders/build_tree.h"
#include "wide/prefetch_child.h"
#include "traverse/ray_box.h"

#ifndef BOXWOOD_WIDE_TARGET
#error "define BOXWOOD_WIDE_TARGET (the ISA's target attribute, or empty) before including packet_traverse.h"
#endif

namespace boxwood::bvh {

/// Rays the packet kernels leave to the single-ray kernel: tmin < 0 (walked in two halves) or a
/// nonzero direction component small enough that its reciprocal may overflow (clamped there).
inline bool needs_single_ray(const Ray& r) {
    auto tiny = [](float d) { return d != 0.0f && std::fabs(d) < 1e-37f; };
    return r.tmin < 0.0f || tiny(r.dir.x) || tiny(r.dir.y) || tiny(r.dir.z);
}

/// The reference lane operations: plain loops over N floats (masks are bit sets). max/min are
/// a > b ? a : b and a < b ? a : b, the semantics of the SIMD max/min instructions (NaN: b).
template <int N>
struct ScalarLanes {
    struct F {
        float v[N];
    };
    using M = std::uint32_t;
    static F set1(float x) {
        F r;
        for (int i = 0; i < N; ++i) r.v[i] = x;
        return r;
    }
    static F load(const float* p) {
        F r;
        for (int i = 0; i < N; ++i) r.v[i] = p[i];
        return r;
    }
    template <class Op>
    static F map(F a, F b, Op op) {
        F r;
        for (int i = 0; i < N; ++i) r.v[i] = op(a.v[i], b.v[i]);
        return r;
    }
    template <class Op>
    static M cmp(F a, F b, Op op) {
        M m = 0;
        for (int i = 0; i < N; ++i) m |= M(op(a.v[i], b.v[i])) << i;
        return m;
    }
    static F add(F a, F b) { return map(a, b, [](float x, float y) { return x + y; }); }
    static F sub(F a, F b) { return map(a, b, [](float x, float y) { return x - y; }); }
    static F mul(F a, F b) { return map(a, b, [](float x, float y) { return x * y; }); }
    static F div(F a, F b) { return map(a, b, [](float x, float y) { return x / y; }); }
    static void store(float* p, F a) {
        for (int i = 0; i < N; ++i) p[i] = a.v[i];
    }
    /// column[f] lane k = field f (ox oy oz tmin dx dy dz tmax) of *rays[k].
    static void load_rays(const Ray* const* rays, F column[8]) {
        for (int k = 0; k < N; ++k) {
            const Ray& r = *rays[k];
            const float field[8] = {r.org.x, r.org.y, r.org.z, r.tmin, r.dir.x, r.dir.y, r.dir.z, r.tmax};
            for (int f = 0; f < 8; ++f) column[f].v[k] = field[f];
        }
    }
    static F max(F a, F b) { return map(a, b, [](float x, float y) { return x > y ? x : y; }); }
    static F min(F a, F b) { return map(a, b, [](float x, float y) { return x < y ? x : y; }); }
    static M le(F a, F b) { return cmp(a, b, [](float x, float y) { return x <= y; }); }
    static M ge(F a, F b) { return cmp(a, b, [](float x, float y) { return x >= y; }); }
    static M lt(F a, F b) { return cmp(a, b, [](float x, float y) { return x < y; }); }
    static M gt(F a, F b) { return cmp(a, b, [](float x, float y) { return x > y; }); }
    static M eq(F a, F b) { return cmp(a, b, [](float x, float y) { return x == y; }); }
    static M neq(F a, F b) { return cmp(a, b, [](float x, float y) { return x < y || x > y; }); }  // ordered
    /// |a| < inf: finite and not NaN.
    static M finite(F a) {
        M m = 0;
        for (int i = 0; i < N; ++i) m |= M(std::fabs(a.v[i]) < infinity) << i;
        return m;
    }
    static F abs(F a) {
        F r;
        for (int i = 0; i < N; ++i) r.v[i] = std::fabs(a.v[i]);
        return r;
    }
    /// a with its sign flipped in the lanes where s has its sign bit set (exact).
    static F xor_sign(F a, F s) {
        F r;
        for (int i = 0; i < N; ++i) r.v[i] = std::signbit(s.v[i]) ? -a.v[i] : a.v[i];
        return r;
    }
    /// Lanes whose sign bit is set (-0.0 included).
    static M sign(F a) {
        M m = 0;
        for (int i = 0; i < N; ++i) m |= M(std::signbit(a.v[i])) << i;
        return m;
    }
    static M m_or(M a, M b) { return a | b; }
    static M m_and(M a, M b) { return a & b; }
    static std::uint32_t bits(M m) { return m; }
    /// Smallest lane of `a` among the bits of `mask` (mask != 0).
    static float reduce_min(F a, std::uint32_t mask) {
        float r = infinity;
        for (int i = 0; i < N; ++i)
            if ((mask >> i & 1u) && a.v[i] < r) r = a.v[i];
        return r;
    }
    /// Largest lane of `a` among the bits of `mask` (mask != 0).
    static float reduce_max(F a, std::uint32_t mask) {
        float r = -infinity;
        for (int i = 0; i < N; ++i)
            if ((mask >> i & 1u) && a.v[i] > r) r = a.v[i];
        return r;
    }
};

/// Per-lane constants of a packet, in lane-major arrays (structure of arrays).
template <int N>
struct alignas(64) PacketRays {
    float org[3][N], dir[3][N];
    float inv_dir[3][N];                  ///< 1 / dir
    float inv_near[3][N], inv_far[3][N];  ///< RayBoxPrecomp's conservative reciprocals
    float tmin[N];
    float best_t[N];                      ///< closest hit so far (starts at tmax)
    float sx[N], sy[N], sz[N];            ///< watertight shear of the lane's group (WatertightRay)
    Hit* hit;  ///< closest hit: the caller's hits (lane k at hit[k]), written in place
};

/// The group's frustum: interval bounds over its lanes of the slab test's inputs, so one
/// interval test per node culls the children no lane can enter (see frustum_test()).
struct Frustum {
    bool enabled = false;  ///< every lane's reciprocals finite and nonzero (no 0 * inf)
    float org_lo[3], org_hi[3];
    /// The end of the origin interval that gives the near (far) plane's smallest (largest)
    /// distance: org_hi (org_lo) where the group's direction is positive, else the other.
    float near_org[3], far_org[3];
    float near_lo[3], near_hi[3];  ///< inv_dir_near over the lanes
    float far_lo[3], far_hi[3];    ///< inv_dir_far over the lanes
    float tmin_lo = 0.0f;
    float best_hi = 0.0f;          ///< the largest closest-hit-so-far among the lanes
};

template <int W, int N, class L, class CL, TriangleTest Test, class LH>
struct PacketKernels {
    static constexpr bool watertight = Test == TriangleTest::watertight;
    using F = typename L::F;
    using M = typename L::M;

    struct Entry {
        std::uint32_t ref;    ///< node reference (count == 0), else the leaf's first triangle or block
        std::uint32_t count;  ///< 0 for an inner node, else the leaf's triangle count
        std::uint32_t mask;   ///< lanes still active below it (that entered its box, or may: frustum_test)
        float t_min;          ///< a lower bound of those lanes' entry distances (interval or lane minimum)
    };

    /// The registers one group's traversal keeps: the lane constants as vectors.
    struct Group {
        F org[3], inv_near[3], inv_far[3], tmin, best;  ///< best: the lanes' closest hits so far
        int near_row[3], far_row[3];
        int kx, ky, kz;
        Frustum fr;
    };

    /// Bit i set unless no lane of the group can enter child i. Each lane's slab test computes
    /// t = round(round(plane - org) * inv); rounding is monotonic, so the same operations on the
    /// ends of the lanes' intervals of org and inv bound every lane's t: entry >= the largest
    /// lower bound, exit <= the smallest upper bound. When the bounds cross, every lane's own
    /// test fails. The group's reciprocals share one sign per axis, so t is monotonic in org
    /// too, and the extreme over the interval's corners is that of the two products at one end
    /// of the origin interval (Frustum::near_org / far_org). Child-parallel (CL has W lanes).
    [[gnu::always_inline]] BOXWOOD_WIDE_TARGET static inline std::uint32_t frustum_test(const WideNode<W>& node,
                                                                                        const Group& g, float* t_lo) {
        using C = typename CL::F;
        const Frustum& f = g.fr;
        C t0 = CL::set1(f.tmin_lo), t1 = CL::set1(f.best_hi);
        for (int a = 0; a < 3; ++a) {
            const C xn = CL::sub(CL::load(node.bounds[g.near_row[a]]), CL::set1(f.near_org[a]));
            const C near_lo = CL::min(CL::mul(xn, CL::set1(f.near_lo[a])), CL::mul(xn, CL::set1(f.near_hi[a])));
            const C xf = CL::sub(CL::load(node.bounds[g.far_row[a]]), CL::set1(f.far_org[a]));
            const C far_hi = CL::max(CL::mul(xf, CL::set1(f.far_lo[a])), CL::mul(xf, CL::set1(f.far_hi[a])));
            t0 = CL::max(near_lo, t0);
            t1 = CL::min(far_hi, t1);
        }
        CL::store(t_lo, t0);
        return CL::bits(CL::le(t0, t1));
    }

    /// Child i's box against every lane: intersect_box()'s operations with each lane's own
    /// constants and closest hit. Returns the lanes that enter it and their entry distances.
    [[gnu::always_inline]] BOXWOOD_WIDE_TARGET static inline std::pair<std::uint32_t, F> lane_test(
        const WideNode<W>& node, int i, const Group& g) {
        F t0 = g.tmin, t1 = g.best;
        for (int a = 0; a < 3; ++a) {
            const F t_near = L::mul(L::sub(L::set1(node.bounds[g.near_row[a]][i]), g.org[a]), g.inv_near[a]);
            const F t_far = L::mul(L::sub(L::set1(node.bounds[g.far_row[a]][i]), g.org[a]), g.inv_far[a]);
            t0 = L::max(t_near, t0);
            t1 = L::min(t_far, t1);
        }
        return {L::bits(L::le(t0, t1)), t0};
    }

    /// Adds e to hits[0 .. n), the node's hit children in the order they are pushed (the last
    /// one is visited next, the others pop in reverse). Closest hit: kept sorted far to near, so
    /// the nearest is visited first and the next nearest pops first. Any hit: in slot order, so
    /// the last slot is visited first, as in the single-ray walk (wide_traverse.h; surface-to-
    /// light shadow packets 1.03-2.61x, light-to-surface 0.99-1.17x, performance.md part 17).
    template <bool AnyHit>
    [[gnu::always_inline]] static inline void add_child(Entry* hits, int& n, const Entry& e) {
        if constexpr (AnyHit) {
            hits[n++] = e;
            return;
        }
        int k = n++;
        while (k > 0 && hits[k - 1].t_min < e.t_min) {
            hits[k] = hits[k - 1];
            --k;
        }
        hits[k] = e;
    }

    /// Sets up g.fr over the lanes of `group` (disabled when a reciprocal is inf or 0).
    [[gnu::always_inline]] BOXWOOD_WIDE_TARGET static inline void make_frustum(const Group& g, const F* inv_dir,
                                                                              std::uint32_t group, Frustum& f) {
        std::uint32_t usable = group;
        const F zero = L::set1(0.0f);
        for (int a = 0; a < 3; ++a) {
            f.org_lo[a] = L::reduce_min(g.org[a], group);
            f.org_hi[a] = L::reduce_max(g.org[a], group);
            const bool negative = g.near_row[a] != a;  // the group's direction sign on this axis
            f.near_org[a] = negative ? f.org_lo[a] : f.org_hi[a];
            f.far_org[a] = negative ? f.org_hi[a] : f.org_lo[a];
            // inv_near and inv_far are the lane's inv_dir times a positive constant; rounding
            // is monotonic, so their extremes are the scaled extremes of inv_dir (same bits).
            const float inv_lo = L::reduce_min(inv_dir[a], group), inv_hi = L::reduce_max(inv_dir[a], group);
            f.near_lo[a] = inv_lo * slab_shrink;
            f.near_hi[a] = inv_hi * slab_shrink;
            f.far_lo[a] = inv_lo * slab_enlarge;
            f.far_hi[a] = inv_hi * slab_enlarge;
            usable &= L::bits(L::finite(g.inv_near[a])) & L::bits(L::finite(g.inv_far[a])) &
                      L::bits(L::neq(g.inv_near[a], zero)) & L::bits(L::neq(g.inv_far[a], zero));
        }
        f.enabled = usable == group;
        f.tmin_lo = L::reduce_min(g.tmin, group);
        f.best_hi = L::reduce_max(g.best, group);
    }

    /// One triangle (coordinate k at c[k * stride]: p0 x y z, p1, p2) against the lanes in
    /// `mask` (watertight test; see the file comment), on NL lanes from lane `first` with the
    /// lane operations LL (all N lanes with L, or one half with LH), reading the lanes' origins
    /// and shear from p. With AnyHit, lanes that hit leave `alive` and `mask`. Returns true when
    /// a lane's best_t changed.
    template <bool AnyHit, class LL, int NL>
    [[gnu::always_inline]] BOXWOOD_WIDE_TARGET static inline bool test_triangle(
        const float* c, int stride, std::uint32_t prim, std::uint32_t& mask, const Ray* rays, PacketRays<N>& p,
        const Group& g, int first, std::uint32_t& alive) {
        using FL = typename LL::F;
        using ML = typename LL::M;
        const FL zero = LL::set1(0.0f);
        const std::uint32_t lanes_in = (mask >> first) & ((1u << NL) - 1u);
        const FL ox = LL::load(p.org[g.kx] + first), oy = LL::load(p.org[g.ky] + first),
                 oz = LL::load(p.org[g.kz] + first);
        const FL sx = LL::load(p.sx + first), sy = LL::load(p.sy + first);
        // a = p0 - org (then b, c) in the permuted axes, sheared: intersect_watertight's floats.
        const FL a_z = LL::sub(LL::set1(c[(0 + g.kz) * stride]), oz);
        const FL b_z = LL::sub(LL::set1(c[(3 + g.kz) * stride]), oz);
        const FL c_z = LL::sub(LL::set1(c[(6 + g.kz) * stride]), oz);
        const FL ax = LL::sub(LL::sub(LL::set1(c[(0 + g.kx) * stride]), ox), LL::mul(sx, a_z));
        const FL ay = LL::sub(LL::sub(LL::set1(c[(0 + g.ky) * stride]), oy), LL::mul(sy, a_z));
        const FL bx = LL::sub(LL::sub(LL::set1(c[(3 + g.kx) * stride]), ox), LL::mul(sx, b_z));
        const FL by = LL::sub(LL::sub(LL::set1(c[(3 + g.ky) * stride]), oy), LL::mul(sy, b_z));
        const FL cx = LL::sub(LL::sub(LL::set1(c[(6 + g.kx) * stride]), ox), LL::mul(sx, c_z));
        const FL cy = LL::sub(LL::sub(LL::set1(c[(6 + g.ky) * stride]), oy), LL::mul(sy, c_z));
        const FL eu = LL::sub(LL::mul(cx, by), LL::mul(cy, bx));
        const FL ev = LL::sub(LL::mul(ax, cy), LL::mul(ay, cx));
        const FL ew = LL::sub(LL::mul(bx, ay), LL::mul(by, ax));
        const FL det = LL::add(LL::add(eu, ev), ew);
        const ML any_zero = LL::m_or(LL::m_or(LL::eq(eu, zero), LL::eq(ev, zero)), LL::eq(ew, zero));
        const ML neg = LL::m_or(LL::m_or(LL::lt(eu, zero), LL::lt(ev, zero)), LL::lt(ew, zero));
        const ML pos = LL::m_or(LL::m_or(LL::gt(eu, zero), LL::gt(ev, zero)), LL::gt(ew, zero));
        // Lanes the scalar test itself decides: an exact zero edge function (its double
        // re-evaluation) or a sum that is not finite (its all-double path).
        const std::uint32_t special = (LL::bits(any_zero) | ~LL::bits(LL::finite(det))) & lanes_in;
        // The other lanes the ray passes through: the scalar test would take the same float
        // decision, then compute t, u, v in double (inside_known).
        const std::uint32_t inside =
            ~LL::bits(LL::m_and(neg, pos)) & LL::bits(LL::neq(det, zero)) & lanes_in & ~special;
        if ((special | inside) == 0) return false;
        // The triangle's own floats (copies), so the scalar code needs no other memory.
        const Triangle tri{{c[0], c[stride], c[2 * stride]},
                           {c[3 * stride], c[4 * stride], c[5 * stride]},
                           {c[6 * stride], c[7 * stride], c[8 * stride]}};
        bool changed = false;
        for (std::uint32_t lanes = special | inside; lanes != 0; lanes &= lanes - 1) {
            const int k = __builtin_ctz(lanes), lane = first + k;
            WatertightRay w;  // the lane's WatertightRay(rays[lane]), from the packet's arrays
            w.kx = g.kx;
            w.ky = g.ky;
            w.kz = g.kz;
            w.sx = p.sx[lane];
            w.sy = p.sy[lane];
            w.sz = p.sz[lane];
            w.set_double_shear(rays[lane]);
            TriangleHit h;
            const bool hit = (special >> k & 1u)
                                 ? intersect_watertight(rays[lane], w, tri, p.best_t[lane], h)
                                 : detail::intersect_watertight_double(rays[lane], w, tri, p.best_t[lane], h, true);
            if (!hit) continue;
            if constexpr (AnyHit) {
                alive &= ~(1u << lane);
                mask &= ~(1u << lane);
            } else {
                changed |= keep_closest(h, prim, p.best_t[lane], p.hit[lane]);
            }
        }
        return changed;
    }

    /// One triangle (as test_triangle) with intersect_moller_trumbore()'s operations per lane, in
    /// its order (e1, e2, pvec = dir x e2, det, u x det, qvec = tvec x e1, v and t x det, the
    /// tests before the division, 1 / det, t, u, v, the test on t; the triangle's
    /// own e1 and e2 in scalar floats, the same values in every lane), so a lane passes exactly
    /// when the scalar test accepts, with its t, u and v. Runs on NL lanes from lane `first` with
    /// the lane operations LL (all N lanes with L, or one half with LH), reading the lanes' rays
    /// and closest hits from p.
    template <bool AnyHit, bool Edges, class LL, int NL>
    [[gnu::always_inline]] BOXWOOD_WIDE_TARGET static inline bool test_triangle_mt(
        const float* c, int stride, std::uint32_t prim, std::uint32_t& mask, PacketRays<N>& p, int first,
        std::uint32_t& alive) {
        using FL = typename LL::F;
        const FL zero = LL::set1(0.0f), one = LL::set1(1.0f);
        const std::uint32_t lanes = (1u << NL) - 1u;
        const float p0[3] = {c[0], c[stride], c[2 * stride]};
        // Edges: the coordinates come from an edge-form block (TriBlock4), which holds e1 and e2.
        float e1[3], e2[3];
        for (int a = 0; a < 3; ++a) {
            e1[a] = Edges ? c[(3 + a) * stride] : c[(3 + a) * stride] - p0[a];
            e2[a] = Edges ? c[(6 + a) * stride] : c[(6 + a) * stride] - p0[a];
        }
        const FL e1x = LL::set1(e1[0]), e1y = LL::set1(e1[1]), e1z = LL::set1(e1[2]);
        const FL e2x = LL::set1(e2[0]), e2y = LL::set1(e2[1]), e2z = LL::set1(e2[2]);
        const FL dx = LL::load(p.dir[0] + first), dy = LL::load(p.dir[1] + first), dz = LL::load(p.dir[2] + first);
        const FL pvx = LL::sub(LL::mul(dy, e2z), LL::mul(dz, e2y));
        const FL pvy = LL::sub(LL::mul(dz, e2x), LL::mul(dx, e2z));
        const FL pvz = LL::sub(LL::mul(dx, e2y), LL::mul(dy, e2x));
        const FL det = LL::add(LL::add(LL::mul(e1x, pvx), LL::mul(e1y, pvy)), LL::mul(e1z, pvz));
        // det != 0 and finite: the scalar test's |det| in (0, inf), the same set.
        std::uint32_t m = (mask >> first) & lanes & LL::bits(LL::neq(det, zero)) & LL::bits(LL::finite(det));
        if (m == 0) return false;
        // u, v and t times det, with det's sign folded in, tested before the division.
        const FL abs_det = LL::abs(det);
        const FL tvx = LL::sub(LL::load(p.org[0] + first), LL::set1(p0[0]));
        const FL tvy = LL::sub(LL::load(p.org[1] + first), LL::set1(p0[1]));
        const FL tvz = LL::sub(LL::load(p.org[2] + first), LL::set1(p0[2]));
        const FL u_det = LL::add(LL::add(LL::mul(tvx, pvx), LL::mul(tvy, pvy)), LL::mul(tvz, pvz));
        const FL us = LL::xor_sign(u_det, det);
        m &= LL::bits(LL::ge(us, zero)) & LL::bits(LL::le(us, abs_det));
        if (m == 0) return false;
        const FL qvx = LL::sub(LL::mul(tvy, e1z), LL::mul(tvz, e1y));
        const FL qvy = LL::sub(LL::mul(tvz, e1x), LL::mul(tvx, e1z));
        const FL qvz = LL::sub(LL::mul(tvx, e1y), LL::mul(tvy, e1x));
        const FL v_det = LL::add(LL::add(LL::mul(dx, qvx), LL::mul(dy, qvy)), LL::mul(dz, qvz));
        const FL t_det = LL::add(LL::add(LL::mul(e2x, qvx), LL::mul(e2y, qvy)), LL::mul(e2z, qvz));
        const FL vs = LL::xor_sign(v_det, det), ts = LL::xor_sign(t_det, det);
        // Against each lane's own closest hit so far (p.best_t is current; g.best can lag).
        const FL tmin = LL::load(p.tmin + first), best_t = LL::load(p.best_t + first);
        m &= LL::bits(LL::ge(vs, zero)) & LL::bits(LL::le(LL::add(us, vs), abs_det)) &
             LL::bits(LL::ge(ts, LL::mul(tmin, abs_det)));
        if (m == 0) return false;
        const FL inv_det = LL::div(one, det);
        const FL t = LL::mul(t_det, inv_det), u = LL::mul(u_det, inv_det), v = LL::mul(v_det, inv_det);
        m &= LL::bits(LL::ge(t, tmin)) & LL::bits(LL::le(t, best_t)) & LL::bits(LL::finite(t));
        if (m == 0) return false;
        if constexpr (AnyHit) {
            alive &= ~(m << first);
            mask &= ~(m << first);
            return false;
        } else {
            alignas(64) float tl[NL], ul[NL], vl[NL];
            LL::store(tl, t);
            LL::store(ul, u);
            LL::store(vl, v);
            bool changed = false;
            for (; m != 0; m &= m - 1) {
                const int k = __builtin_ctz(m), lane = first + k;
                changed |= keep_closest(TriangleHit{tl[k], ul[k], vl[k]}, prim, p.best_t[lane], p.hit[lane]);
            }
            return changed;
        }
    }

    /// One triangle against the lanes in `mask`: with 16 lanes of which only one half is active,
    /// on that half alone (8-lane operations LH), else on all N. (One shared dispatcher over
    /// both tests measured 2.5% slower on bunny packet16, so each test has its own branch.)
    /// Edges: Moller-Trumbore coordinates from an edge-form block (TriBlock4).
    template <bool AnyHit, bool Edges>
    [[gnu::always_inline]] BOXWOOD_WIDE_TARGET static inline bool test_one(
        const float* c, int stride, std::uint32_t prim, std::uint32_t& mask, const Ray* rays, PacketRays<N>& p,
        const Group& g, std::uint32_t& alive) {
        if constexpr (watertight) {
            if constexpr (N == 16) {
                if ((mask >> 8) == 0) return test_triangle<AnyHit, LH, 8>(c, stride, prim, mask, rays, p, g, 0, alive);
                if ((mask & 0xFFu) == 0)
                    return test_triangle<AnyHit, LH, 8>(c, stride, prim, mask, rays, p, g, 8, alive);
            }
            return test_triangle<AnyHit, L, N>(c, stride, prim, mask, rays, p, g, 0, alive);
        } else {
            if constexpr (N == 16) {
                if ((mask >> 8) == 0) return test_triangle_mt<AnyHit, Edges, LH, 8>(c, stride, prim, mask, p, 0, alive);
                if ((mask & 0xFFu) == 0)
                    return test_triangle_mt<AnyHit, Edges, LH, 8>(c, stride, prim, mask, p, 8, alive);
            }
            return test_triangle_mt<AnyHit, Edges, L, N>(c, stride, prim, mask, p, 0, alive);
        }
    }

    /// A leaf's `count` triangles at `ref` (its first block with block leaves, else its first
    /// triangle) against the lanes in `mask`. Returns true when a lane's best_t changed.
    template <bool AnyHit>
    [[gnu::always_inline]] BOXWOOD_WIDE_TARGET static inline bool test_leaf(
        const WideBvh& bvh, std::uint32_t ref, std::uint32_t count, std::uint32_t& mask, const Ray* rays,
        PacketRays<N>& p, const Group& g, std::uint32_t& alive) {
        bool changed = false;
        if (bvh.block_leaves()) {  // the SIMD ISAs: coordinates from the leaf's TriBlock4s
            const TriBlock4* blocks = bvh.leaf_blocks(ref);
            BOXWOOD_DCHECK(watertight || bvh.edge_blocks());
            for (std::uint32_t j = 0; j < count; ++j) {
                const TriBlock4& b = blocks[j / 4];
                const std::uint32_t lane = j % 4;
                changed |= test_one<AnyHit, true>(&b.p[0][lane], 4, b.prim[lane], mask, rays, p, g, alive);
                if (AnyHit && mask == 0) break;
            }
        } else {
            const Triangle* tris = bvh.triangles().data();
            const std::uint32_t* prim_ids = bvh.prim_ids().data();
            for (std::uint32_t j = ref; j < ref + count; ++j) {
                changed |= test_one<AnyHit, false>(&tris[j].p0.x, 1, prim_ids[j], mask, rays, p, g, alive);
                if (AnyHit && mask == 0) break;
            }
        }
        return changed;
    }

    /// An inner node entered by at most this many lanes is walked lane by lane by the single-ray
    /// kernel (walk_alone), as Embree's hybrid kernels switch to single rays.
    static constexpr int single_ray_lanes = N / 4;
    /// When at least this many children pass a node's interval test, the lanes diverge: inner
    /// children then get each lane's slab test too, so their masks hold only the lanes that enter
    /// them (and a subtree few lanes enter goes to walk_alone). Coherent packets, whose interval
    /// test passes fewer, skip those tests. (2.47M-triangle terrain seen from afar, 512x512
    /// primary rays, 1 thread: packet8 +24%, packet16 +34%; Sibenik +1.7% / -2.5%, the bunny
    /// +0.6% / -4.3%; performance.md part 15.)
    static constexpr int divergent_children = 3;

    /// The lanes of `mask` walk the subtree of the inner node at `node` one at a time with the
    /// single-ray kernel (WideBvh::intersect_from: the closest hit within [tmin, the lane's
    /// closest hit so far], folded in as keep_closest() folds a triangle's, so the result is the
    /// one the packet walk would give), then go on in the packet with their closest hits
    /// updated. Any hit: an occluded lane leaves `alive`.
    template <bool AnyHit>
    [[gnu::always_inline]] BOXWOOD_WIDE_TARGET static inline void walk_alone(const WideBvh& bvh, const Ray* rays,
                                                                            PacketRays<N>& p, Group& g,
                                                                            std::uint32_t group, std::uint32_t node,
                                                                            std::uint32_t mask, std::uint32_t& alive) {
        for (std::uint32_t m = mask; m != 0; m &= m - 1) {
            const int lane = __builtin_ctz(m);
            if constexpr (AnyHit) {
                if (bvh.occluded_from(rays[lane], node)) alive &= ~(1u << lane);
            } else {
                bvh.intersect_from(rays[lane], node, p.best_t[lane], p.hit[lane]);  // over [tmin, best_t]
            }
        }
        if constexpr (!AnyHit) reload_best(p, g, group);
    }

    /// The group's closest hits (and the interval test's largest one) after some lane's changed.
    [[gnu::always_inline]] BOXWOOD_WIDE_TARGET static inline void reload_best(const PacketRays<N>& p, Group& g,
                                                                             std::uint32_t group) {
        g.best = L::load(p.best_t);
        g.fr.best_hi = L::reduce_max(g.best, group);
    }

    /// One group: lanes of `group` share direction signs and (watertight) the axis permutation,
    /// `key`: the signs (bit a set: negative on axis a) | 8 x the dominant axis (watertight).
    template <bool AnyHit>
    BOXWOOD_WIDE_TARGET static std::uint32_t trace_group(const WideBvh& bvh, const Ray* rays, PacketRays<N>& p,
                                                        std::uint32_t group, std::uint32_t key) {
        Group g;
        for (int a = 0; a < 3; ++a) {
            g.org[a] = L::load(p.org[a]);
            g.inv_near[a] = L::load(p.inv_near[a]);
            g.inv_far[a] = L::load(p.inv_far[a]);
            const bool negative = (key >> a & 1u) != 0;
            g.near_row[a] = negative ? a + 3 : a;
            g.far_row[a] = negative ? a : a + 3;
        }
        g.tmin = L::load(p.tmin);
        g.best = L::load(p.best_t);
        if constexpr (watertight) {
            // WatertightRay's permutation (z the dominant axis, x and y swapped when it points
            // down) and shear: float quotients, equal to WatertightRay's (it rounds the double
            // quotients, which gives the correctly rounded float ones).
            g.kz = int(key >> 3);
            g.kx = g.kz == 2 ? 0 : g.kz + 1;
            g.ky = g.kx == 2 ? 0 : g.kx + 1;
            if (key >> g.kz & 1u) std::swap(g.kx, g.ky);
            const F dz = L::load(p.dir[g.kz]);
            L::store(p.sx, L::div(L::load(p.dir[g.kx]), dz));
            L::store(p.sy, L::div(L::load(p.dir[g.ky]), dz));
            L::store(p.sz, L::div(L::set1(1.0f), dz));
        }
        {
            const F inv_dir[3] = {L::load(p.inv_dir[0]), L::load(p.inv_dir[1]), L::load(p.inv_dir[2])};
            make_frustum(g, inv_dir, group, g.fr);
        }

        std::uint32_t alive = group;  // AnyHit: lanes still looking for an occluder
        Entry stack[(W - 1) * max_tree_depth + W];
        int top = 0;
        Entry cur{0, 0, group, 0.0f};
        for (;;) {
            if (cur.count == 0 && std::popcount(cur.mask) <= single_ray_lanes) {
                // Few lanes enter this subtree: each walks it alone.
                walk_alone<AnyHit>(bvh, rays, p, g, group, cur.ref, cur.mask, alive);
                if constexpr (AnyHit) {
                    if (alive == 0) break;
                }
            } else if (cur.count == 0) {
                // Inner node: the children some lane of cur.mask enters; descend into the
                // nearest, push the others (nearest popped first); any hit: the last slot
                // first (add_child).
                const WideNode<W>& node = bvh.template node<W>(cur.ref);
                Entry hits[W];
                int n = 0;
                if (g.fr.enabled) {
                    // Coherent lanes: one interval test for all children and lanes (empty slots
                    // fail it too). Leaves get each lane's own slab test, which decides which
                    // lanes test their triangles; inner children keep cur.mask (their lanes are
                    // culled at pop and further down) unless the lanes diverge here
                    // (divergent_children), when they get it too. Entries are the interval's
                    // lower bound.
                    alignas(64) float t_lo[W];
                    const std::uint32_t passed = frustum_test(node, g, t_lo);
                    const bool lane_test_inner = std::popcount(passed) >= divergent_children;
                    for (std::uint32_t c = passed; c != 0; c &= c - 1) {
                        const int i = __builtin_ctz(c);
                        // Lanes whose closest hit is nearer than the interval's entry bound are done here.
                        std::uint32_t m = cur.mask & L::bits(L::le(L::set1(t_lo[i]), g.best));
                        if (m == 0) continue;
                        if (lane_test_inner || node.count[i] != 0) {
                            m &= lane_test(node, i, g).first;
                            if (m == 0) continue;
                        }
                        add_child<AnyHit>(hits, n, Entry{node.child[i], node.count[i], m, t_lo[i]});
                    }
                } else {
                    for (int i = 0; i < W; ++i) {
                        if (node.is_empty(i)) break;  // the collapser fills slots from the front
                        const auto [lanes, t0] = lane_test(node, i, g);
                        const std::uint32_t m = lanes & cur.mask;
                        if (m == 0) continue;
                        add_child<AnyHit>(hits, n, Entry{node.child[i], node.count[i], m, L::reduce_min(t0, m)});
                    }
                }
                if (n > 0) {
                    for (int k = 0; k < n - 1; ++k) {
                        stack[top++] = hits[k];
                        prefetch_child<W>(bvh, hits[k].ref, hits[k].count, bvh.block_leaves());
                    }
                    BOXWOOD_DCHECK(top <= int(sizeof stack / sizeof stack[0]));
                    cur = hits[n - 1];
                    continue;
                }
            } else {
                if (test_leaf<AnyHit>(bvh, cur.ref, cur.count, cur.mask, rays, p, g, alive)) reload_best(p, g, group);
                if constexpr (AnyHit) {
                    if (alive == 0) break;
                }
            }
            // Pop: keep the lanes whose closest hit is not nearer than the entry's lower bound.
            bool next = false;
            while (top > 0) {
                Entry e = stack[--top];
                e.mask &= L::bits(L::le(L::set1(e.t_min), g.best));
                if constexpr (AnyHit) e.mask &= alive;
                if (e.mask != 0) {
                    cur = e;
                    next = true;
                    break;
                }
            }
            if (!next) break;
        }
        return group & ~alive;  // AnyHit: the occluded lanes
    }

    /// Sets up the lanes, answers invalid and exact-path rays one by one, runs one traversal per
    /// group. Returns the occluded lanes (AnyHit) and fills hits (closest hit).
    template <bool AnyHit>
    BOXWOOD_WIDE_TARGET static std::uint32_t run(const WideBvh& bvh, const Ray* rays, int count,
                                                 std::uint32_t active, Hit* hits) {
        active &= count >= 32 ? 0xFFFFFFFFu : (1u << count) - 1u;
        if (bvh.node_count() == 0) {
            if constexpr (!AnyHit)
                for (std::uint32_t m = active; m != 0; m &= m - 1) hits[__builtin_ctz(m)] = Hit{};
            return 0;
        }
        PacketRays<N> p;
        // Transpose to lanes; lanes off get a harmless ray (their results are never read).
        const Ray idle{Vec3{0, 0, 0}, 0.0f, Vec3{0, 0, 1}, 0.0f};
        const Ray* lane_rays[N];
        for (int lane = 0; lane < N; ++lane) lane_rays[lane] = (active >> lane & 1u) ? &rays[lane] : &idle;
        F column[8];
        L::load_rays(lane_rays, column);
        for (int a = 0; a < 3; ++a) {
            L::store(p.org[a], column[a]);
            L::store(p.dir[a], column[4 + a]);
        }
        L::store(p.tmin, column[3]);
        L::store(p.best_t, column[7]);
        // is_valid_ray() (core/ray.h) lane by lane, and the rays left to the single-ray kernel
        // (needs_single_ray below): tmin < 0 (its two-half walk) or a component whose reciprocal
        // overflows (its clamped reciprocals; 1e-37 is a generous bound of 2^-128).
        const F zero = L::set1(0.0f);
        const F* o = column;
        const F* d = column + 4;
        const F tmin = column[3], tmax = column[7];
        std::uint32_t valid = L::bits(L::eq(tmin, tmin)) & L::bits(L::eq(tmax, tmax));
        std::uint32_t zero_dir = ~0u, exact = L::bits(L::lt(tmin, zero));
        for (int a = 0; a < 3; ++a) {
            valid &= L::bits(L::finite(o[a])) & L::bits(L::finite(d[a]));
            zero_dir &= L::bits(L::eq(d[a], zero));
            exact |= L::bits(L::neq(d[a], zero)) & L::bits(L::lt(L::abs(d[a]), L::set1(1e-37f)));
        }
        valid &= ~zero_dir & active;
        std::uint32_t result = 0;
        if constexpr (!AnyHit)
            for (std::uint32_t m = active & ~valid; m != 0; m &= m - 1) hits[__builtin_ctz(m)] = Hit{};  // invalid: miss
        for (std::uint32_t m = valid & exact; m != 0; m &= m - 1) {  // the single-ray kernel owns these
            const int lane = __builtin_ctz(m);
            if constexpr (AnyHit) result |= bvh.occluded(rays[lane]) ? 1u << lane : 0u;
            else hits[lane] = bvh.intersect(rays[lane]);
        }
        std::uint32_t packet = valid & ~exact;
        if (packet == 0) return result;
        p.hit = AnyHit ? nullptr : hits;  // any hit writes no hits
        if constexpr (!AnyHit) {
            // A plain loop over the lanes (unrolled; a bit-scan loop measured 20% of an empty packet).
            for (int lane = 0; lane < N; ++lane)
                if (packet >> lane & 1u) hits[lane] = Hit{};
        }
        // RayBoxPrecomp's reciprocals, vectorized (IEEE division and products: the same bits).
        for (int a = 0; a < 3; ++a) {
            const F inv = L::div(L::set1(1.0f), d[a]);
            L::store(p.inv_dir[a], inv);
            L::store(p.inv_near[a], L::mul(inv, L::set1(slab_shrink)));  // shrunk_reciprocal (no overflow here)
            L::store(p.inv_far[a], L::mul(inv, L::set1(slab_enlarge)));  // enlarged_reciprocal
        }
        // Group keys: signbit(d) is signbit(1 / d) (RayBoxPrecomp::negative, -0.0 included); the
        // dominant axis is max_abs_axis(d) (WatertightRay::kz).
        const std::uint32_t negative[3] = {L::bits(L::sign(d[0])), L::bits(L::sign(d[1])), L::bits(L::sign(d[2]))};
        const F ax = L::abs(d[0]), ay = L::abs(d[1]), az = L::abs(d[2]);
        const std::uint32_t x_ge_y = L::bits(L::ge(ax, ay)), x_ge_z = L::bits(L::ge(ax, az));
        const std::uint32_t y_ge_z = L::bits(L::ge(ay, az));
        const std::uint32_t dominant[3] = {x_ge_y & x_ge_z, ~x_ge_y & y_ge_z, ~(x_ge_y & x_ge_z) & ~(~x_ge_y & y_ge_z)};
#ifndef NDEBUG
        for (std::uint32_t m = packet; m != 0; m &= m - 1) {
            const int lane = __builtin_ctz(m);
            const RayBoxPrecomp box(rays[lane]);
            BOXWOOD_CHECK(is_valid_ray(rays[lane]) && !needs_single_ray(rays[lane]));
            BOXWOOD_CHECK(dominant[max_abs_axis(rays[lane].dir)] >> lane & 1u);
            for (int a = 0; a < 3; ++a) {  // the packet's constants are the single-ray kernel's
                BOXWOOD_CHECK(p.inv_near[a][lane] == box.inv_dir_near[a] && p.inv_far[a][lane] == box.inv_dir_far[a]);
                BOXWOOD_CHECK((negative[a] >> lane & 1u) == box.negative[a]);
            }
        }
#endif
        while (packet != 0) {
            const int lead = __builtin_ctz(packet);
            std::uint32_t group = packet, key = 0;
            for (int a = 0; a < 3; ++a) {
                const std::uint32_t neg = negative[a] >> lead & 1u;
                group &= neg ? negative[a] : ~negative[a];
                key |= neg << a;
            }
            if constexpr (watertight) {
                const int kz = (dominant[0] >> lead & 1u) ? 0 : (dominant[1] >> lead & 1u) ? 1 : 2;
                group &= dominant[kz];
                key |= std::uint32_t(kz) << 3;
            }
            packet &= ~group;
            result |= trace_group<AnyHit>(bvh, rays, p, group, key);
        }
        return result;
    }

    BOXWOOD_WIDE_TARGET static void intersect(const WideBvh& bvh, const Ray* rays, int count, std::uint32_t active,
                                              Hit* hits) {
        run<false>(bvh, rays, count, active, hits);
    }
    BOXWOOD_WIDE_TARGET static std::uint32_t occluded(const WideBvh& bvh, const Ray* rays, int count,
                                                      std::uint32_t active) {
        return run<true>(bvh, rays, count, active, nullptr);
    }
};

/// The packet kernels of one ISA for width 4 or 8 and one triangle test: PacketLanes<N> are its
/// lane operations (rays), PacketLanes<8> also the frustum's over the 8 children of a node
/// (ScalarLanes<4> for 4) and the half-packet operations of 16 lanes.
template <template <int> class PacketLanes, TriangleTest Test>
WideBvh::PacketKernelSet select_packet_kernels_for(int width) {
    using H = PacketLanes<8>;
    using K4_8 = PacketKernels<4, 8, PacketLanes<8>, ScalarLanes<4>, Test, H>;
    using K4_16 = PacketKernels<4, 16, PacketLanes<16>, ScalarLanes<4>, Test, H>;
    using K8_8 = PacketKernels<8, 8, PacketLanes<8>, PacketLanes<8>, Test, H>;
    using K8_16 = PacketKernels<8, 16, PacketLanes<16>, PacketLanes<8>, Test, H>;
    if (width == 4) return {&K4_8::intersect, &K4_8::occluded, &K4_16::intersect, &K4_16::occluded};
    return {&K8_8::intersect, &K8_8::occluded, &K8_16::intersect, &K8_16::occluded};
}
template <template <int> class PacketLanes>
WideBvh::PacketKernelSet select_packet_kernels(int width, TriangleTest test) {
    return test == TriangleTest::watertight ? select_packet_kernels_for<PacketLanes, TriangleTest::watertight>(width)
                                            : select_packet_kernels_for<PacketLanes, TriangleTest::moller_trumbore>(width);
}

}  // namespace boxwood::bvh
