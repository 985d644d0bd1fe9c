// The rasterizer pipeline (docs/rasterizer.md), as the stages of a Rasterizer's frame:
//   1. vertex stage: world position, normal and clip position of every vertex (and the vertex
//      colours for Gouraud shading), in parallel;
//   2. triangle setup and binning, in parallel over fixed chunks of triangles: facing and
//      culling, homogeneous clipping (near, far and a guard band), snapping to 1/256-pixel fixed
//      point, rejection of triangles that cover no sample, binning into 64x64 tiles;
//   then per tile, in parallel:
//   3. visibility: edge functions with the top-left rule and a depth test, in submission order;
//   4. shading: every visible sample once (deferred), the environment behind uncovered ones;
//   5. resolve: the box filter over each pixel's samples.
// Every per-pixel value depends only on the scene and the sample, so the film is identical for
// any thread count. The Rasterizer keeps every buffer from frame to frame.
#include <atomic>
#include <bit>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <optional>
#include <type_traits>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "geometry/huge_pages.h"
#include "math/simd.h"
#include "shade/raster.h"
#include "shading/batch_shading.h"

namespace shade {

namespace {

constexpr int kSubBits = 8; // sub-pixel precision: 1/256 pixel
constexpr int kSub = 1 << kSubBits;
constexpr int kTile = 64;              // tile edge in pixels
constexpr std::uint32_t kChunk = 8192; // triangles per setup chunk
constexpr std::uint32_t kNone = 0xFFFFFFFFu;
// A sample's tag in the tile buffers, when not a material index: covered, shaded by the scalar path
// from its visible triangle; covered, radiance written by the visibility stage; uncovered, black;
// uncovered, the environment seen through it.
constexpr std::int32_t kScalar = -1, kDone = -2, kEmpty = -3, kBackground = -4;
constexpr float kGuardPixels = 32768; // guard band beyond the image centre, pixels

// Floor and ceiling of a / kSub (C++20's >> of a negative number is the arithmetic shift, the floor).
template <class I> [[gnu::always_inline]] inline I floor_sub(I a) { return a >> kSubBits; }
template <class I> [[gnu::always_inline]] inline I ceil_sub(I a) { return -((-a) >> kSubBits); }

// Round to the nearest 1/256 pixel (half away from zero), one value or eight. Inputs are inside
// the guard band.
template <class F> [[gnu::always_inline]] inline auto snap(F pixels) { return fast::round_int(pixels * kSub); }

// A triangle after setup: screen fixed-point vertices, oriented so that its area is positive.
struct RasterTri {
    RasterTri() {} // fields unset: setup writes each in place (cull_kernel, emit)
    std::int32_t x[3], y[3];
    float depth[3]; // NDC z mapped to [0, 1]
    float inv_w[3];
    float inv_area;
    std::uint32_t prim;              // source triangle, numbered over all objects
    std::uint32_t v[3];              // its vertices (source order), numbered over all objects
    std::uint32_t clip;              // index into Chunk::clip_bary, or kNone
    std::int16_t px0, py0, px1, py1; // pixel bounding box of its samples, inclusive
    std::uint8_t swapped;            // raster vertices 1 and 2 are the source's 2 and 1
    std::uint8_t back;               // back-facing
    std::uint8_t small;              // bounding box at most 16 x 16 pixels: see cover_tile
    float uv_per_pixel;              // texture-coordinate area per pixel of screen area (for mip levels)
};

// The edge function E(p) = A p.x + B p.y + C of the edge a -> b, positive inside, with the
// top-left rule folded into C: a sample exactly on an edge belongs to the triangle only when
// that edge is a top or a left edge, so two triangles sharing an edge never both cover it.
struct Edge {
    std::int64_t a, b, c;
};
Edge make_edge(std::int32_t ax, std::int32_t ay, std::int32_t bx, std::int32_t by) {
    Edge e{static_cast<std::int64_t>(ay) - by, static_cast<std::int64_t>(bx) - ax,
           static_cast<std::int64_t>(ax) * by - static_cast<std::int64_t>(ay) * bx};
    const std::int64_t dy = static_cast<std::int64_t>(by) - ay, dx = static_cast<std::int64_t>(bx) - ax;
    const bool top_left = dy < 0 || (dy == 0 && dx > 0); // y points down, area > 0
    if (!top_left) e.c -= 1;
    return e;
}

struct SampleOffsets {
    std::vector<std::int32_t> x, y; // fixed point, [0, kSub)
    std::int32_t min_x = kSub, max_x = 0, min_y = kSub, max_y = 0;
    // Per entry e of a tile row (pixel e / spp, sample e % spp): the sample's offset from the
    // row's first pixel corner, for e < kTile * spp + 8 (a vector may reach past the row).
    std::vector<std::int32_t> lane_x, lane_y;
    explicit SampleOffsets(int spp) {
        for (Vec2 s : sample_pattern(spp)) {
            x.push_back(snap(s.x));
            y.push_back(snap(s.y));
            min_x = std::min(min_x, x.back()), max_x = std::max(max_x, x.back());
            min_y = std::min(min_y, y.back()), max_y = std::max(max_y, y.back());
        }
        const int n = count();
        for (int k = 0; k <= 3; ++k)
            if (n == 1 << k) shift = k;
        for (int e = 0; e < kTile * n + 8; ++e) {
            lane_x.push_back(e / n * kSub + x[e % n]);
            lane_y.push_back(y[e % n]);
        }
    }
    int count() const { return static_cast<int>(x.size()); }
    // Whether every vector of a row (entries e0..e0+7, e0 a multiple of spp) sees the same sample
    // pattern, shifted by whole pixels: spp divides 8 (1, 2, 4, 8), with log2(spp) in `shift`.
    int shift = -1;
    bool uniform() const { return shift >= 0; }
    // The pixel of row entry e (a shift, not a division, in the common case).
    int pixel(int e) const { return shift >= 0 ? e >> shift : e / count(); }
};

// A vertex in screen space: position snapped to fixed point, NDC depth mapped to [0, 1], 1/w.
// A vertex outside some clip plane (which setup clips against) has no screen position: its
// entry is x = kOutside, y = its outcode (outcode_of).
struct ScreenVert {
    std::int32_t x, y;
    float depth, inv_w;
};
// (Never a snapped position: those lie inside the guard band. A vertex with a NaN coordinate,
// which no clip test catches, snaps to it too, and its triangles are then dropped as outside.)
constexpr std::int32_t kOutside = INT32_MIN;
inline int outcode_of(const ScreenVert& v) { return v.x == kOutside ? v.y : 0; }
static_assert(sizeof(ScreenVert) == 16, "gather_group loads a ScreenVert as four 32-bit lanes");

// The pixel bounding box of a triangle's samples, as setup stores it.
struct Box {
    std::int16_t px0, py0, px1, py1;
    bool small; // at most 16 x 16 pixels: see cover_tile
};
// Every tile of a tiles_x-wide grid that the pixel box touches: f(tile), row by row.
template <class F> [[gnu::always_inline]] inline void for_tiles(const Box& b, int tiles_x, F&& f) {
    // (Unsigned: a box is never left of or above the image, and the division is a shift.)
    const auto tile_of = [](std::int16_t p) { return static_cast<int>(static_cast<unsigned>(p) / kTile); };
    const int tx0 = tile_of(b.px0), tx1 = tile_of(b.px1), ty0 = tile_of(b.py0), ty1 = tile_of(b.py1);
    if (tx0 == tx1 && ty0 == ty1) return f(ty0 * tiles_x + tx0); // most triangles
    for (int ty = ty0; ty <= ty1; ++ty)
        for (int tx = tx0; tx <= tx1; ++tx) f(ty * tiles_x + tx);
}
// The pixels whose samples can fall inside the bounding box of the snapped vertices (x, y), and
// whether the box is at most 16 x 16 pixels: for one triangle (I = std::int64_t) or eight
// (i32x8, exact: snapped positions lie inside the guard band, well within 2^31).
template <class I> struct PixelBox {
    I px0, py0, px1, py1;
    decltype(I{} < I{}) small, empty; // empty: no pixel
};
template <class I>
[[gnu::always_inline]] inline PixelBox<I> pixel_box(const I (&x)[3], const I (&y)[3], int width, int height,
                                                    const SampleOffsets& so) {
    const auto mn = [](I a, I b) __attribute__((always_inline)) { return a < b ? a : b; };
    const auto mx = [](I a, I b) __attribute__((always_inline)) { return a > b ? a : b; };
    const I minx = mn(x[0], mn(x[1], x[2])), maxx = mx(x[0], mx(x[1], x[2]));
    const I miny = mn(y[0], mn(y[1], y[2])), maxy = mx(y[0], mx(y[1], y[2]));
    PixelBox<I> b;
    b.px0 = mx(I{} + 0, ceil_sub(minx - so.max_x));
    b.px1 = mn(I{} + (width - 1), floor_sub(maxx - so.min_x));
    b.py0 = mx(I{} + 0, ceil_sub(miny - so.max_y));
    b.py1 = mn(I{} + (height - 1), floor_sub(maxy - so.min_y));
    b.small = (maxx - minx <= 16 * kSub) & (maxy - miny <= 16 * kSub);
    b.empty = (b.px0 > b.px1) | (b.py0 > b.py1);
    return b;
}
// Twice the signed area of the triangle (x0, y0), (x1, y1), (x2, y2): in 64-bit integers for
// snapped vertices (area2, exact), in floats, or eight in lanes (uv areas, a clipped piece's share
// of its source triangle).
template <class F> [[gnu::always_inline]] inline F cross2(F x0, F y0, F x1, F y1, F x2, F y2) {
    return (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0);
}
std::int64_t area2(const ScreenVert (&sv)[3]) {
    using I = std::int64_t;
    return cross2<I>(sv[0].x, sv[0].y, sv[1].x, sv[1].y, sv[2].x, sv[2].y);
}
// Bound and reject one snapped triangle (a clipped piece, or coverage_counts'; cull_kernel bounds
// the others eight at a time): false when it covers no sample. The bounding box is tested before
// the area is needed.
bool bound(const ScreenVert (&sv)[3], int width, int height, const SampleOffsets& so, Box& b, std::int64_t& area) {
    const std::int64_t x[3] = {sv[0].x, sv[1].x, sv[2].x}, y[3] = {sv[0].y, sv[1].y, sv[2].y};
    const PixelBox<std::int64_t> box = pixel_box(x, y, width, height, so);
    if (box.empty) return false;
    area = area2(sv);
    if (area == 0) return false;
    b = {static_cast<std::int16_t>(box.px0), static_cast<std::int16_t>(box.py0), static_cast<std::int16_t>(box.px1),
         static_cast<std::int16_t>(box.py1), box.small};
    return true;
}
// The screen-space fields of `t` (sv, twice its signed area and its box), oriented so that its
// area is positive: vertices 1 and 2 exchanged where the area is negative. Written field by field
// into the triangle's own slot (a copy of a whole RasterTri built on the stack stalls on its
// just-stored fields).
void orient(const ScreenVert (&sv)[3], const Box& b, std::int64_t area, RasterTri& t) {
    const bool swapped = area < 0;
    const ScreenVert* r[3] = {&sv[0], &sv[swapped ? 2 : 1], &sv[swapped ? 1 : 2]};
    for (int k = 0; k < 3; ++k) {
        t.x[k] = r[k]->x;
        t.y[k] = r[k]->y;
        t.depth[k] = r[k]->depth;
        t.inv_w[k] = r[k]->inv_w;
    }
    t.swapped = swapped;
    t.inv_area = 1.0f / static_cast<float>(swapped ? -area : area);
    t.small = b.small;
    t.px0 = b.px0, t.px1 = b.px1, t.py0 = b.py0, t.py1 = b.py1;
}

// ---- the edge-function core: which samples of a tile a triangle covers ---------------------
// The samples of a tile are numbered row by row, each row's entries pixel by pixel and sample
// by sample (entry e of a row: pixel e / spp, sample e % spp), as the tile buffers hold them. A
// triangle is evaluated in 8 x 8-pixel blocks aligned to its tile, eight entries (one vector) at
// a time. Each block is first bounded exactly in 64-bit integers: the edge functions are linear,
// so their extremes over the block's box of sample positions are at its corners. A block that
// some edge keeps wholly outside is skipped; one that every edge keeps wholly inside needs no
// edge test at all; and when every edge function stays in [-2^31, 2^31) over the box, the block
// is evaluated in 32-bit lanes (wrapping unsigned arithmetic gives E mod 2^32, which is E itself
// inside that range), otherwise lane by lane in 64 bits. Every covered sample is the one the
// exact rule E0, E1, E2 >= 0 gives (docs/rasterizer.md#fill-rule-and-watertightness).
//
// Why 32 bits is the common case: the lanes of a block lie within 8 pixels of the triangle's
// bounding box, so |E| <= 2 (W + 9 px)(H + 9 px) in 1/256-pixel units for a bounding box of
// W x H; every triangle under about 110 x 110 pixels (1 spp) fits, and so does every block that
// an edge of under about 2000 pixels crosses. Blocks deep inside larger triangles, whose edge
// values (twice the sub-triangle areas) pass 2^31, take the 64-bit lanes.

using simd::f32x8;
using simd::i32x8;
using simd::u32x8;

[[gnu::always_inline]] inline i32x8 lane_index() { return i32x8{0, 1, 2, 3, 4, 5, 6, 7}; }

// What a triangle gives its visitor for one vector of a tile row inside its bounds: the row `py`,
// the row entry `e0` of lane 0 (a multiple of spp, see cover_block), the lanes it covers (in the
// 32-bit paths possibly none: the visitor's blends then keep every lane), and the screen-space
// barycentrics l1 = E1 / area2, l2 = E2 / area2 of raster vertices 1 and 2 in every lane.
// visit(py, e0, mask, l1, l2).
template <bool kSmall, class Visit>
[[gnu::always_inline]] inline void cover_block(const RasterTri& t, const Edge (&e)[3], int tx0, int xlo, int xhi,
                                               int ylo, int yhi, const SampleOffsets& so, Visit&& visit) {
    const int spp = so.count();
    const int ebeg = (xlo - tx0) * spp, eend = (xhi - tx0 + 1) * spp;
    // Vectors start at the first entry (any multiple of spp) where every vector sees the same
    // sample pattern, else at a multiple of eight; gend: the end of the last vector.
    const int g0 = so.uniform() ? ebeg : ebeg & ~(simd::kLanes - 1);
    const int gend = g0 + ((eend - g0 + simd::kLanes - 1) & ~(simd::kLanes - 1));
    // The box of every lane's sample position (lanes past eend included).
    const std::int64_t X0 = static_cast<std::int64_t>(tx0 + so.pixel(g0)) * kSub + so.min_x;
    const std::int64_t X1 = static_cast<std::int64_t>(tx0 + so.pixel(gend - 1)) * kSub + so.max_x;
    const std::int64_t Y0 = static_cast<std::int64_t>(ylo) * kSub + so.min_y;
    const std::int64_t Y1 = static_cast<std::int64_t>(yhi) * kSub + so.max_y;
    bool full = !kSmall, fits = true;
    for (const Edge& k : e) {
        if constexpr (kSmall) break;
        const std::int64_t at = k.a * X0 + k.b * Y0 + k.c, da = k.a * (X1 - X0), db = k.b * (Y1 - Y0);
        const std::int64_t lo = at + std::min<std::int64_t>(da, 0) + std::min<std::int64_t>(db, 0);
        const std::int64_t hi = at + std::max<std::int64_t>(da, 0) + std::max<std::int64_t>(db, 0);
        if (hi < 0) return; // outside this edge everywhere in the block
        full &= lo >= 0;
        fits &= lo >= INT32_MIN && hi <= INT32_MAX;
    }
    const f32x8 inv_area = simd::splat(t.inv_area);
    const std::int32_t* lx = so.lane_x.data();
    const std::int32_t* ly = so.lane_y.data();
    // The vector of row py from entry e0 in 32-bit lanes, its edge values E mod 2^32 in w0, w1,
    // w2: its lanes inside the row's range and all three edges (unless the block is inside them
    // all) go to the visitor. Shared by the loops below.
    const auto test_and_visit = [&](int py, int e0, u32x8 w0, u32x8 w1, u32x8 w2) __attribute__((always_inline)) {
        const i32x8 idx = lane_index() + e0;
        i32x8 mask = (idx >= ebeg) & (idx < eend);
        const i32x8 e1 = __builtin_convertvector(w1, i32x8), e2 = __builtin_convertvector(w2, i32x8);
        // A vector that covers nothing still goes to the visitor, whose blends then keep every
        // lane: on a mesh of a few pixels per triangle that is rare, and a branch on it is
        // mispredicted often (1-2% of a raster-1m frame).
        if (!full) mask &= (__builtin_convertvector(w0, i32x8) | e1 | e2) >= 0;
        visit(py, e0, mask, __builtin_convertvector(e1, f32x8) * inv_area,
              __builtin_convertvector(e2, f32x8) * inv_area);
    };
    if (fits && so.uniform()) {
        // The lanes' positions are lane 0's pixel corner plus the first vector's offsets, so E
        // is a per-triangle vector of lane offsets plus one scalar per vector: no multiplies in
        // the loop. Modulo 2^32, as below. (A loop of its own: folding it into the general loop
        // below, even as a compile-time case, made a raster-1m Gouraud frame 4-10% slower.)
        const int px_step = simd::kLanes >> so.shift; // pixels from one vector of a row to the next
        u32x8 lanes[3];
        std::uint32_t row[3], step[3]; // E at (tx0 + g0 / spp, py) in 1/256 pixels; its change per vector
        const u32x8 x = __builtin_convertvector(simd::load(lx), u32x8);
        const u32x8 y = __builtin_convertvector(simd::load(ly), u32x8);
        for (int k = 0; k < 3; ++k) {
            const auto a = static_cast<std::uint32_t>(e[k].a), b = static_cast<std::uint32_t>(e[k].b);
            lanes[k] = a * x + b * y;
            row[k] = static_cast<std::uint32_t>(e[k].a * (static_cast<std::int64_t>(tx0 + so.pixel(g0)) * kSub) +
                                                e[k].b * (static_cast<std::int64_t>(ylo) * kSub) + e[k].c);
            step[k] = a * static_cast<std::uint32_t>(px_step * kSub);
        }
        std::uint32_t down[3]; // E's change from one row to the next
        for (int k = 0; k < 3; ++k) down[k] = static_cast<std::uint32_t>(e[k].b * kSub);
        if (eend - g0 <= simd::kLanes) { // one vector a row (most small triangles): no inner loop to leave
            for (int py = ylo; py <= yhi; ++py) {
                test_and_visit(py, g0, lanes[0] + row[0], lanes[1] + row[1], lanes[2] + row[2]);
                for (int k = 0; k < 3; ++k) row[k] += down[k];
            }
            return;
        }
        for (int py = ylo; py <= yhi; ++py) {
            std::uint32_t at[3] = {row[0], row[1], row[2]};
            for (int e0 = g0; e0 < eend; e0 += simd::kLanes) {
                test_and_visit(py, e0, lanes[0] + at[0], lanes[1] + at[1], lanes[2] + at[2]);
                for (int k = 0; k < 3; ++k) at[k] += step[k];
            }
            for (int k = 0; k < 3; ++k) row[k] += down[k];
        }
        return;
    }
    if (fits) {
        u32x8 a[3], b[3];
        std::uint32_t row[3]; // E at (tile x0, py) in 1/256 pixels, modulo 2^32
        for (int k = 0; k < 3; ++k) {
            a[k] = __builtin_convertvector(simd::splat_i(static_cast<std::int32_t>(e[k].a)), u32x8);
            b[k] = __builtin_convertvector(simd::splat_i(static_cast<std::int32_t>(e[k].b)), u32x8);
            row[k] = static_cast<std::uint32_t>(e[k].a * (static_cast<std::int64_t>(tx0) * kSub) +
                                                e[k].b * (static_cast<std::int64_t>(ylo) * kSub) + e[k].c);
        }
        for (int py = ylo; py <= yhi; ++py) {
            for (int e0 = g0; e0 < eend; e0 += simd::kLanes) {
                const u32x8 x = __builtin_convertvector(simd::load(lx + e0), u32x8);
                const u32x8 y = __builtin_convertvector(simd::load(ly + e0), u32x8);
                test_and_visit(py, e0, row[0] + a[0] * x + b[0] * y, row[1] + a[1] * x + b[1] * y,
                               row[2] + a[2] * x + b[2] * y);
            }
            for (int k = 0; k < 3; ++k) row[k] += static_cast<std::uint32_t>(e[k].b * kSub);
        }
        return;
    }
    // 64-bit lanes, one at a time: the definition itself.
    for (int py = ylo; py <= yhi; ++py)
        for (int e0 = g0; e0 < eend; e0 += simd::kLanes) {
            i32x8 mask{};
            f32x8 l1{}, l2{};
            for (int l = 0; l < simd::kLanes; ++l) {
                const int en = e0 + l;
                if (en < ebeg || en >= eend) continue;
                const std::int64_t sx = static_cast<std::int64_t>(tx0) * kSub + lx[en];
                const std::int64_t sy = static_cast<std::int64_t>(py) * kSub + ly[en];
                const std::int64_t w0 = e[0].a * sx + e[0].b * sy + e[0].c;
                const std::int64_t w1 = e[1].a * sx + e[1].b * sy + e[1].c;
                const std::int64_t w2 = e[2].a * sx + e[2].b * sy + e[2].c;
                if ((w0 | w1 | w2) < 0) continue;
                mask[l] = -1;
                l1[l] = static_cast<float>(w1) * t.inv_area;
                l2[l] = static_cast<float>(w2) * t.inv_area;
            }
            if (simd::any(mask)) visit(py, e0, mask, l1, l2); // (the rare path: a test costs nothing here)
        }
}

// Every sample of `t` inside the tile [tx0, tx1) x [ty0, ty1) (tx0, ty0 multiples of 8), block
// by block; see cover_block for the visitor.
template <class Visit>
[[gnu::always_inline]] inline void cover_tile(const RasterTri& t, int tx0, int ty0, int tx1, int ty1,
                                              const SampleOffsets& so, Visit&& visit) {
    const int bx0 = std::max<int>(tx0, t.px0), bx1 = std::min<int>(tx1 - 1, t.px1);
    const int by0 = std::max<int>(ty0, t.py0), by1 = std::min<int>(ty1 - 1, t.py1);
    if (bx0 > bx1 || by0 > by1) return;
    const Edge e[3] = {make_edge(t.x[1], t.y[1], t.x[2], t.y[2]), make_edge(t.x[2], t.y[2], t.x[0], t.y[0]),
                       make_edge(t.x[0], t.y[0], t.x[1], t.y[1])};
    // A small triangle is one block, known to fit 32 bits: its lanes lie within 8 pixels of its
    // bounding box of W, H <= 16 pixels, so |E| <= H (W + 8 px) + W (H + 1 px) + 1 < 2^26.
    if (t.small) return cover_block<true>(t, e, tx0, bx0, bx1, by0, by1, so, visit);
    constexpr int kBlock = 8;
    for (int y = by0; y <= by1; y = (y | (kBlock - 1)) + 1) {
        const int yhi = std::min(by1, y | (kBlock - 1));
        for (int x = bx0; x <= bx1; x = (x | (kBlock - 1)) + 1)
            cover_block<false>(t, e, tx0, x, std::min(bx1, x | (kBlock - 1)), y, yhi, so, visit);
    }
}

struct ClipVert {
    Vec4 p;
    Vec3 b; // barycentrics with respect to the source triangle
};

// The signed distance of the clip-space point (x, y, z, w) to clip plane k: near, far, then the
// guard band's left, right, bottom, top (gx, gy in clip units); one point or eight.
template <class F> [[gnu::always_inline]] inline F plane_distance(F x, F y, F z, F w, int k, float gx, float gy) {
    switch (k) {
    case 0:
        return z + w; // near
    case 1:
        return w - z; // far
    case 2:
        return x + gx * w;
    case 3:
        return gx * w - x;
    case 4:
        return y + gy * w;
    default:
        return gy * w - y;
    }
}
float plane_distance(const Vec4& p, int k, float gx, float gy) { return plane_distance(p.x, p.y, p.z, p.w, k, gx, gy); }

// Bit k set where the point is outside plane k.
template <class F> [[gnu::always_inline]] inline auto outcode(F x, F y, F z, F w, float gx, float gy) {
    using Code = decltype(fast::bits(x)); // std::int32_t or i32x8
    Code code{};
    for (int k = 0; k < 6; ++k)
        code |= fast::select(plane_distance(x, y, z, w, k, gx, gy) < 0.0f, Code{} + (1 << k), Code{});
    return code;
}

// Sutherland-Hodgman against the planes in `mask`, in homogeneous clip space (Blinn & Newell
// 1978, "Clipping using homogeneous coordinates"). Returns the vertex count (<= 9).
int clip_polygon(ClipVert (&poly)[9], int n, int mask, float gx, float gy) {
    ClipVert tmp[9];
    for (int k = 0; k < 6 && n > 0; ++k) {
        if (!(mask & (1 << k))) continue;
        int m = 0;
        for (int i = 0; i < n; ++i) {
            const ClipVert& a = poly[i];
            const ClipVert& b = poly[(i + 1) % n];
            const float da = plane_distance(a.p, k, gx, gy), db = plane_distance(b.p, k, gx, gy);
            if (da >= 0) tmp[m++] = a;
            if ((da >= 0) != (db >= 0)) {
                const float t = da / (da - db);
                tmp[m++] = {{a.p.x + t * (b.p.x - a.p.x), a.p.y + t * (b.p.y - a.p.y), a.p.z + t * (b.p.z - a.p.z),
                             a.p.w + t * (b.p.w - a.p.w)},
                            lerp(a.b, b.b, t)};
            }
        }
        n = m;
        std::copy(tmp, tmp + n, poly);
    }
    return n;
}

// A run of up to kChunk consecutive triangles of one object.
struct Chunk {
    explicit Chunk(std::pmr::memory_resource* arena) : tris(arena) {}
    std::uint32_t object = 0, first = 0, end = 0; // object and its local triangle range
    std::pmr::vector<RasterTri> tris;             // from the State's huge-page arena
    std::vector<std::array<Vec3, 3>> clip_bary;
    std::vector<std::uint32_t> tile_counts;
};

// The perspective-correct barycentrics, in the source triangle, of the samples whose screen-space
// barycentrics of raster vertices 1 and 2 are l1, l2 (one sample for float, eight for f32x8,
// with the same float operations in the same order). Always inlined: a kernel's AVX2 clone and
// an out-of-line baseline copy would pass the eight-lane vectors differently.
template <class F>
[[gnu::always_inline]] inline kernel::V3<F> source_barycentrics(const Chunk& chunk, const RasterTri& t, F l1, F l2) {
    const F q0 = (1.0f - l1 - l2) * t.inv_w[0], q1 = l1 * t.inv_w[1], q2 = l2 * t.inv_w[2];
    const F qs = 1.0f / (q0 + q1 + q2);
    kernel::V3<F> b{q0 * qs, q1 * qs, q2 * qs};
    if (t.clip != kNone) {
        const auto& cb = chunk.clip_bary[t.clip];
        b = {cb[0].x * b.x + cb[1].x * b.y + cb[2].x * b.z, cb[0].y * b.x + cb[1].y * b.y + cb[2].y * b.z,
             cb[0].z * b.x + cb[1].z * b.y + cb[2].z * b.z};
    } else if (t.swapped) {
        std::swap(b.y, b.z);
    }
    return b;
}
Vec3 source_barycentrics(const Chunk& chunk, const RasterTri& t, float l1, float l2) {
    const kernel::V3<float> b = source_barycentrics<float>(chunk, t, l1, l2);
    return {b.x, b.y, b.z};
}

// The screen position (fixed point), depth and 1/w of clip-space points, one or eight.
template <class F, class I>
[[gnu::always_inline]] inline void to_screen(F x, F y, F z, F w, int width, int height, I& sx, I& sy, F& depth,
                                             F& inv_w) {
    inv_w = 1.0f / w;
    sx = snap((x * inv_w * 0.5f + 0.5f) * static_cast<float>(width));
    sy = snap((0.5f - y * inv_w * 0.5f) * static_cast<float>(height));
    depth = z * inv_w * 0.5f + 0.5f;
}
ScreenVert to_screen(const Vec4& p, int width, int height) {
    ScreenVert v;
    to_screen(p.x, p.y, p.z, p.w, width, height, v.x, v.y, v.depth, v.inv_w);
    return v;
}

// ---- the vertex stage's kernel: eight vertices of one object at a time ----------------------
struct VertexJob {
    const Vec3 *positions, *normals; // the object's, [begin, end)
    std::uint32_t begin, end;
    const Mat4 *world_from_object, *normal_from_object, *clip_from_world;
    Vec3 *position, *normal; // out, indexed as the object's vertices (the caller offsets them)
    ScreenVert* screen;      // with the outcode of a vertex outside a plane (ScreenVert)
    float gx, gy;
    int width, height;
};

using V3x8 = kernel::V3<f32x8>;
static_assert(sizeof(Vec3) == 3 * sizeof(float) && std::is_standard_layout_v<Vec3>,
              "vertex_kernel reads and writes eight Vec3s as 24 floats");

SHADE_SIMD_KERNEL void vertex_kernel(const VertexJob* job) {
    const Mat4 &wfo = *job->world_from_object, &nfo = *job->normal_from_object, &cfw = *job->clip_from_world;
    for (std::uint32_t first = job->begin; first < job->end; first += simd::kLanes) {
        const int n = static_cast<int>(std::min<std::uint32_t>(simd::kLanes, job->end - first));
        const bool full = n == simd::kLanes;
        V3x8 po{}, no{};
        if (full) { // eight Vec3s, 24 floats, de-interleaved in registers
            const auto lanes = [&](const Vec3* v, V3x8& o) __attribute__((always_inline)) {
                const auto* bytes = reinterpret_cast<const unsigned char*>(v + first);
                f32x8 a[3], c[3];
                for (int k = 0; k < 3; ++k) std::memcpy(&a[k], bytes + k * sizeof(f32x8), sizeof(f32x8));
                simd::deinterleave3(a[0], a[1], a[2], c);
                o = {c[0], c[1], c[2]};
            };
            lanes(job->positions, po);
            lanes(job->normals, no);
        } else {
            for (int l = 0; l < n; ++l) {
                const Vec3 &a = job->positions[first + l], &b = job->normals[first + l];
                po.x[l] = a.x, po.y[l] = a.y, po.z[l] = a.z;
                no.x[l] = b.x, no.y[l] = b.y, no.z[l] = b.z;
            }
        }
        // transform_point, normalize(transform_vector(...)) and transform_homogeneous, in lanes.
        const V3x8 p = kernel::transform_point(wfo, po);
        const V3x8 nw = kernel::normalize(kernel::transform_vector(nfo, no));
        f32x8 c[4];
        kernel::transform_homogeneous(cfw, p, c);
        const f32x8 cx = c[0], cy = c[1], cz = c[2], cw = c[3];
        const i32x8 code = outcode(cx, cy, cz, cw, job->gx, job->gy);
        // Screen positions only of the vertices inside every plane (the others would overflow
        // the conversion to fixed point: they take (0, 0, 0, 1), then kOutside and their outcode).
        const i32x8 inside = code == 0;
        i32x8 sx, sy;
        f32x8 depth, inv_w;
        to_screen(simd::select(inside, cx, f32x8{}), simd::select(inside, cy, f32x8{}),
                  simd::select(inside, cz, f32x8{}), simd::select(inside, cw, simd::splat(1.0f)), job->width,
                  job->height, sx, sy, depth, inv_w);
        sx = simd::select(inside, sx, simd::splat_i(kOutside));
        sy = simd::select(inside, sy, code);
        if (full) { // interleaved and transposed in registers
            const auto put = [&](const V3x8& v, Vec3* out) __attribute__((always_inline)) {
                f32x8 xyz[3];
                simd::interleave3(v.x, v.y, v.z, xyz);
                auto* bytes = reinterpret_cast<unsigned char*>(out + first);
                for (int k = 0; k < 3; ++k) std::memcpy(bytes + k * sizeof(f32x8), &xyz[k], sizeof(f32x8));
            };
            put(p, job->position);
            put(nw, job->normal);
            const i32x8 fields[4] = {sx, sy, reinterpret_cast<i32x8>(depth), reinterpret_cast<i32x8>(inv_w)};
            simd::i32x4 q[simd::kLanes];
            simd::transpose_4x8(fields, q);
            for (int l = 0; l < simd::kLanes; ++l) std::memcpy(job->screen + first + l, &q[l], sizeof q[l]);
            continue;
        }
        for (int l = 0; l < n; ++l) {
            const std::uint32_t i = first + l;
            job->position[i] = {p.x[l], p.y[l], p.z[l]};
            job->normal[i] = {nw.x[l], nw.y[l], nw.z[l]};
            job->screen[i] = {sx[l], sy[l], depth[l], inv_w[l]};
        }
    }
}

// ---- setup's first step: facing and trivial rejection, eight triangles at a time -------------
struct CullJob {
    const std::uint32_t* indices; // the object's, three per triangle
    std::uint32_t first, end;     // its triangles [first, end)
    std::uint32_t vb, pb;         // its first vertex and triangle, numbered over all objects
    const Vec3* position;
    const Vec2* uv; // null without texture coordinates
    Viewer viewer;
    bool cull_back;
    const ScreenVert* screen; // its vertices' (with the outcodes: ScreenVert)
    const SampleOffsets* so;
    int width, height, tiles_x;
    // Out: the kept triangles that need no clipping, set up, in `tris`, with
    // the count of every tile their boxes touch in `tile_counts` and, where `used` is not null,
    // their vertices marked in it.
    std::pmr::vector<RasterTri>* tris;
    std::uint32_t* tile_counts;
    std::uint8_t* used;
    // The clipped ones go in order to clip(clip_ctx, local triangle, back-facing); where `face`
    // is not null, every one set up here to face(face_ctx, local triangle, back-facing), after it
    // (flat shading's face colours).
    void (*clip)(void* ctx, std::uint32_t local, bool back);
    void* clip_ctx;
    void (*face)(void* ctx, std::uint32_t local, bool back);
    void* face_ctx;
};

// The facing of eight unclipped triangles from their snapped screen area (area2's value, exact in
// doubles: inside the guard band the coordinates stay below 2^24 in 1/256 pixels, so the products
// below 2^50): `back` is -1 where the area is positive, the triangle facing away (screen y runs
// down, so a triangle the viewer sees counter-clockwise has a negative area), and `abs_area` its
// magnitude rounded to float (as the int64 value converts; 0 only for a zero area).
[[gnu::always_inline]] inline void screen_facing(const i32x8 (&x)[3], const i32x8 (&y)[3], i32x8& back,
                                                 f32x8& abs_area) {
    using i32x4 = simd::i32x4;
    using f64x4 = simd::f64x4;
    const i32x8 dx1 = x[1] - x[0], dy1 = y[1] - y[0], dx2 = x[2] - x[0], dy2 = y[2] - y[0];
    const auto half = [](i32x8 v, int h) __attribute__((always_inline)) {
        const i32x4 q = h ? __builtin_shufflevector(v, v, 4, 5, 6, 7) : __builtin_shufflevector(v, v, 0, 1, 2, 3);
        return __builtin_convertvector(q, f64x4);
    };
    i32x4 pos[2];
    simd::f32x4 mag[2];
    for (int h = 0; h < 2; ++h) {
        const f64x4 area = half(dx1, h) * half(dy2, h) - half(dy1, h) * half(dx2, h);
        pos[h] = __builtin_convertvector(area > 0.0, i32x4);
        mag[h] = __builtin_convertvector(area < 0.0 ? -area : area, simd::f32x4);
    }
    back = __builtin_shufflevector(pos[0], pos[1], 0, 1, 2, 3, 4, 5, 6, 7);
    abs_area = __builtin_shufflevector(mag[0], mag[1], 0, 1, 2, 3, 4, 5, 6, 7);
}

// The vertices of the eight triangles from `base` on (vi, numbered over all objects), the OR and
// the AND of their outcodes, and their screen vertices' fields, lane by triangle: the indices
// de-interleaved and each vertex's 16-byte ScreenVert transposed in registers, not built lane
// by lane (whose scalar stores a vector load cannot forward from).
[[gnu::always_inline]] inline void gather_group(const CullJob* job, std::uint32_t base, i32x8 (&vi)[3], i32x8& o_any,
                                                i32x8& o_all, i32x8 (&sx)[3], i32x8 (&sy)[3], f32x8 (&sd)[3],
                                                f32x8 (&sw)[3]) {
    const auto* t = reinterpret_cast<const std::int32_t*>(job->indices + 3 * base);
    simd::deinterleave3(simd::load(t), simd::load(t + 8), simd::load(t + 16), vi);
    alignas(32) std::int32_t idx[3][simd::kLanes];
    for (int k = 0; k < 3; ++k) {
        vi[k] += static_cast<std::int32_t>(job->vb);
        simd::store(idx[k], vi[k]);
    }
    for (int k = 0; k < 3; ++k) {
        simd::i32x4 q[simd::kLanes];
        for (int l = 0; l < simd::kLanes; ++l) std::memcpy(&q[l], job->screen + idx[k][l], sizeof q[l]);
        i32x8 f[4];
        simd::transpose_4x8(q, f);
        sx[k] = f[0], sy[k] = f[1], sd[k] = reinterpret_cast<f32x8>(f[2]), sw[k] = reinterpret_cast<f32x8>(f[3]);
    }
    i32x8 o[3];
    for (int k = 0; k < 3; ++k) o[k] = simd::select(sx[k] == kOutside, sy[k], i32x8{});
    o_any = o[0] | o[1] | o[2], o_all = o[0] & o[1] & o[2];
}

// The triangles of a job that setup goes on with: not wholly outside one clip plane, of non-zero
// area, facing the viewer unless back faces are drawn, and, unless they need clipping, with a
// pixel whose samples can be inside (pixel_box). Those that need no clipping are set up here into
// `tris` (with their tile counts, used vertices and, through `face`, flat colours); the others go
// to `clip`, in submission order. The facing and the area of a triangle that needs no clipping
// are those of its snapped screen positions (screen_facing), as in OpenGL and Direct3D; a
// triangle to be clipped faces the viewer when its geometric normal points towards the eye
// (cross(p1 - p0, p2 - p0) and its dot with the view vector, one triangle at a time: they are few).
SHADE_SIMD_KERNEL void cull_kernel(const CullJob* job) {
    const Viewer& v = job->viewer;
    for (std::uint32_t base = job->first; base < job->end; base += simd::kLanes) {
        const int n = static_cast<int>(std::min<std::uint32_t>(simd::kLanes, job->end - base));
        i32x8 o_any{}, o_all{}, sx[3]{}, sy[3]{}, vi[3]{};
        f32x8 sd[3]{}, sw[3]{};
        // (No screen positions where an outcode is not 0: those lanes are clipped instead, and
        // zeroed below.)
        if (n == simd::kLanes) {
            gather_group(job, base, vi, o_any, o_all, sx, sy, sd, sw);
        } else {
            for (int l = 0; l < n; ++l) {
                const std::uint32_t* t = job->indices + 3 * (base + l);
                for (int k = 0; k < 3; ++k) vi[k][l] = static_cast<std::int32_t>(job->vb + t[k]);
                const int o0 = outcode_of(job->screen[vi[0][l]]), o1 = outcode_of(job->screen[vi[1][l]]),
                          o2 = outcode_of(job->screen[vi[2][l]]);
                o_any[l] = o0 | o1 | o2, o_all[l] = o0 & o1 & o2;
                for (int k = 0; k < 3; ++k) {
                    const ScreenVert& sk = job->screen[vi[k][l]];
                    sx[k][l] = sk.x, sy[k][l] = sk.y, sd[k][l] = sk.depth, sw[k][l] = sk.inv_w;
                }
            }
        }
        const i32x8 clipped = o_any != 0;
        for (int k = 0; k < 3; ++k)
            sx[k] = simd::select(clipped, i32x8{}, sx[k]), sy[k] = simd::select(clipped, i32x8{}, sy[k]);
        i32x8 back;
        f32x8 abs_area;
        screen_facing(sx, sy, back, abs_area);
        i32x8 keep = (o_all == 0) & (clipped | (abs_area != 0.0f));
        if (simd::any(clipped)) // (rare)
            for (int l = 0; l < n; ++l) {
                if (!(clipped[l] & keep[l])) continue;
                const std::uint32_t* t = job->indices + 3 * (base + l);
                const Vec3 &a = job->position[job->vb + t[0]], &b = job->position[job->vb + t[1]],
                           &c = job->position[job->vb + t[2]];
                const Vec3 ng = cross(b - a, c - a);
                keep[l] = dot(ng, ng) > 0 ? -1 : 0;
                back[l] = dot(ng, v.perspective ? v.eye - a : v.to_viewer) < 0 ? -1 : 0;
            }
        if (job->cull_back) keep &= ~back;
        const PixelBox<i32x8> box = pixel_box(sx, sy, job->width, job->height, *job->so);
        keep &= clipped | ~box.empty;
        if (!simd::any(keep)) continue;
        // The setup of the kept triangles that need no clipping, as orient and emit do it for a piece:
        // raster vertices 1 and 2 exchanged where the area is negative (where the triangle faces
        // the viewer), 1 / |area| (the float of the exact area), the share of the uv area.
        const i32x8 swapped = ~back;
        const f32x8 inv_area = 1.0f / abs_area;
        f32x8 uv_per_pixel{};
        if (job->uv) {
            f32x8 u[3]{}, w[3]{};
            for (int l = 0; l < n; ++l)
                for (int k = 0; k < 3; ++k) u[k][l] = job->uv[vi[k][l]].x, w[k][l] = job->uv[vi[k][l]].y;
            const f32x8 uv_area = 0.5f * simd::abs(cross2(u[0], w[0], u[1], w[1], u[2], w[2]));
            uv_per_pixel = uv_area * inv_area * (2.0f * kSub * kSub);
        }
        const i32x8 rx[3] = {sx[0], simd::select(swapped, sx[2], sx[1]), simd::select(swapped, sx[1], sx[2])};
        const i32x8 ry[3] = {sy[0], simd::select(swapped, sy[2], sy[1]), simd::select(swapped, sy[1], sy[2])};
        const f32x8 rd[3] = {sd[0], simd::select(swapped, sd[2], sd[1]), simd::select(swapped, sd[1], sd[2])};
        const f32x8 rw[3] = {sw[0], simd::select(swapped, sw[2], sw[1]), simd::select(swapped, sw[1], sw[2])};
        for (int l = 0; l < n; ++l) {
            if (!keep[l]) continue;
            if (clipped[l]) {
                job->clip(job->clip_ctx, base + l, back[l] != 0);
                continue;
            }
            const Box b{static_cast<std::int16_t>(box.px0[l]), static_cast<std::int16_t>(box.py0[l]),
                        static_cast<std::int16_t>(box.px1[l]), static_cast<std::int16_t>(box.py1[l]),
                        box.small[l] != 0};
            auto& tris = *job->tris;
            // (A chunk that keeps more than its first reservation grows at most to its triangle
            // count: doubling past it would leave a dead block in the arena for nothing.)
            if (tris.size() == tris.capacity())
                tris.reserve(std::max<std::size_t>(tris.size() + 1,
                                                   std::min<std::size_t>(2 * tris.capacity(), job->end - job->first)));
            if (tris.size() + 4 < tris.capacity()) __builtin_prefetch(tris.data() + tris.size() + 4, 1);
            RasterTri& t = tris.emplace_back(); // every field set below, in place
            for (int k = 0; k < 3; ++k)
                t.x[k] = rx[k][l], t.y[k] = ry[k][l], t.depth[k] = rd[k][l], t.inv_w[k] = rw[k][l];
            t.swapped = swapped[l] != 0;
            t.inv_area = inv_area[l];
            t.small = b.small;
            t.px0 = b.px0, t.px1 = b.px1, t.py0 = b.py0, t.py1 = b.py1;
            for (int k = 0; k < 3; ++k) t.v[k] = vi[k][l];
            t.prim = job->pb + base + l;
            t.back = back[l] != 0;
            t.clip = kNone;
            t.uv_per_pixel = uv_per_pixel[l];
            for_tiles(b, job->tiles_x, [&](int tile) { ++job->tile_counts[tile]; });
            if (job->used) // (chunks share vertices: the same byte may be set from two threads)
                for (int k = 0; k < 3; ++k)
                    std::atomic_ref<std::uint8_t>(job->used[vi[k][l]]).store(1, std::memory_order_relaxed);
            if (job->face) job->face(job->face_ctx, base + l, back[l] != 0);
        }
    }
}

// Screen-space setup into `chunk` of a piece of a clipped triangle (cull_kernel sets up the others
// itself), with its bounds (bound: it covers a sample): `piece` holds its vertices' barycentrics
// in the source triangle.
void emit(Chunk& chunk, const ScreenVert (&sv)[3], const ClipVert (&piece)[3], std::uint32_t prim,
          const std::uint32_t (&vi)[3], bool back, float uv_area, const Box& box, std::int64_t area) {
    RasterTri& t = chunk.tris.emplace_back(); // every field set below, in place
    orient(sv, box, area, t);
    for (int k = 0; k < 3; ++k) t.v[k] = vi[k];
    t.prim = prim;
    t.back = back;
    // This piece's share of the source triangle's uv area, over its screen area in pixels.
    const ClipVert* v = piece;
    const float share = std::abs(cross2(v[0].b.y, v[0].b.z, v[1].b.y, v[1].b.z, v[2].b.y, v[2].b.z));
    t.uv_per_pixel = uv_area * share * t.inv_area * (2.0f * kSub * kSub);
    t.clip = static_cast<std::uint32_t>(chunk.clip_bary.size());
    std::array<Vec3, 3> b{v[0].b, v[1].b, v[2].b};
    if (t.swapped) std::swap(b[1], b[2]);
    chunk.clip_bary.push_back(b);
}

// What the shading stage does with a vector of eight samples of a tile (classify_vectors): nothing
// (all done, or black for resolve), the batch kernel over all eight (one material), or lane by
// lane (Frame::shade_mixed).
enum class VectorWork : std::uint8_t { none, batch, mixed };

// Flattened scene: all objects' vertices and triangles in world space.
struct VertexData {
    detail::HugeVector<ScreenVert> screen; // once per vertex; the outcode where outside a clip plane (ScreenVert)
    detail::HugeVector<Vec3> position, normal;
    detail::HugeVector<Vec2> uv;      // (0, 0) for meshes without texture coordinates
    detail::HugeVector<Vec4> tangent; // world tangent and bitangent sign (zero without texture coordinates)
    detail::HugeVector<Rgb> color_front, color_back; // Gouraud (and OpenGL flat) vertex colours
    std::vector<std::uint8_t> used;                  // Gouraud: a triangle that setup kept uses the vertex
};

} // namespace

std::vector<Vec2> sample_pattern(int spp) {
    spp = std::clamp(spp, 1, 256);
    std::vector<Vec2> s;
    const int k = static_cast<int>(std::lround(std::sqrt(static_cast<double>(spp))));
    if (k * k == spp) {
        for (int j = 0; j < k; ++j)
            for (int i = 0; i < k; ++i) s.push_back({(i + 0.5f) / k, (j + 0.5f) / k});
    } else {
        for (int i = 0; i < spp; ++i) {
            // Hammersley: x stratified, y the base-2 radical inverse, both shifted to cell centres.
            std::uint32_t bits = static_cast<std::uint32_t>(i), rev = 0;
            for (int b = 0; b < 32; ++b) rev = (rev << 1) | ((bits >> b) & 1u);
            const float y = static_cast<float>(rev) * 0x1p-32f + 0.5f / spp;
            s.push_back({(i + 0.5f) / spp, y - std::floor(y)});
        }
    }
    return s;
}

namespace {
// The counting of coverage_counts over one tile, as a kernel like the renderer's visibility.
SHADE_SIMD_KERNEL void count_tile(const RasterTri* t, const int* rect, const SampleOffsets* so, int width,
                                  int* counts) {
    const int spp = so->count();
    cover_tile(
        *t, rect[0], rect[1], rect[2], rect[3],
        *so, [&](int py, int e0, i32x8 mask, f32x8, f32x8) __attribute__((always_inline)) {
            for (int l = 0; l < simd::kLanes; ++l)
                if (mask[l]) {
                    const int px = rect[0] + (e0 + l) / spp, s = (e0 + l) % spp;
                    ++counts[(static_cast<std::size_t>(py) * width + px) * spp + s];
                }
        });
}
} // namespace

std::vector<int> coverage_counts(std::span<const std::array<Vec2, 3>> triangles, int width, int height, int spp) {
    const SampleOffsets so(spp);
    std::vector<int> counts(static_cast<std::size_t>(width) * height * so.count(), 0);
    for (const auto& tri : triangles) {
        ScreenVert sv[3];
        for (int k = 0; k < 3; ++k) sv[k] = {snap(tri[k].x), snap(tri[k].y), 0, 1};
        Box b;
        std::int64_t area;
        if (!bound(sv, width, height, so, b, area)) continue;
        RasterTri t; // (only the fields orient sets are read here)
        orient(sv, b, area, t);
        // Tile by tile, as the renderer.
        for (int ty = t.py0 / kTile; ty <= t.py1 / kTile; ++ty)
            for (int tx = t.px0 / kTile; tx <= t.px1 / kTile; ++tx) {
                const int rect[4] = {tx * kTile, ty * kTile, std::min(width, (tx + 1) * kTile),
                                     std::min(height, (ty + 1) * kTile)};
                count_tile(&t, rect, &so, width, counts.data());
            }
    }
    return counts;
}

// Buffers a Rasterizer keeps from frame to frame: vectors are cleared or resized, never freed,
// so a frame like the previous one allocates nothing.
struct Rasterizer::State {
    VertexData vd;
    std::vector<std::uint32_t> vbase, pbase; // first vertex and triangle of each object
    detail::HugePageArena arena_tris;        // the chunks' triangles (declared first: it outlives them)
    std::vector<Chunk> chunks;
    std::size_t nchunks = 0; // chunks in use this frame (the vector keeps the others' buffers)
    detail::HugeVector<Rgb> flat_color;
    std::vector<std::uint32_t> offset, tile_begin;
    detail::HugeVector<std::uint32_t> bins;
    // One thread's tile buffers, per sample (`stride` entries per plane, padded so that any vector
    // of eight that starts at a sample stays inside): the nearest depth and visible triangle, what
    // the shading stage does (`tag`, below), and what the visibility stage interpolated for it.
    struct Tile {
        std::size_t stride = 0;
        std::vector<float> depth;
        std::vector<std::uint32_t> visible; // meaningful where the tag is kScalar
        std::vector<std::int32_t> tag;  // a material index (batch-shaded from `attr`), or one of kScalar...kBackground
        std::vector<std::int32_t> back; // batch-shaded: -1 where seen from behind (written only where the material's
                                        // emission depends on the side)
        std::vector<float> attr;        // batch-shaded: 6 planes, world position x, y, z and normal x, y, z
        std::vector<float> rgb;         // 3 planes: the sample's radiance
        std::vector<VectorWork> work;   // the shading stage's, per vector of eight samples
        float* plane(std::vector<float>& v, int k) { return v.data() + k * stride; }
        // The batch kernel's inputs for samples from i on (eight per vector of a run), its
        // radiance into r, g, b.
        ShadeLanes lanes(std::size_t i, float* r, float* g, float* b) const {
            const float* a = attr.data() + i;
            return {a, a + stride, a + 2 * stride, a + 3 * stride, a + 4 * stride, a + 5 * stride, back.data() + i, r,
                    g, b};
        }
    };
    tbb::enumerable_thread_specific<Tile> tiles;
    BatchShader batch;                   // the shading stage's lights, flattened per frame
    std::vector<std::uint8_t> batchable; // per material: shaded by the batch kernel
    Film film;
    // The arena of the last frame, kept for the next one of the same thread count (a new arena
    // each frame starts and parks its workers again).
    std::unique_ptr<tbb::task_arena> arena;
    int arena_threads = -1;
};

namespace {

// One frame: the scene, the options and what follows from them, and the stages of the pipeline
// as functions over the Rasterizer's buffers.
class Frame {
  public:
    Frame(const Scene& scene, const RenderOptions& opt, Rasterizer::State& st)
        : scene_(scene), opt_(opt), st_(st), vd_(st.vd), width_(opt.width), height_(opt.height), so_(opt.spp),
          spp_(so_.count()),
          cam_(camera_matrices(scene, width_, height_)), viewer_{scene.camera.type == Camera::Type::perspective,
                                                                 scene.camera.position, -cam_.forward},
          env_{scene.ambient, scene.lights, opt.lighting, opt.math}, batch_(st.batch), batchable_(st.batchable),
          env_lighting_(lights_surfaces(scene.environment) ? std::optional<EnvironmentLighting>(scene.environment)
                                                           : std::nullopt),
          need_vertex_colors_(opt.shading == ShadingFrequency::gouraud ||
                              (opt.shading == ShadingFrequency::flat && opt.lighting == LightingEquation::opengl)),
          // Back faces are never drawn when culled, so their vertex colours are never needed.
          need_back_colors_(need_vertex_colors_ && opt.cull != CullMode::back),
          background_(has_environment(scene.environment)), gx_(kGuardPixels / (0.5f * static_cast<float>(width_))),
          gy_(kGuardPixels / (0.5f * static_cast<float>(height_))), tiles_x_((width_ + kTile - 1) / kTile),
          tiles_y_((height_ + kTile - 1) / kTile), ntiles_(tiles_x_ * tiles_y_) {
        // The batch kernel takes a material when it computes all of shade_point for it: no
        // environment light, no environment reflection, and fast math (exact renders are the
        // scalar path's, with the C library's functions).
        batch_.reset(env_, viewer_, scene.materials);
        batchable_.clear();
        for (const Material& m : scene.materials)
            batchable_.push_back(opt.math == MathMode::fast && !env_lighting_ && BatchShader::accepts(m) &&
                                 (!background_ || max_component(m.reflection) <= 0));
    }

