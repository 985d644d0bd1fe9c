// Geometry: normal generation, built-in shapes and the Bezier teapot.
#include <gtest/gtest.h>

#include <cstring>
#include <map>
#include <random>
#include <thread>

#include "geometry/huge_pages.h"
#include "shade/geometry.h"

using namespace shade;

TEST(BuildMesh, BoxStaysFlatFaced) {
    const Mesh box = make_box({2, 2, 2});
    EXPECT_EQ(box.triangle_count(), 12u);
    EXPECT_EQ(box.positions.size(), 24u); // 4 vertices per face, none shared across faces
    for (std::size_t t = 0; t < box.triangle_count(); ++t) {
        const Vec3 a = box.positions[box.indices[3 * t]], b = box.positions[box.indices[3 * t + 1]],
                   c = box.positions[box.indices[3 * t + 2]];
        const Vec3 ng = normalize(cross(b - a, c - a));
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(dot(box.normals[box.indices[3 * t + k]], ng), 1.0f, 1e-6f);
        EXPECT_GT(dot(ng, (a + b + c) / 3.0f), 0.0f); // outward, counter-clockwise
    }
}

TEST(BuildMesh, SmoothAcrossSmallAnglesCreaseAcrossLarge) {
    // Two triangles folded by 20 degrees share an edge: smooth at a 60-degree crease angle,
    // split at 10 degrees.
    const float a = radians(20);
    const std::vector<Vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 0, -1}, {0, std::sin(a), std::cos(a)}};
    const std::vector<MeshCorner> c = {{0, {}}, {1, {}}, {2, {}}, {0, {}}, {3, {}}, {1, {}}};
    EXPECT_EQ(build_mesh(p, c, radians(60)).positions.size(), 4u);
    EXPECT_EQ(build_mesh(p, c, radians(10)).positions.size(), 6u);
}

TEST(BuildMesh, AngleWeighting) {
    // A vertex shared by a right-angle corner of face A (normal +z) and a 45-degree corner of
    // face B (normal +x, within a 100-degree crease): weights pi/2 and pi/4.
    const std::vector<Vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, -1}, {0, 1, -1}};
    const std::vector<MeshCorner> c = {{0, {}}, {1, {}}, {2, {}}, {0, {}}, {4, {}}, {3, {}}};
    const Mesh m = build_mesh(p, c, radians(100));
    const Vec3 n0 = m.normals[m.indices[0]];
    const Vec3 expect = normalize(Vec3{0, 0, 1} * (kPi / 2) + Vec3{-1, 0, 0} * (kPi / 4));
    EXPECT_NEAR(n0.x, expect.x, 1e-5f);
    EXPECT_NEAR(n0.z, expect.z, 1e-5f);
}

TEST(BuildMesh, GivenNormalsAreKeptAndDegenerateTrianglesDropped) {
    const std::vector<Vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}};
    const std::vector<MeshCorner> c = {
        {0, Vec3{0, 0, 2}}, {1, Vec3{1, 0, 1}}, {2, std::nullopt}, {0, {}}, {1, {}}, {3, {}}};
    const Mesh m = build_mesh(p, c, kDefaultCreaseAngle);
    EXPECT_EQ(m.triangle_count(), 1u); // the collinear one is gone
    EXPECT_NEAR(m.normals[m.indices[0]].z, 1.0f, 1e-6f);
    EXPECT_NEAR(m.normals[m.indices[1]].x, std::sqrt(0.5f), 1e-6f);
}

TEST(Sphere, NormalsArePositionOverRadius) {
    const Mesh s = make_sphere(2, 16);
    for (std::size_t i = 0; i < s.positions.size(); ++i) {
        EXPECT_NEAR(length(s.positions[i]), 2.0f, 1e-5f);
        EXPECT_NEAR(dot(s.normals[i], s.positions[i] / 2.0f), 1.0f, 1e-5f);
    }
    for (std::size_t t = 0; t < s.triangle_count(); ++t) {
        const Vec3 a = s.positions[s.indices[3 * t]], b = s.positions[s.indices[3 * t + 1]],
                   c = s.positions[s.indices[3 * t + 2]];
        EXPECT_GT(dot(cross(b - a, c - a), a + b + c), 0.0f) << "triangle " << t << " faces inwards";
    }
}

