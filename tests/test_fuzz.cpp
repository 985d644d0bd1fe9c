// Mutation fuzzing of the loaders: thousands of corrupted scene and OBJ files (bytes flipped,
// inserted, deleted, truncated) must each load or throw InputError; never crash, hang or
// trip a sanitizer. Deterministic (fixed seed) so a failure reproduces.
#include <gtest/gtest.h>

#include <random>

#include "shade/io.h"

using namespace shade;

namespace {
const char* kScene = R"({
  "camera": {"type": "perspective", "position": [0, 2, 5], "look_at": [0, 0, 0], "fov": 40},
  "image": {"width": 32, "height": 24},
  "ambient": [0.1, 0.1, 0.1],
  "lights": [{"type": "spot", "position": [1, 4, 1], "direction": [0, -1, 0], "cutoff": 30, "exponent": 2},
             {"type": "point", "position": [-1, 2, 1], "attenuation": [1, 0, 0.1]}],
  "materials": {"m": {"model": "phong", "diffuse": [0.5, 0.5, 0.5], "specular": 1, "shininess": 10}},
  "objects": [{"shape": "sphere", "radius": 1, "segments": 6, "material": "m", "transform": {"rotate": [10, 0, 1, 0]}},
              {"mesh": "quad.obj"}],
  "render": {"shading": "flat", "spp": 2}
})";
const char* kObj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1 4/1/1\nf -1 -2 -3\n";

std::string mutate(const std::string& s, std::mt19937& rng) {
    std::string m = s;
    const int edits = 1 + static_cast<int>(rng() % 4);
    const char alphabet[] = "{}[],:\"0123456789.-eE+ \n/afnrtuxv\\\x01\xff";
    for (int e = 0; e < edits && !m.empty(); ++e) {
        const std::size_t at = rng() % m.size();
        switch (rng() % 4) {
        case 0:
            m[at] = alphabet[rng() % (sizeof alphabet - 1)];
            break;
        case 1:
            m.insert(at, 1, alphabet[rng() % (sizeof alphabet - 1)]);
            break;
        case 2:
            m.erase(at, 1 + rng() % 8);
            break;
        default:
            m.resize(at);
            break;
        }
    }
    return m;
}
} // namespace

TEST(Fuzz, SceneLoaderSurvivesMutations) {
    std::mt19937 rng(12345);
    int ok = 0, rejected = 0;
    for (int i = 0; i < 3000; ++i) {
        const std::string text = mutate(kScene, rng);
        RenderOptions o;
        try {
            const Scene s = parse_scene(text, "fuzz.json", SHADE_TEST_DATA, o);
            EXPECT_TRUE(s.validate().empty());
            ++ok;
        } catch (const InputError& e) {
            EXPECT_FALSE(e.diagnostics().empty());
            ++rejected;
        }
    }
    EXPECT_GT(rejected, 1000);
    EXPECT_GT(ok, 10);
}

TEST(Fuzz, ObjLoaderSurvivesMutations) {
    std::mt19937 rng(777);
    int rejected = 0;
    for (int i = 0; i < 5000; ++i) {
        const std::string text = mutate(kObj, rng);
        try {
            const Mesh m = parse_obj(text, "fuzz.obj");
            for (auto idx : m.indices) ASSERT_LT(idx, m.positions.size());
        } catch (const InputError& e) {
            EXPECT_FALSE(e.diagnostics().empty());
            ++rejected;
        }
    }
    EXPECT_GT(rejected, 500);
}