    void vertex_stage();
    // Up to eight faces' centroids, unit normals (flipped on a lit back face) and sides, for the
    // batch kernel's flat colours.
    struct FlatBatch {
        ShadeBatch batch{};
        std::uint32_t prim[ShadeBatch::kSize];
        int count = 0;
        void add(std::uint32_t p, Vec3 centroid, Vec3 n, bool back) {
            batch.px[count] = centroid.x, batch.py[count] = centroid.y, batch.pz[count] = centroid.z;
            batch.nx[count] = n.x, batch.ny[count] = n.y, batch.nz[count] = n.z;
            batch.back[count] = back ? -1 : 0;
            prim[count++] = p;
        }
    };
    // The flat colours of the faces in `b` (material `mat`, which the batch kernel takes); empties it.
    void shade_flat(std::uint32_t mat, FlatBatch& b) {
        batch_.shade(mat, b.batch.lanes());
        for (int k = 0; k < b.count; ++k) st_.flat_color[b.prim[k]] = {b.batch.r[k], b.batch.g[k], b.batch.b[k]};
        b.count = 0;
    }
    // The vertex colours of the vertices list[0, count) of one object with the batch kernel.
    void shade_vertices(std::uint32_t mat, const std::uint32_t* list, std::size_t count);
    // The vertex colours of every vertex (all), or of those a kept triangle uses, in parallel.
    void vertex_colors(bool all);
    RasterStats setup_and_bin();
    // Per tile: visibility, shading of the visible samples, resolve into the film.
    void tile(int tile) {
        Rasterizer::State::Tile& buf = st_.tiles.local();
        const Rect r = rect(tile);
        visibility(tile, r, buf);
        // Gouraud and flat samples are done in the visibility stage; uncovered ones are black
        // unless there is an environment to see.
        if (opt_.shading == ShadingFrequency::phong || background_) shade_samples(r, buf);
        resolve(r, buf);
    }
    int tiles() const { return ntiles_; }
    // For the visibility kernel: whether `chunk`'s material has an alpha mask, and the lanes of
    // `mask` (-1 or 0) that mask leaves covered, at the samples of `t` with screen-space
    // barycentrics l1, l2: a lane becomes 0 where the material's alpha is below its cut-off. Out
    // of line, compiled once for the baseline target, so its result is the same on every CPU;
    // through arrays, so that the kernel's vectors stay in registers.
    bool alpha_masked(const Chunk& chunk) const { return material_of(chunk).alpha_mask; }
    [[gnu::noinline]] void alpha_holes(const Chunk& chunk, const RasterTri& t, const float* l1, const float* l2,
                                       std::int32_t* mask) const {
        const Material& mat = material_of(chunk);
        const float lod = texture_lod(mat, t.uv_per_pixel / static_cast<float>(spp_));
        for (int l = 0; l < simd::kLanes; ++l) {
            if (!mask[l]) continue;
            const Vec3 bc = source_barycentrics(chunk, t, l1[l], l2[l]);
            const Vec2 uv = uv_at(t.v[0]) * bc.x + uv_at(t.v[1]) * bc.y + uv_at(t.v[2]) * bc.z;
            if (material_alpha(mat, uv, lod) < mat.alpha_cutoff) mask[l] = 0;
        }
    }
    const Rasterizer::State& state() const { return st_; }
    const SampleOffsets& samples() const { return so_; }
    // What the visibility stage writes where a triangle wins a sample, besides its depth and id:
    // nothing more (the scalar path shades it later); for the batch kernel, the interpolated
    // position and normal; for Gouraud, the interpolated vertex colour; for flat, the face's colour.
    struct Fill {
        enum Kind { scalar, batch, interpolate, constant } kind = scalar;
        std::int32_t tag = kScalar; // batch: the material index (Gouraud, flat: unused, mark_done tags them)
        std::int32_t back = 0;      // batch: -1 where seen from behind
        bool emits = false;         // batch: the material emits (so `back` matters to the kernel)
        Vec3 a[3], n[3];            // batch: vertex positions, normals (flipped on a lit back face); else colours
    };
    // Into `f` (a default Fill), in place: a Fill returned by value and copied would be read back
    // in wide loads of its just-stored fields, which stall.
    void fill_of(const Chunk& chunk, const RasterTri& t, Fill& f) const {
        if (opt_.shading == ShadingFrequency::flat) {
            f.kind = Fill::constant, f.a[0] = st_.flat_color[t.prim];
            return;
        }
        if (opt_.shading == ShadingFrequency::gouraud) {
            f.kind = Fill::interpolate;
            const auto& col = t.back ? vd_.color_back : vd_.color_front;
            for (int k = 0; k < 3; ++k) f.a[k] = col[t.v[k]];
            return;
        }
        const std::uint32_t mat = scene_.objects[chunk.object].material;
        if (!batchable_[mat]) return;
        f.kind = Fill::batch, f.tag = static_cast<std::int32_t>(mat), f.back = t.back ? -1 : 0;
        f.emits = BatchShader::emission_depends_on_side(scene_.materials[mat]);
        const bool flip = t.back && opt_.two_sided;
        for (int k = 0; k < 3; ++k) {
            f.a[k] = vd_.position[t.v[k]];
            f.n[k] = flip ? -vd_.normal[t.v[k]] : vd_.normal[t.v[k]];
        }
    }