TEST(Sphere, ClosedSurfaceEveryEdgeSharedTwice) {
    const Mesh s = make_sphere(1, 12);
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
    for (std::size_t t = 0; t < s.triangle_count(); ++t)
        for (int k = 0; k < 3; ++k) ++directed[{s.indices[3 * t + k], s.indices[3 * t + (k + 1) % 3]}];
    for (const auto& [e, count] : directed) {
        EXPECT_EQ(count, 1);
        EXPECT_EQ(directed.count({e.second, e.first}), 1u); // the opposite half-edge exists
    }
}

TEST(Teapot, SizeOrientationAndNormals) {
    const int n = 6;
    const Mesh t = make_teapot(n);
    // 32 patches x n^2 quads x 2, less the degenerate triangles at the lid tip and the bottom centre.
    EXPECT_LE(t.triangle_count(), 32u * n * n * 2);
    EXPECT_GT(t.triangle_count(), 32u * n * n * 2 * 9 / 10);
    const Bounds3 b = t.bounds();
    EXPECT_NEAR(b.lo.y, 0.0f, 1e-5f); // sits on y = 0 (z-up data rotated to y-up)
    EXPECT_NEAR(b.hi.y, 3.15f, 1e-4f);
    // Bezier patches lie in the convex hull of their control points (x in [-3, 3.525]).
    EXPECT_GE(b.lo.x, -3.0f - 1e-5f);
    EXPECT_LE(b.hi.x, 3.525f + 1e-5f);
    EXPECT_GT(b.hi.x, 3.0f); // the spout reaches past x = 3
    // Body points (between handle and spout, away from the lid) have outward normals.
    int body = 0;
    for (std::size_t i = 0; i < t.positions.size(); ++i) {
        const Vec3 p = t.positions[i];
        if (std::abs(p.x) < 1.2f && p.y > 0.3f && p.y < 2.2f) {
            const Vec3 radial = normalize(Vec3{p.x, 0, p.z});
            if (std::hypot(p.x, p.z) > 1.2f) {
                EXPECT_GT(dot(t.normals[i], radial), 0.5f) << "at " << p.x << "," << p.y << "," << p.z;
                ++body;
            }
        }
    }
    EXPECT_GT(body, 10);
    // Winding agrees with the normals everywhere.
    for (std::size_t k = 0; k < t.triangle_count(); ++k) {
        const std::uint32_t* i = &t.indices[3 * k];
        const Vec3 ng = cross(t.positions[i[1]] - t.positions[i[0]], t.positions[i[2]] - t.positions[i[0]]);
        const Vec3 avg = t.normals[i[0]] + t.normals[i[1]] + t.normals[i[2]];
        EXPECT_GT(dot(ng, avg), 0.0f);
    }
}

TEST(Teapot, ExactNormalsMatchFiniteDifferenceOfTheSurface) {
    // Normals at fine tessellation agree with the geometric normal of the tiny triangles.
    const Mesh t = make_teapot(64);
    int checked = 0;
    for (std::size_t k = 0; k < t.triangle_count(); k += 97) {
        const std::uint32_t* i = &t.indices[3 * k];
        const Vec3 ng = normalize(cross(t.positions[i[1]] - t.positions[i[0]], t.positions[i[2]] - t.positions[i[0]]));
        EXPECT_GT(dot(ng, t.normals[i[0]]), 0.95f);
        ++checked;
    }
    EXPECT_GT(checked, 1000);
}

