// Image outputs: PFM layout (bottom row first, little-endian), EXR and PNG round trips, and
// atomic writes (no partial or temporary files left behind on failure).
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include <stb/stb_image.h>

#include "shade/io.h"

using namespace shade;
namespace fs = std::filesystem;

namespace {
fs::path temp_dir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("shade_test_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}
Film gradient(int w, int h) {
    Film f(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) f.at(x, y) = {x * 0.25f, y * 1.5f, 7.0f + x - y}; // HDR values > 1
    return f;
}
std::size_t file_count(const fs::path& d) {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(d), fs::directory_iterator()));
}
} // namespace

TEST(ImageIo, PfmIsLinearBottomRowFirst) {
    const fs::path d = temp_dir("pfm");
    const Film f = gradient(5, 3);
    write_image(f, d / "a.pfm", {});
    std::ifstream in(d / "a.pfm", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string header = "PF\n5 3\n-1.0\n";
    ASSERT_EQ(bytes.substr(0, header.size()), header);
    float first[3];
    std::memcpy(first, bytes.data() + header.size(), 12);
    EXPECT_EQ(first[1], f.at(0, 2).y); // the first stored row is the bottom one (y = 2)
    EXPECT_EQ(first[2], f.at(0, 2).z);
    const Film back = read_pfm(d / "a.pfm");
    ASSERT_EQ(back.width, 5);
    EXPECT_EQ(std::memcmp(back.pixels.data(), f.pixels.data(), f.pixels.size() * sizeof(Rgb)), 0);
    fs::remove_all(d);
}

TEST(ImageIo, ExrRoundTripIsExact) {
    const fs::path d = temp_dir("exr");
    const Film f = gradient(7, 4);
    write_image(f, d / "a.exr", {3.0f, ToneMap::aces}); // sensor settings do not touch EXR
    const Film back = read_exr(d / "a.exr");
    ASSERT_EQ(back.width, 7);
    ASSERT_EQ(back.height, 4);
    EXPECT_EQ(std::memcmp(back.pixels.data(), f.pixels.data(), f.pixels.size() * sizeof(Rgb)), 0);
    fs::remove_all(d);
}

TEST(ImageIo, PngHoldsTheDevelopedImage) {
    const fs::path d = temp_dir("png");
    Film f(4, 2);
    for (int i = 0; i < 8; ++i) f.pixels[i] = {i * 0.1f, 0.5f, 2.0f};
    const SensorSettings sensor{-0.5f, ToneMap::reinhard};
    write_image(f, d / "a.png", sensor);
    int w = 0, h = 0, n = 0;
    unsigned char* px = stbi_load((d / "a.png").c_str(), &w, &h, &n, 3);
    ASSERT_NE(px, nullptr);
    const Image8 expect = develop(f, sensor);
    EXPECT_EQ(w, 4);
    EXPECT_EQ(h, 2);
    EXPECT_EQ(std::memcmp(px, expect.rgb.data(), expect.rgb.size()), 0);
    stbi_image_free(px);
    fs::remove_all(d);
}

TEST(ImageIo, FailedWritesLeaveNothingBehind) {
    const fs::path d = temp_dir("atomic");
    const Film f = gradient(2, 2);
    EXPECT_THROW(write_image(f, d / "missing_dir" / "a.png", {}), IoError);
    EXPECT_THROW(write_image(f, d / "a.bmp", {}), IoError);
    // The target is a directory: the rename fails, the temporary file is removed.
    fs::create_directories(d / "taken.png" / "x");
    EXPECT_THROW(write_image(f, d / "taken.png", {}), IoError);
    EXPECT_EQ(file_count(d), 1u); // only taken.png/
    fs::remove_all(d);
}

TEST(ImageIo, OverwriteReplacesTheWholeFile) {
    const fs::path d = temp_dir("overwrite");
    write_image(gradient(64, 64), d / "a.pfm", {});
    write_image(gradient(2, 2), d / "a.pfm", {});
    EXPECT_EQ(read_pfm(d / "a.pfm").width, 2);
    EXPECT_EQ(file_count(d), 1u);
    fs::remove_all(d);
}

TEST(ImageIo, ReadersRejectBadFiles) {
    const fs::path d = temp_dir("bad");
    std::ofstream(d / "t.pfm") << "PF\n4 4\n-1.0\nabc";
    EXPECT_THROW(read_pfm(d / "t.pfm"), InputError);
    std::ofstream(d / "n.pfm") << "P6\n4 4\n255\n";
    EXPECT_THROW(read_pfm(d / "n.pfm"), InputError);
    EXPECT_THROW(read_exr(d / "t.pfm"), InputError);
    fs::remove_all(d);
}