  private:
    struct Rect {
        int x0, y0, x1, y1;
        int width() const { return x1 - x0; }
    };
    Rect rect(int tile) const {
        const int x0 = (tile % tiles_x_) * kTile, y0 = (tile / tiles_x_) * kTile;
        return {x0, y0, std::min(width_, x0 + kTile), std::min(height_, y0 + kTile)};
    }
    std::size_t sample_index(const Rect& r, int px, int py, int s) const {
        return (static_cast<std::size_t>(py - r.y0) * r.width() + (px - r.x0)) * spp_ + s;
    }
    void visibility(int tile, const Rect& r, Rasterizer::State::Tile& buf) const;
    void shade_samples(const Rect& r, Rasterizer::State::Tile& buf) const;
    void resolve(const Rect& r, const Rasterizer::State::Tile& buf) const;
    Rgb shade_sample(const Chunk& chunk, const RasterTri& t, std::int64_t sx, std::int64_t sy) const;
    // The edge functions of `t` whose values at a sample are the unnormalised screen-space
    // barycentrics of its raster vertices 1 and 2.
    // Gouraud shading: the vertex colours interpolated with the sample's barycentrics.
    static Rgb gouraud(const std::array<Rgb, 3>& c, Vec3 b) { return c[0] * b.x + c[1] * b.y + c[2] * b.z; }
    struct BaryEdges {
        Edge e1, e2;
        explicit BaryEdges(const RasterTri& t)
            : e1(make_edge(t.x[2], t.y[2], t.x[0], t.y[0])), e2(make_edge(t.x[0], t.y[0], t.x[1], t.y[1])) {}
    };
    Vec3 sample_barycentrics(const Chunk& chunk, const RasterTri& t, const BaryEdges& e, std::int64_t sx,
                             std::int64_t sy) const;
    // The samples [i, i + 8) of a tile whose tags are not all one material or kDone, lane by lane.
    void shade_mixed(const Rect& r, Rasterizer::State::Tile& buf, std::size_t i, std::size_t n) const;