TEST(BuildMesh, TangentsFollowTheTextureAndFlipWhenMirrored) {
    // A square in the xy-plane, u along +x and v down (-y): the tangent is +x, and cross(n, t) * w
    // is texture "up" = +y, so w = +1. Mirroring u (u along -x) turns the tangent and keeps "up".
    const std::vector<Vec3> p = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    const auto corners = [](bool mirror) {
        const auto u = [&](float x) { return mirror ? 1 - x : x; };
        return std::vector<MeshCorner>{{0, {}, Vec2{u(0), 1}}, {1, {}, Vec2{u(1), 1}}, {2, {}, Vec2{u(1), 0}},
                                       {0, {}, Vec2{u(0), 1}}, {2, {}, Vec2{u(1), 0}}, {3, {}, Vec2{u(0), 0}}};
    };
    for (bool mirror : {false, true}) {
        const Mesh m = build_mesh(p, corners(mirror), kDefaultCreaseAngle);
        ASSERT_EQ(m.tangents.size(), m.positions.size());
        for (std::size_t i = 0; i < m.tangents.size(); ++i) {
            const Vec3 t{m.tangents[i].x, m.tangents[i].y, m.tangents[i].z};
            EXPECT_NEAR(t.x, mirror ? -1.0f : 1.0f, 1e-6f);
            EXPECT_NEAR(dot(t, m.normals[i]), 0.0f, 1e-6f);
            const Vec3 up = cross(m.normals[i], t) * m.tangents[i].w;
            EXPECT_NEAR(up.y, 1.0f, 1e-6f);
        }
    }
    EXPECT_TRUE(build_mesh(p, {{0, {}, {}}, {1, {}, {}}, {2, {}, {}}}, 0).tangents.empty()); // no uvs, no tangents
}

// ---- the large-buffer allocators of src/geometry/huge_pages.h --------------------------------
namespace {
bool aligned_2mb(const void* p) { return reinterpret_cast<std::uintptr_t>(p) % (std::uintptr_t{2} << 20) == 0; }
} // namespace