    Vec3 view_dir(Vec3 p) const { return viewer_.perspective ? normalize(viewer_.eye - p) : viewer_.to_viewer; }
    // The local model plus the environment's light and its mirror reflection, at one point of a
    // surface seen from its front (the side its geometric normal faces) or its back: emission
    // leaves the front only, unless the material emits from both sides (Material::two_sided_emission).
    Rgb shade_point(const Material& m, Vec3 p, Vec3 n, bool front) const {
        const Vec3 v = view_dir(p);
        ShadingTerms t = shade_terms(m, p, n, v, env_);
        if (env_lighting_) add_environment_light(t, m, *env_lighting_, n, v);
        if (!front && !m.two_sided_emission) t.emission = {0, 0, 0};
        return t.total() + environment_reflection(m, scene_.environment, n, v);
    }
    // The same with the material's textures at uv (mip level lod) and its normal map in frame f.
    Rgb shade_textured(const Material& m, Vec3 p, Vec3 n, bool front, Vec2 uv, float lod, const TangentFrame& f) const {
        if (!has_textures(m)) return shade_point(m, p, n, front);
        return shade_point(textured(m, uv, lod), p, perturb_normal(m, uv, lod, n, f), front);
    }
    // The same with the textures at uv, mip level 0, without the normal map (per vertex, per face).
    Rgb shade_at_uv(const Material& m, Vec3 p, Vec3 n, bool front, Vec2 uv) const {
        return has_textures(m) ? shade_point(textured(m, uv, 0), p, n, front) : shade_point(m, p, n, front);
    }
    Vec2 uv_at(std::uint32_t v) const { return vd_.uv.empty() ? Vec2{0, 0} : vd_.uv[v]; }
    Vec4 tangent_at(std::uint32_t v) const { return vd_.tangent.empty() ? Vec4{} : vd_.tangent[v]; }
    // Every tile that the pixel bounding box of `t` touches: f(tile), row by row.
    template <class F> void for_tiles(const RasterTri& t, F&& f) const {
        shade::for_tiles(Box{t.px0, t.py0, t.px1, t.py1, t.small != 0}, tiles_x_, f);
    }
    const Material& material_of(const Chunk& c) const { return scene_.materials[scene_.objects[c.object].material]; }

    const Scene& scene_;
    const RenderOptions& opt_;
    Rasterizer::State& st_;
    VertexData& vd_;
    const int width_, height_;
    const SampleOffsets so_;
    const int spp_;
    const CameraMatrices cam_;
    const Viewer viewer_; // where the view vector points (the batch kernel's and the scalar path's)
    const LightingEnvironment env_;
    BatchShader& batch_;                   // the lights flattened once for the batch kernel
    std::vector<std::uint8_t>& batchable_; // per material: shaded by the batch kernel
    // The environment as a light: its prefiltered maps, made once per image (theory.md#environment-lighting).
    const std::optional<EnvironmentLighting> env_lighting_;
    const bool need_vertex_colors_, need_back_colors_, background_;
    const float gx_, gy_; // guard band in clip units
    const int tiles_x_, tiles_y_, ntiles_;
};

// ---- 1. vertex stage: world position, normal, clip position, outcode (and vertex colours) --
void Frame::vertex_stage() {
    const auto nobjects = scene_.objects.size();
    st_.vbase.assign(nobjects + 1, 0);
    st_.pbase.assign(nobjects + 1, 0);
    st_.nchunks = 0;
    for (std::uint32_t o = 0; o < nobjects; ++o) {
        const Mesh& m = scene_.meshes[scene_.objects[o].mesh];
        const auto tris = static_cast<std::uint32_t>(m.triangle_count());
        st_.vbase[o + 1] = st_.vbase[o] + static_cast<std::uint32_t>(m.positions.size());
        st_.pbase[o + 1] = st_.pbase[o] + tris;
        for (std::uint32_t first = 0; first < tris; first += kChunk) {
            if (st_.nchunks == st_.chunks.size()) st_.chunks.emplace_back(&st_.arena_tris);
            Chunk& c = st_.chunks[st_.nchunks++];
            c.object = o, c.first = first, c.end = std::min(first + kChunk, tris);
        }
    }
    const std::uint32_t nverts = st_.vbase.back();
    vd_.screen.resize(nverts);
    vd_.position.resize(nverts);
    vd_.normal.resize(nverts);
    // Texture coordinates and tangents only when some mesh has them (kept off the common path).
    bool any_uvs = false;
    for (const Object& obj : scene_.objects) any_uvs |= !scene_.meshes[obj.mesh].uvs.empty();
    vd_.uv.assign(any_uvs ? nverts : 0, Vec2{0, 0});
    vd_.tangent.assign(any_uvs ? nverts : 0, Vec4{});
    vd_.color_front.resize(need_vertex_colors_ ? nverts : 0);
    vd_.color_back.resize(need_back_colors_ ? nverts : 0);
    for (std::size_t o = 0; o < nobjects; ++o) {
        const Object& obj = scene_.objects[o];
        const Mesh& m = scene_.meshes[obj.mesh];
        const Mat4 normal_from_object = transpose(inverse(obj.world_from_object));
        const float handedness = determinant(obj.world_from_object) < 0 ? -1.0f : 1.0f;
        const std::uint32_t base = st_.vbase[o];
        const Mat4& cfw = cam_.clip_from_world;
        tbb::parallel_for(
            tbb::blocked_range<std::uint32_t>(0, static_cast<std::uint32_t>(m.positions.size()), 4096),
            [&](const auto& r) {
                const VertexJob job{m.positions.data(),
                                    m.normals.data(),
                                    r.begin(),
                                    r.end(),
                                    &obj.world_from_object,
                                    &normal_from_object,
                                    &cfw,
                                    vd_.position.data() + base,
                                    vd_.normal.data() + base,
                                    vd_.screen.data() + base,
                                    gx_,
                                    gy_,
                                    width_,
                                    height_};
                vertex_kernel(&job);
                if (!m.uvs.empty())
                    std::copy(m.uvs.begin() + r.begin(), m.uvs.begin() + r.end(), vd_.uv.begin() + base + r.begin());
                if (!m.tangents.empty())
                    for (std::uint32_t i = r.begin(); i < r.end(); ++i) {
                        const Vec4 t = m.tangents[i];
                        const Vec3 tw = normalize(transform_vector(obj.world_from_object, {t.x, t.y, t.z}));
                        vd_.tangent[base + i] = {tw.x, tw.y, tw.z, t.w * handedness}; // a mirroring transform flips it
                    }
            });
    }
    // OpenGL flat shading takes the provoking vertex's colour in setup; Gouraud shades only the
    // vertices that setup keeps a triangle of (setup_and_bin).
    if (need_vertex_colors_ && opt_.shading == ShadingFrequency::flat) vertex_colors(true);
    vd_.used.assign(opt_.shading == ShadingFrequency::gouraud ? nverts : 0, 0);
}

void Frame::vertex_colors(bool all) {
    for (std::size_t o = 0; o < scene_.objects.size(); ++o) {
        const std::uint32_t mat = scene_.objects[o].material;
        const Material& m = scene_.materials[mat];
        constexpr std::uint32_t kBlock = 4096;
        tbb::parallel_for(
            tbb::blocked_range<std::uint32_t>(st_.vbase[o], st_.vbase[o + 1], kBlock), [&](const auto& r) {
                // (TBB's ranges may be longer than the grain size: the list is filled block by block.)
                std::uint32_t list[kBlock];
                for (std::uint32_t b = r.begin(); b < r.end(); b += kBlock) {
                    std::size_t count = 0;
                    for (std::uint32_t g = b; g < std::min(r.end(), b + kBlock); ++g)
                        if (all || vd_.used[g]) list[count++] = g;
                    if (batchable_[mat]) {
                        shade_vertices(mat, list, count);
                        continue;
                    }
                    for (std::size_t k = 0; k < count; ++k) {
                        const std::uint32_t g = list[k];
                        const Vec3 p = vd_.position[g], n = vd_.normal[g];
                        vd_.color_front[g] = shade_at_uv(m, p, n, true, uv_at(g));
                        // Seen from behind: lit with the flipped normal when two-sided, no emission.
                        if (need_back_colors_)
                            vd_.color_back[g] = shade_at_uv(m, p, opt_.two_sided ? -n : n, false, uv_at(g));
                    }
                }
            });
    }
}

// Gouraud (and OpenGL flat) vertex colours, in runs of up to 32 vectors of eight vertices: shade_point at the vertex
// seen from the front and, when back faces are drawn, from behind (the flipped normal when
// two-sided, no emission). One-sided without emission, the two are the same colour.
void Frame::shade_vertices(std::uint32_t mat, const std::uint32_t* list, std::size_t n_list) {
    const Material& m = scene_.materials[mat];
    const bool same_back = !opt_.two_sided && !BatchShader::emission_depends_on_side(m);
    // The batch kernel's planes for up to kSize vertices: a run of vectors per call (one vector a
    // call would wait on the lanes just stored, and pay the call for eight vertices).
    constexpr std::size_t kSize = 32 * simd::kLanes;
    struct Planes {
        alignas(32) float px[kSize], py[kSize], pz[kSize], nx[kSize], ny[kSize], nz[kSize];
        alignas(32) std::int32_t back[kSize];
        alignas(32) float r[kSize], g[kSize], b[kSize];
        ShadeLanes lanes() { return {px, py, pz, nx, ny, nz, back, r, g, b}; }
    } planes;
    for (std::size_t first = 0; first < n_list; first += kSize) {
        const std::size_t count = std::min(kSize, n_list - first);
        const std::size_t vectors = (count + simd::kLanes - 1) / simd::kLanes;
        const std::uint32_t* g = list + first;
        for (std::size_t k = 0; k < vectors * simd::kLanes; ++k) { // (the last vector's spare lanes: vertex g[0])
            const Vec3 &p = vd_.position[g[k < count ? k : 0]], &n = vd_.normal[g[k < count ? k : 0]];
            planes.px[k] = p.x, planes.py[k] = p.y, planes.pz[k] = p.z;
            planes.nx[k] = n.x, planes.ny[k] = n.y, planes.nz[k] = n.z;
            planes.back[k] = 0;
        }
        batch_.shade(mat, planes.lanes(), vectors);
        for (std::size_t k = 0; k < count; ++k) vd_.color_front[g[k]] = {planes.r[k], planes.g[k], planes.b[k]};
        if (!need_back_colors_) continue;
        if (same_back) {
            for (std::size_t k = 0; k < count; ++k) vd_.color_back[g[k]] = vd_.color_front[g[k]];
            continue;
        }
        for (std::size_t k = 0; k < vectors * simd::kLanes; ++k) {
            if (opt_.two_sided)
                planes.nx[k] = -planes.nx[k], planes.ny[k] = -planes.ny[k], planes.nz[k] = -planes.nz[k];
            planes.back[k] = -1;
        }
        batch_.shade(mat, planes.lanes(), vectors);
        for (std::size_t k = 0; k < count; ++k) vd_.color_back[g[k]] = {planes.r[k], planes.g[k], planes.b[k]};
    }
}

// ---- 2. triangle setup and binning: cull, clip, snap, bound, then bins per tile -------------
RasterStats Frame::setup_and_bin() {
    const auto nchunks = static_cast<std::uint32_t>(st_.nchunks);
    const std::uint32_t nprims = st_.pbase.back();
    st_.flat_color.resize(opt_.shading == ShadingFrequency::flat ? nprims : 0);
    tbb::parallel_for(std::uint32_t{0}, nchunks, [&](std::uint32_t c) {
        Chunk& chunk = st_.chunks[c];
        chunk.tile_counts.assign(ntiles_, 0);
        chunk.tris.clear();
        chunk.clip_bary.clear();
        const Object& obj = scene_.objects[chunk.object];
        const std::uint32_t* indices = scene_.meshes[obj.mesh].indices.data();
        const std::uint32_t vb = st_.vbase[chunk.object];
        const std::uint32_t ntris = chunk.end - chunk.first;
        // Room for the kept ones: in a cold frame, for half the chunk (a dense mesh's front faces)
        // and a margin, or for all of it where back faces are drawn (a chunk that keeps more
        // grows); not for every triangle, since the arena's pages would then all be touched (and
        // cleared) for the chunks' unused tails, and reused blocks from the pool go further.
        chunk.tris.reserve(opt_.cull == CullMode::back ? ntris / 2 + ntris / 8 : ntris);
        FlatBatch flat; // lecture flat shading: the faces waiting for the batch kernel
        // A kept triangle (its index in the object): its index over all objects and its vertices.
        struct Kept {
            std::uint32_t prim, vi[3];
        };
        const auto kept_triangle = [&](std::uint32_t local) {
            return Kept{st_.pbase[chunk.object] + local,
                        {vb + indices[3 * local], vb + indices[3 * local + 1], vb + indices[3 * local + 2]}};
        };
        // Flat shading's colour of a kept face, once it is set up.
        auto face = [&](std::uint32_t local, bool back) {
            const auto [prim, vi] = kept_triangle(local);
            if (opt_.lighting == LightingEquation::opengl) {
                // OpenGL flat shading: the provoking (last) vertex's colour.
                st_.flat_color[prim] = (back ? vd_.color_back : vd_.color_front)[vi[2]];
                return;
            }
            // Once per triangle: the face normal at the centroid.
            // A triangle of no world area whose snapped screen area is not 0 (rounding in
            // the projection) is drawn, as in OpenGL: its vertex normals stand in.
            // (By reference: copies of the 12-byte Vec3s go through the stack in pieces that the
            // loads after them cannot forward, a stall per vertex.)
            const Vec3 &p0 = vd_.position[vi[0]], &p1 = vd_.position[vi[1]], &p2 = vd_.position[vi[2]];
            const Vec3 centroid = (p0 + p1 + p2) / 3.0f;
            Vec3 ng = cross(p1 - p0, p2 - p0);
            if (!(dot(ng, ng) > 0)) ng = vd_.normal[vi[0]] + vd_.normal[vi[1]] + vd_.normal[vi[2]];
            const Vec3 n = normalize(back && opt_.two_sided ? -ng : ng);
            if (batchable_[obj.material]) {
                flat.add(prim, centroid, n, back);
                if (flat.count == ShadeBatch::kSize) shade_flat(obj.material, flat);
            } else {
                st_.flat_color[prim] = shade_at_uv(scene_.materials[obj.material], centroid, n, !back,
                                                   (uv_at(vi[0]) + uv_at(vi[1]) + uv_at(vi[2])) / 3.0f);
            }
        };
        // A kept triangle that needs clipping: its pieces, set up one at a time.
        auto clip = [&](std::uint32_t local, bool back) {
            const auto [prim, vi] = kept_triangle(local);
            const std::size_t first = chunk.tris.size();
            const Vec2 uv0 = uv_at(vi[0]), uv1 = uv_at(vi[1]), uv2 = uv_at(vi[2]);
            const float uv_area =
                vd_.uv.empty() ? 0.0f : 0.5f * std::abs(cross2(uv0.x, uv0.y, uv1.x, uv1.y, uv2.x, uv2.y));
            const int mask =
                outcode_of(vd_.screen[vi[0]]) | outcode_of(vd_.screen[vi[1]]) | outcode_of(vd_.screen[vi[2]]);
            const Mat4& cfw = cam_.clip_from_world;
            ClipVert poly[9] = {{transform_homogeneous(cfw, vd_.position[vi[0]]), {1, 0, 0}},
                                {transform_homogeneous(cfw, vd_.position[vi[1]]), {0, 1, 0}},
                                {transform_homogeneous(cfw, vd_.position[vi[2]]), {0, 0, 1}}};
            const int n = clip_polygon(poly, 3, mask, gx_, gy_);
            for (int k = 1; k + 1 < n; ++k) {
                const ClipVert fan[3] = {poly[0], poly[k], poly[k + 1]};
                const ScreenVert sv[3] = {to_screen(fan[0].p, width_, height_), to_screen(fan[1].p, width_, height_),
                                          to_screen(fan[2].p, width_, height_)};
                Box b;
                std::int64_t area;
                if (bound(sv, width_, height_, so_, b, area)) emit(chunk, sv, fan, prim, vi, back, uv_area, b, area);
            }
            if (chunk.tris.size() == first) return;
            if (!vd_.used.empty()) // (chunks share vertices: the same byte may be set from two threads)
                for (const std::uint32_t v : vi)
                    std::atomic_ref<std::uint8_t>(vd_.used[v]).store(1, std::memory_order_relaxed);
            if (!st_.flat_color.empty()) face(local, back);
            for (std::size_t i = first; i < chunk.tris.size(); ++i)
                for_tiles(chunk.tris[i], [&](int tile) { ++chunk.tile_counts[tile]; });
        };
        const CullJob job{
            indices,
            chunk.first,
            chunk.end,
            vb,
            st_.pbase[chunk.object],
            vd_.position.data(),
            vd_.uv.empty() ? nullptr : vd_.uv.data(),
            viewer_,
            opt_.cull == CullMode::back,
            vd_.screen.data(),
            &so_,
            width_,
            height_,
            tiles_x_,
            &chunk.tris,
            chunk.tile_counts.data(),
            vd_.used.empty() ? nullptr : vd_.used.data(),
            [](void* ctx, std::uint32_t local, bool back) { (*static_cast<decltype(clip)*>(ctx))(local, back); },
            &clip,
            st_.flat_color.empty()
                ? nullptr
                : +[](void* ctx, std::uint32_t local, bool back) { (*static_cast<decltype(face)*>(ctx))(local, back); },
            &face};
        cull_kernel(&job);
        if (flat.count) shade_flat(obj.material, flat);
    });
    // Bins in tile-major, then chunk, then submission order (compressed rows).
    st_.offset.resize(static_cast<std::size_t>(nchunks) * ntiles_);
    st_.tile_begin.resize(ntiles_ + 1);
    std::uint32_t running = 0;
    RasterStats stats{nprims, 0};
    for (int tile = 0; tile < ntiles_; ++tile) {
        st_.tile_begin[tile] = running;
        for (std::uint32_t c = 0; c < nchunks; ++c) {
            st_.offset[static_cast<std::size_t>(c) * ntiles_ + tile] = running;
            running += st_.chunks[c].tile_counts[tile];
        }
    }
    st_.tile_begin[ntiles_] = running;
    for (std::uint32_t c = 0; c < nchunks; ++c) stats.raster_triangles += st_.chunks[c].tris.size();
    st_.bins.resize(running);
    tbb::parallel_for(std::uint32_t{0}, nchunks, [&](std::uint32_t c) {
        std::uint32_t* off = &st_.offset[static_cast<std::size_t>(c) * ntiles_];
        const auto& tris = st_.chunks[c].tris;
        for (std::uint32_t i = 0; i < tris.size(); ++i)
            for_tiles(tris[i], [&](int tile) { st_.bins[off[tile]++] = (c << 16) | i; });
    });
    if (!vd_.used.empty()) vertex_colors(false);
    return stats;
}

// ---- 3. per-tile visibility: the nearest triangle at every sample, in submission order -------
// The depth test of a tile's bins, eight samples at a time. Depth is interpolated with the same
// float operations in the same order as one sample at a time (no contraction into FMA, which the
// AVX2 clone would otherwise do), so the nearest triangle is the same on every CPU.
struct VisibilityJob {
    const Frame* frame;
    std::uint32_t begin, end; // the tile's range of bins
    int x0, y0, x1, y1;       // the tile's pixels
    Rasterizer::State::Tile* buf;
};

// The tag kDone at every covered sample (a depth below infinity: a covered sample's depth is in
// [0, 1]) of a tile whose samples are all Gouraud or flat: those visits write no tag.
SHADE_SIMD_KERNEL void mark_done(const float* depth, std::int32_t* tag, std::size_t stride) {
    for (std::size_t i = 0; i < stride; i += simd::kLanes)
        simd::store(tag + i, simd::select(simd::load(depth + i) < INFINITY, simd::splat_i(kDone), simd::load(tag + i)));
}

SHADE_SIMD_KERNEL void visibility_kernel(const VisibilityJob* job) {
    const Frame& frame = *job->frame;
    const Rasterizer::State& st = frame.state();
    const SampleOffsets& so = frame.samples();
    const std::size_t rowlen = static_cast<std::size_t>(job->x1 - job->x0) * so.count();
    Rasterizer::State::Tile& buf = *job->buf;
    float* const depth = buf.depth.data();
    auto* const visible = reinterpret_cast<std::int32_t*>(buf.visible.data());
    std::int32_t* const tag = buf.tag.data();
    std::int32_t* const back = buf.back.data();
    float* const attr[6] = {buf.plane(buf.attr, 0), buf.plane(buf.attr, 1), buf.plane(buf.attr, 2),
                            buf.plane(buf.attr, 3), buf.plane(buf.attr, 4), buf.plane(buf.attr, 5)};
    float* const rgb[3] = {buf.plane(buf.rgb, 0), buf.plane(buf.rgb, 1), buf.plane(buf.rgb, 2)};
    const int y0 = job->y0;
    constexpr std::uint32_t kAhead = 4; // triangles prefetched ahead (bins are sparse in the chunks)
    const Chunk* alpha_chunk = nullptr; // the chunk whose material `alpha` is (bins run chunk by chunk)
    bool alpha = false;
    for (std::uint32_t b = job->begin; b < job->end; ++b) {
        if (b + kAhead < job->end) {
            const std::uint32_t next = st.bins[b + kAhead];
            __builtin_prefetch(st.chunks[next >> 16].tris.data() + (next & 0xFFFF));
        }
        const std::uint32_t id = st.bins[b];
        const Chunk& chunk = st.chunks[id >> 16];
        const RasterTri& t = chunk.tris[id & 0xFFFF];
        if (&chunk != alpha_chunk) alpha_chunk = &chunk, alpha = frame.alpha_masked(chunk);
        const float dz1 = t.depth[1] - t.depth[0], dz2 = t.depth[2] - t.depth[0];
        const f32x8 z0 = simd::splat(t.depth[0]), vdz1 = simd::splat(dz1), vdz2 = simd::splat(dz2);
        const i32x8 vid = simd::splat_i(static_cast<std::int32_t>(id));
        // (Before its visits rather than at the first: a test in every visit costs more than the
        // fill of the few large triangles that a tile's blocks all miss.)
        Frame::Fill fill;
        frame.fill_of(chunk, t, fill);
        cover_tile(
            t, job->x0, y0, job->x1, job->y1,
            so, [&](int py, int e0, i32x8 mask, f32x8 l1, f32x8 l2) __attribute__((always_inline)) {
                const f32x8 z = z0 + vdz1 * l1 + vdz2 * l2;
                const std::size_t i = static_cast<std::size_t>(py - y0) * rowlen + e0;
                const f32x8 d = simd::load(depth + i);
                mask &= z < d; // (no branch where no lane passes: see test_and_visit)
                if (alpha) {   // a hole where the material's alpha is below its cut-off
                    alignas(32) float a1[simd::kLanes], a2[simd::kLanes];
                    alignas(32) std::int32_t m[simd::kLanes];
                    simd::store(a1, l1), simd::store(a2, l2), simd::store(m, mask);
                    frame.alpha_holes(chunk, t, a1, a2, m);
                    mask = simd::load(m);
                }
                const auto blend = [&](auto* p, auto v) __attribute__((always_inline)) {
                    simd::store(p + i, simd::select(mask, v, simd::load(p + i)));
                };
                simd::store(depth + i, simd::select(mask, z, d));
                // (Gouraud and flat samples are tagged after the tile: mark_done.)
                if (fill.kind == Frame::Fill::scalar || fill.kind == Frame::Fill::batch)
                    blend(tag, simd::splat_i(fill.tag));
                if (fill.kind == Frame::Fill::scalar) return blend(visible, vid);
                if (fill.kind == Frame::Fill::constant) {
                    blend(rgb[0], simd::splat(fill.a[0].x));
                    blend(rgb[1], simd::splat(fill.a[0].y));
                    blend(rgb[2], simd::splat(fill.a[0].z));
                    return;
                }
                // The interpolation of shade_sample: the same float operations in the same order.
                const kernel::V3<f32x8> bc = source_barycentrics(chunk, t, l1, l2);
                const auto lerp3 = [&](const Vec3(&v)[3], float Vec3::*c) __attribute__((always_inline)) {
                    return v[0].*c * bc.x + v[1].*c * bc.y + v[2].*c * bc.z;
                };
                if (fill.kind == Frame::Fill::interpolate) {
                    blend(rgb[0], lerp3(fill.a, &Vec3::x));
                    blend(rgb[1], lerp3(fill.a, &Vec3::y));
                    blend(rgb[2], lerp3(fill.a, &Vec3::z));
                    return;
                }
                blend(attr[0], lerp3(fill.a, &Vec3::x));
                blend(attr[1], lerp3(fill.a, &Vec3::y));
                blend(attr[2], lerp3(fill.a, &Vec3::z));
                blend(attr[3], lerp3(fill.n, &Vec3::x));
                blend(attr[4], lerp3(fill.n, &Vec3::y));
                blend(attr[5], lerp3(fill.n, &Vec3::z));
                if (fill.emits) blend(back, simd::splat_i(fill.back));
            });
    }
}

void Frame::visibility(int tile, const Rect& r, Rasterizer::State::Tile& buf) const {
    const std::size_t nsamples = static_cast<std::size_t>(r.width()) * (r.y1 - r.y0) * spp_;
    // Room for a vector of eight starting at any sample (rows need not be multiples of eight).
    buf.stride = (nsamples + 2 * simd::kLanes - 1) & ~static_cast<std::size_t>(simd::kLanes - 1);
    buf.depth.assign(buf.stride, INFINITY);
    buf.tag.assign(buf.stride, background_ ? kBackground : kEmpty); // until covered
    buf.visible.resize(buf.stride);
    buf.rgb.resize(3 * buf.stride);
    if (opt_.shading == ShadingFrequency::phong) {
        buf.back.resize(buf.stride);
        buf.attr.resize(6 * buf.stride);
    }
    const VisibilityJob job{this, st_.tile_begin[tile], st_.tile_begin[tile + 1], r.x0, r.y0, r.x1, r.y1, &buf};
    visibility_kernel(&job);
    if (opt_.shading != ShadingFrequency::phong) mark_done(buf.depth.data(), buf.tag.data(), buf.stride);
}

// The perspective-correct barycentrics in the source triangle of `t` at the sample (sx, sy)
// (fixed point), from its screen-space ones.
Vec3 Frame::sample_barycentrics(const Chunk& chunk, const RasterTri& t, const BaryEdges& e, std::int64_t sx,
                                std::int64_t sy) const {
    const float l1 = static_cast<float>(e.e1.a * sx + e.e1.b * sy + e.e1.c) * t.inv_area;
    const float l2 = static_cast<float>(e.e2.a * sx + e.e2.b * sy + e.e2.c) * t.inv_area;
    return source_barycentrics(chunk, t, l1, l2);
}

// The radiance of the visible triangle `t` at the sample (sx, sy) (fixed point).
Rgb Frame::shade_sample(const Chunk& chunk, const RasterTri& t, std::int64_t sx, std::int64_t sy) const {
    if (!st_.flat_color.empty() && opt_.shading == ShadingFrequency::flat) return st_.flat_color[t.prim];
    const Vec3 b = sample_barycentrics(chunk, t, BaryEdges(t), sx, sy);
    const std::uint32_t* vi = t.v;
    if (opt_.shading == ShadingFrequency::gouraud) {
        const auto& col = t.back ? vd_.color_back : vd_.color_front;
        return gouraud({col[vi[0]], col[vi[1]], col[vi[2]]}, b);
    }
    const Vec3 p = vd_.position[vi[0]] * b.x + vd_.position[vi[1]] * b.y + vd_.position[vi[2]] * b.z;
    Vec3 n = normalize(vd_.normal[vi[0]] * b.x + vd_.normal[vi[1]] * b.y + vd_.normal[vi[2]] * b.z);
    if (t.back && opt_.two_sided) n = -n;
    const Material& m = material_of(chunk);
    if (!has_textures(m)) return shade_point(m, p, n, !t.back);
    const Vec2 uv = uv_at(vi[0]) * b.x + uv_at(vi[1]) * b.y + uv_at(vi[2]) * b.z;
    const Vec4 t0 = tangent_at(vi[0]), t1 = tangent_at(vi[1]), t2 = tangent_at(vi[2]);
    TangentFrame f{
        normalize(Vec3{t0.x, t0.y, t0.z} * b.x + Vec3{t1.x, t1.y, t1.z} * b.y + Vec3{t2.x, t2.y, t2.z} * b.z),
        t0.w < 0 ? -1.0f : 1.0f};
    if (dot(f.tangent, f.tangent) == 0) // a mesh built without tangents
        f = triangle_tangent(vd_.position[vi[0]], vd_.position[vi[1]], vd_.position[vi[2]], uv_at(vi[0]), uv_at(vi[1]),
                             uv_at(vi[2]));
    const float lod = texture_lod(m, t.uv_per_pixel / static_cast<float>(spp_));
    return shade_textured(m, p, n, !t.back, uv, lod, f);
}

// ---- 4. shading: every sample once (deferred), the environment behind uncovered ones ---------
// The visibility stage left each sample's tag: samples of a material the batch kernel takes
// (per-pixel shading, fast math) have their interpolated position and normal in the tile's
// planes and are shaded eight at a time straight from them; the others take the scalar path
// (shade_sample), which computes the same equations. Gouraud and flat samples are done already.
// The work of each vector of eight samples [8 j, 8 j + 8) of a tile's `tag`. Padding lanes past
// the tile's samples keep their kEmpty or kBackground, so a last, partial vector is never taken
// for one material's (it goes lane by lane).
SHADE_SIMD_KERNEL void classify_vectors(const std::int32_t* tag, std::size_t nvectors, VectorWork* work) {
    for (std::size_t j = 0; j < nvectors; ++j) {
        const i32x8 t = simd::load(tag + j * simd::kLanes);
        const i32x8 first = simd::splat_i(t[0]);
        work[j] = simd::all((t <= kDone) & (t >= kEmpty)) ? VectorWork::none
                  : t[0] >= 0 && simd::all(t == first)    ? VectorWork::batch
                                                          : VectorWork::mixed;
    }
}

void Frame::shade_samples(const Rect& r, Rasterizer::State::Tile& buf) const {
    const std::size_t n = static_cast<std::size_t>(r.width()) * (r.y1 - r.y0) * spp_;
    const std::size_t stride = buf.stride, nvectors = (n + simd::kLanes - 1) / simd::kLanes;
    buf.work.resize(nvectors);
    classify_vectors(buf.tag.data(), nvectors, buf.work.data());
    for (std::size_t j = 0; j < nvectors; ++j) {
        const std::size_t i = j * simd::kLanes;
        if (buf.work[j] == VectorWork::none) continue;
        if (buf.work[j] == VectorWork::batch) { // with the following vectors of the same material
            std::size_t run = 1;
            while (j + run < nvectors && buf.work[j + run] == VectorWork::batch &&
                   buf.tag[i + run * simd::kLanes] == buf.tag[i])
                ++run;
            float* c = buf.rgb.data() + i;
            batch_.shade(static_cast<std::uint32_t>(buf.tag[i]), buf.lanes(i, c, c + stride, c + 2 * stride), run);
            j += run - 1;
            continue;
        }
        shade_mixed(r, buf, i, n);
    }
}

void Frame::shade_mixed(const Rect& r, Rasterizer::State::Tile& buf, std::size_t i, std::size_t n) const {
    const std::size_t rowlen = static_cast<std::size_t>(r.width()) * spp_;
    float* const rgb[3] = {buf.plane(buf.rgb, 0) + i, buf.plane(buf.rgb, 1) + i, buf.plane(buf.rgb, 2) + i};
    const std::int32_t* tag = buf.tag.data() + i;
    const auto put = [&](int l, Rgb c) { rgb[0][l] = c.x, rgb[1][l] = c.y, rgb[2][l] = c.z; };
    unsigned batched = 0; // lanes for the batch kernel, by material below
    for (int l = 0; l < simd::kLanes && i + l < n; ++l) {
        if (tag[l] >= 0) {
            batched |= 1u << l;
            continue;
        }
        if (tag[l] == kDone || tag[l] == kEmpty) continue; // (resolve takes kEmpty as black)
        const std::size_t e = (i + l) % rowlen;
        const int px = r.x0 + static_cast<int>(e / spp_), py = r.y0 + static_cast<int>((i + l) / rowlen);
        const int s = static_cast<int>(e % spp_);
        if (tag[l] == kBackground) {
            const Ray ray = camera_ray(scene_.camera, cam_, static_cast<float>(px) + so_.x[s] * (1.0f / kSub),
                                       static_cast<float>(py) + so_.y[s] * (1.0f / kSub), width_, height_);
            put(l, environment_radiance(scene_.environment, ray.direction));
            continue;
        }
        const std::uint32_t id = buf.visible[i + l];
        const Chunk& chunk = st_.chunks[id >> 16];
        put(l, shade_sample(chunk, chunk.tris[id & 0xFFFF], static_cast<std::int64_t>(px) * kSub + so_.x[s],
                            static_cast<std::int64_t>(py) * kSub + so_.y[s]));
    }
    // The batched lanes, one material at a time: all eight lanes shaded, the material's kept.
    while (batched) {
        const std::int32_t mat = tag[std::countr_zero(batched)];
        ShadeBatch out;
        batch_.shade(static_cast<std::uint32_t>(mat), buf.lanes(i, out.r, out.g, out.b));
        for (int l = 0; l < simd::kLanes; ++l)
            if ((batched >> l & 1) && tag[l] == mat) {
                put(l, {out.r[l], out.g[l], out.b[l]});
                batched &= ~(1u << l);
            }
    }
}

// ---- 5. resolve: the box filter over each pixel's samples, and its coverage ------------------
// One tile row at one sample per pixel: each pixel is its sample (0 + c: the sum of the general
// case, which turns -0 into +0), black where uncovered; its coverage 1 where covered.
static_assert(sizeof(Rgb) == 3 * sizeof(float) && std::is_standard_layout_v<Rgb>,
              "resolve_row writes a film row as interleaved floats");
struct ResolveRow {
    const std::int32_t* tag;
    const float* rgb[3]; // the row's samples in the three planes
    int count;           // pixels
    float* out;          // count interleaved RGB triples
    float* alpha;
};
SHADE_SIMD_KERNEL void resolve_row(const ResolveRow* job) {
    int x = 0;
    for (; x + simd::kLanes <= job->count; x += simd::kLanes) {
        const i32x8 tag = simd::load(job->tag + x);
        const i32x8 black = tag == kEmpty;
        f32x8 c[3];
        for (int k = 0; k < 3; ++k) c[k] = simd::select(black, f32x8{}, 0.0f + simd::load(job->rgb[k] + x));
        // Interleaved: r0 g0 b0 r1 g1 b1 r2 g2 | b2 r3 g3 b3 r4 g4 b4 r5 | g5 b5 r6 g6 b6 r7 g7 b7.
        f32x8 rgb[3];
        simd::interleave3(c[0], c[1], c[2], rgb);
        for (int k = 0; k < 3; ++k) simd::store(job->out + 3 * x + 8 * k, rgb[k]);
        simd::store(job->alpha + x, simd::select(tag >= kDone, simd::splat(1.0f), f32x8{}));
    }
    for (; x < job->count; ++x) {
        const bool black = job->tag[x] == kEmpty;
        for (int k = 0; k < 3; ++k) job->out[3 * x + k] = black ? 0.0f : 0.0f + job->rgb[k][x];
        job->alpha[x] = job->tag[x] >= kDone ? 1.0f : 0.0f;
    }
}

void Frame::resolve(const Rect& r, const Rasterizer::State::Tile& buf) const {
    Film& film = st_.film;
    const float* rgb[3] = {buf.rgb.data(), buf.rgb.data() + buf.stride, buf.rgb.data() + 2 * buf.stride};
    if (spp_ == 1) { // the sample itself
        for (int py = r.y0; py < r.y1; ++py) {
            const std::size_t row = static_cast<std::size_t>(py - r.y0) * r.width();
            const ResolveRow job{buf.tag.data() + row,
                                 {rgb[0] + row, rgb[1] + row, rgb[2] + row},
                                 r.width(),
                                 &film.at(r.x0, py).x,
                                 film.alpha.data() + static_cast<std::size_t>(py) * width_ + r.x0};
            resolve_row(&job);
        }
        return;
    }
    for (int py = r.y0; py < r.y1; ++py)
        for (int px = r.x0; px < r.x1; ++px) {
            Rgb sum{0, 0, 0};
            int covered = 0;
            for (int s = 0; s < spp_; ++s) {
                const std::size_t i = sample_index(r, px, py, s);
                if (buf.tag[i] == kEmpty) continue; // black
                sum += Rgb{rgb[0][i], rgb[1][i], rgb[2][i]};
                covered += buf.tag[i] >= kDone;
            }
            film.at(px, py) = sum / static_cast<float>(spp_);
            film.alpha[static_cast<std::size_t>(py) * width_ + px] =
                static_cast<float>(covered) / static_cast<float>(spp_);
        }
}

} // namespace

Rasterizer::Rasterizer() : state_(std::make_unique<State>()) {}
Rasterizer::~Rasterizer() {
    // Its buffers go to the pool of huge mappings; nothing there is likely to be reused soon.
    state_.reset();
    detail::HugePool::get().trim();
}
Rasterizer::Rasterizer(Rasterizer&&) noexcept = default;
Rasterizer& Rasterizer::operator=(Rasterizer&&) noexcept = default;

const Film& Rasterizer::render(const Scene& scene, const RenderOptions& opt, const ProgressFn& progress,
                               RasterStats* stats) {
    State& st = *state_;
    Film& film = st.film;
    film.width = opt.width, film.height = opt.height;
    // Every pixel of this process's tiles is written; the others are black (another process's
    // part). So a film of the same size is cleared only when this process renders a part (the
    // clear costs about as much as a tenth of a million-triangle frame, and its page faults more).
    const std::size_t npixels = static_cast<std::size_t>(opt.width) * opt.height;
    if (film.pixels.size() != npixels || opt.tile_stride > 1) {
        detail::reserve_huge(film.pixels, npixels);
        film.pixels.assign(npixels, Rgb{0, 0, 0});
        detail::reserve_huge(film.alpha, npixels);
        film.alpha.assign(npixels, 0.0f);
    }
    if (!st.arena || st.arena_threads != opt.threads) {
        const int threads = opt.threads > 0 ? opt.threads : static_cast<int>(tbb::task_arena::automatic);
        st.arena = std::make_unique<tbb::task_arena>(threads);
        st.arena_threads = opt.threads;
    }
    st.arena->execute([&] {
        Frame frame(scene, opt, st);
        frame.vertex_stage();
        const RasterStats s = frame.setup_and_bin();
        if (stats) *stats = s;
        std::atomic<int> tiles_done{0};
        std::mutex progress_mutex;
        tbb::parallel_for(0, frame.tiles(), [&](int tile) {
            if (tile % opt.tile_stride != opt.tile_offset) return; // another process's part of the frame
            frame.tile(tile);
            const int done = ++tiles_done;
            if (progress) {
                std::unique_lock lock(progress_mutex, std::try_to_lock);
                if (lock.owns_lock()) progress(static_cast<float>(done) / static_cast<float>(frame.tiles()));
            }
        });
    });
    return film;
}

Film Rasterizer::release_film() { return std::move(state_->film); }

Film render_raster(const Scene& scene, const RenderOptions& options, const ProgressFn& progress, RasterStats* stats) {
    Rasterizer r;
    r.render(scene, options, progress, stats);
    return r.release_film();
}

} // namespace shade