TEST(HugePages, AllocatorGivesAlignedMemoryFromOneMegabyteAndOrdinaryMemoryBelow) {
    detail::HugeVector<float> big(3'000'000); // 12 MB
    EXPECT_TRUE(aligned_2mb(big.data()));
    for (std::size_t i = 0; i < big.size(); ++i) big[i] = static_cast<float>(i);
    detail::HugeVector<float> copy = big; // a second mapping, the same values
    EXPECT_NE(copy.data(), big.data());
    EXPECT_TRUE(aligned_2mb(copy.data()));
    EXPECT_EQ(copy, big);
    big.resize(5'000'000, -1.0f); // grows into a new mapping, keeping the values
    EXPECT_TRUE(aligned_2mb(big.data()));
    EXPECT_EQ(big[2'999'999], 2'999'999.0f);
    EXPECT_EQ(big[4'999'999], -1.0f);
    big.clear();
    big.shrink_to_fit(); // back to the pool
    detail::HugeVector<int> small(100, 7);
    EXPECT_EQ(small[99], 7);
    EXPECT_EQ(detail::HugePageAllocator<int>::mapped(100), 0u);                         // the ordinary allocator
    EXPECT_EQ(detail::HugePageAllocator<float>::mapped(262'144), std::size_t{2} << 20); // 1 MB -> one 2 MB page
}

TEST(HugePages, PoolReusesWhatWasFreedSplittingAndJoiningBlocks) {
    detail::HugePool pool; // (a pool of the test's own, not the process's)
    constexpr std::size_t kPage = detail::kHugePage;
    std::byte* const a = pool.take(4 * kPage);
    EXPECT_TRUE(aligned_2mb(a));
    std::memset(a, 1, 4 * kPage);
    pool.give(a, 4 * kPage);
    EXPECT_EQ(pool.kept(), 4 * kPage);
    std::byte* const b = pool.take(kPage); // the front of the kept block, as it was left
    EXPECT_EQ(b, a);
    EXPECT_EQ(b[kPage - 1], std::byte{1});
    std::byte* const c = pool.take(3 * kPage); // the rest of it
    EXPECT_EQ(c, a + kPage);
    EXPECT_EQ(pool.kept(), 0u);
    pool.give(c, 3 * kPage);
    pool.give(b, kPage); // joined to the block after it: one block of four pages again
    EXPECT_EQ(pool.take(4 * kPage), a);
    pool.give(a, 4 * kPage);
    // Joined to the block before, and to both at once: taken as 1, 1 and 2 pages, given back as
    // the first, the last (apart), the second (after the first), then the third (between).
    std::byte* const p0 = pool.take(kPage);
    std::byte* const p1 = pool.take(kPage);
    std::byte* const p2 = pool.take(2 * kPage);
    ASSERT_EQ(p1, p0 + kPage);
    ASSERT_EQ(p2, p0 + 2 * kPage);
    pool.give(p0, kPage);
    pool.give(p2 + kPage, kPage); // (the second page of p2)
    pool.give(p1, kPage);         // after p0
    pool.give(p2, kPage);         // between p1 and the last page: all four joined
    EXPECT_EQ(pool.kept(), 4 * kPage);
    EXPECT_EQ(pool.take(4 * kPage), a);
    pool.give(a, 4 * kPage);
    // A larger request than any kept block: fresh memory, unless the caller takes less.
    std::byte* const d = pool.take(6 * kPage);
    EXPECT_TRUE(d < a || d >= a + 4 * kPage);
    std::size_t got = 0;
    EXPECT_EQ(pool.take(kPage, 8 * kPage, got), a); // the largest block that holds the least, whole
    EXPECT_EQ(got, 4 * kPage);
    pool.give(a, got);
    pool.give(d, 6 * kPage);
    EXPECT_EQ(pool.kept(), 10 * kPage);
    pool.trim();
    EXPECT_EQ(pool.kept(), 0u);
    // Past its limit the pool unmaps what it is given instead of keeping it.
    std::byte* const big = pool.take(detail::HugePool::kLimit); // (address space only: never touched)
    std::byte* const one = pool.take(kPage);
    pool.give(big, detail::HugePool::kLimit);
    pool.give(one, kPage);
    EXPECT_EQ(pool.kept(), detail::HugePool::kLimit);
    pool.trim();
}

TEST(HugePages, ArenaBlocksAreAlignedDisjointAndSafeFromManyThreads) {
    detail::HugePageArena arena;
    struct Block {
        unsigned char* p;
        std::size_t bytes;
        unsigned char tag;
    };
    std::vector<std::vector<Block>> blocks(4);
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t)
        threads.emplace_back([&, t] {
            std::mt19937 g(static_cast<unsigned>(t));
            for (int k = 0; k < 100; ++k) { // about 100 MB in all: several of the arena's blocks
                const std::size_t bytes = std::uniform_int_distribution<std::size_t>(1, 512 << 10)(g);
                const std::size_t align = std::size_t{1} << std::uniform_int_distribution<int>(0, 6)(g);
                auto* p = static_cast<unsigned char*>(arena.allocate(bytes, align));
                EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p) % align, 0u);
                const auto tag = static_cast<unsigned char>(t * 64 + k % 64);
                std::memset(p, tag, bytes);
                blocks[t].push_back({p, bytes, tag});
            }
        });
    for (auto& th : threads) th.join();
    // Every block still holds its own pattern: no two overlap.
    for (const auto& list : blocks)
        for (const Block& b : list) {
            ASSERT_EQ(b.p[0], b.tag);
            ASSERT_EQ(b.p[b.bytes / 2], b.tag);
            ASSERT_EQ(b.p[b.bytes - 1], b.tag);
        }
    // A request larger than a block gets a mapping of its own.
    auto* huge = static_cast<unsigned char*>(arena.allocate(std::size_t{70} << 20, 64));
    huge[(std::size_t{70} << 20) - 1] = 1;
    EXPECT_TRUE(aligned_2mb(huge));
    // A std::pmr::vector on the arena, as the rasterizer's chunks use it.
    std::pmr::vector<double> v(&arena);
    v.assign(1'000'000, 2.5);
    EXPECT_EQ(v.back(), 2.5);
}
