// Image outputs: PFM layout (bottom row first, little-endian), EXR and PNG round trips, and
// atomic writes (no partial or temporary files left behind on failure).
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <stb/stb_image.h>
#include <sys/stat.h>
#include <type_traits>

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
    SensorSettings sensor{-0.5f, ToneMap::reinhard, INFINITY, false};
    write_image(f, d / "a.png", sensor);
    int w = 0, h = 0, n = 0;
    unsigned char* px = stbi_load((d / "a.png").c_str(), &w, &h, &n, 3);
    ASSERT_NE(px, nullptr);
    const std::vector<std::uint8_t> expect = quantize8(develop(f, sensor), false);
    EXPECT_EQ(w, 4);
    EXPECT_EQ(h, 2);
    EXPECT_EQ(std::memcmp(px, expect.data(), expect.size()), 0);
    stbi_image_free(px);
    // 16 bits per channel.
    write_image(f, d / "b.png", sensor, {16, false, false, 95});
    stbi_us* px16 = stbi_load_16((d / "b.png").c_str(), &w, &h, &n, 3);
    ASSERT_NE(px16, nullptr);
    EXPECT_EQ(n, 3);
    const std::vector<std::uint16_t> expect16 = quantize16(develop(f, sensor), false);
    EXPECT_EQ(std::memcmp(px16, expect16.data(), expect16.size() * 2), 0);
    stbi_image_free(px16);
    // With alpha.
    Film g = f;
    g.alpha.assign(8, 0.5f);
    write_image(g, d / "c.png", sensor, {8, false, true, 95});
    unsigned char* rgba = stbi_load((d / "c.png").c_str(), &w, &h, &n, 0);
    ASSERT_NE(rgba, nullptr);
    EXPECT_EQ(n, 4);
    EXPECT_EQ(rgba[3], 128);
    stbi_image_free(rgba);
    fs::remove_all(d);
}

TEST(ImageIo, HdrJpegAndHalfExr) {
    const fs::path d = temp_dir("formats");
    const Film f = gradient(6, 5);
    write_image(f, d / "a.hdr", {});
    const Film hdr = std::get<Film>(read_image(d / "a.hdr"));
    for (std::size_t i = 0; i < f.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(hdr.pixels[i][c], f.pixels[i][c], 0.01f * f.pixels[i][c] + 1e-6f); // RGBE: ~1%
    write_image(f, d / "a.exr", {}, {8, true, false, 95});
    const Film half = std::get<Film>(read_image(d / "a.exr"));
    for (std::size_t i = 0; i < f.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(half.pixels[i][c], f.pixels[i][c], 1e-3f * f.pixels[i][c] + 1e-6f);
    Film grey(16, 16);
    for (Rgb& c : grey.pixels) c = {0.2f, 0.2f, 0.2f};
    write_image(grey, d / "a.jpg", {0, ToneMap::clamp, INFINITY, false});
    const DisplayImage jpg = std::get<DisplayImage>(read_image(d / "a.jpg"));
    EXPECT_EQ(jpg.width, 16);
    EXPECT_NEAR(jpg.values[3 * 40 + 1], srgb_encode(0.2f), 2.0f / 255); // display values
    fs::remove_all(d);
}

TEST(ImageIo, PngReadsBackAsADisplayImageOfItsCodes) {
    // Every 8-bit code once: the PNG read back is a display image (not a film) whose values are
    // the codes stb_image finds in the file, divided by 255.
    const fs::path d = temp_dir("codes");
    DisplayImage img;
    img.width = 16;
    img.height = 16;
    for (int i = 0; i < 256; ++i)
        for (int c = 0; c < 3; ++c) img.values.push_back(static_cast<float>((i + 85 * c) % 256) / 255.0f);
    write_display_image(img, d / "codes.png", {}, false);
    const auto back = read_image(d / "codes.png");
    ASSERT_TRUE(std::holds_alternative<DisplayImage>(back));
    const DisplayImage& r = std::get<DisplayImage>(back);
    ASSERT_EQ(r.width, 16);
    ASSERT_EQ(r.height, 16);
    EXPECT_FALSE(r.has_alpha);
    int w = 0, h = 0, n = 0;
    unsigned char* raw = stbi_load((d / "codes.png").c_str(), &w, &h, &n, 3);
    ASSERT_NE(raw, nullptr);
    ASSERT_EQ(r.values.size(), 768u);
    for (std::size_t i = 0; i < r.values.size(); ++i) {
        EXPECT_EQ(raw[i], (i / 3 + 85 * (i % 3)) % 256); // the codes written
        EXPECT_FLOAT_EQ(r.values[i], raw[i] / 255.0f);
    }
    stbi_image_free(raw);
    // HDR formats still give films.
    write_image(gradient(2, 2), d / "g.pfm", {});
    EXPECT_TRUE(std::holds_alternative<Film>(read_image(d / "g.pfm")));
    fs::remove_all(d);
}

TEST(ImageIo, ExrLayers) {
    const fs::path d = temp_dir("layers");
    const Film a = gradient(3, 2), b = gradient(3, 2);
    write_exr_layers({{"normal", &a}, {"depth", &b}}, d / "l.exr");
    EXPECT_TRUE(fs::exists(d / "l.exr"));
    EXPECT_THROW(write_exr_layers({}, d / "m.exr"), IoError);
    fs::remove_all(d);
}

// A value image is not radiance: neither the sensor nor the radiance writer takes one (a
// conversion added to either would make this file fail to compile).
static_assert(!std::is_invocable_v<decltype(&develop), const ValueImage&, const SensorSettings&, bool>);
static_assert(!std::is_invocable_v<decltype(&encode_image), const ValueImage&, const fs::path&, const SensorSettings&,
                                   const OutputOptions&>);
static_assert(std::is_invocable_v<decltype(&encode_value_image), const ValueImage&, const fs::path&>);

namespace {
// The float channels `names` of an EXR file, read with OpenEXR itself (not our reader), a plane each.
std::vector<std::vector<float>> exr_channels(const fs::path& file, const std::vector<std::string>& names, int& w,
                                             int& h) {
    Imf::InputFile in(file.c_str());
    const Imath::Box2i dw = in.header().dataWindow();
    w = dw.max.x - dw.min.x + 1;
    h = dw.max.y - dw.min.y + 1;
    std::vector<std::vector<float>> planes(names.size(), std::vector<float>(static_cast<std::size_t>(w) * h));
    Imf::FrameBuffer fb;
    for (std::size_t c = 0; c < names.size(); ++c) {
        const Imf::Channel* ch = in.header().channels().findChannel(names[c]);
        EXPECT_TRUE(ch && ch->type == Imf::FLOAT) << names[c];
        fb.insert(names[c],
                  Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(planes[c].data()), sizeof(float), sizeof(float) * w));
    }
    in.setFrameBuffer(fb);
    in.readPixels(dw.min.y, dw.max.y);
    return planes;
}
bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }
} // namespace

TEST(ImageIo, ValueImagesKeepNegativeAndLargeValuesExactlyInExr) {
    // Plain values (normals, depth, variance) pass no sensor and no clamp: negative values, values
    // above 1, tiny and huge ones and -0 come back bit for bit; a one-channel image as grey.
    const fs::path d = temp_dir("values");
    ValueImage normal(2, 2, {"x", "y", "z"});
    normal.values = {-1, 0.5f, 2.75f, -0.0f, 1e-30f, -3e7f, 1.0f, -0.25f, 1e30f, 0.3f, -1e-3f, 65504.5f};
    ValueImage depth(2, 2, {"depth"});
    depth.values = {-4.5f, 0, 123.456f, 1.5f};
    depth.coverage = {1, 0, 0.5f, 1}; // not a channel of the file: the values are written as stored
    write_exr_layers({{"normal", &normal}, {"depth", &depth}}, d / "v.exr");
    int w = 0, h = 0;
    const auto p =
        exr_channels(d / "v.exr", {"normal.R", "normal.G", "normal.B", "depth.R", "depth.G", "depth.B"}, w, h);
    ASSERT_EQ(w, 2);
    ASSERT_EQ(h, 2);
    for (std::size_t i = 0; i < 4; ++i)
        for (std::size_t c = 0; c < 3; ++c) {
            EXPECT_TRUE(same_bits(p[c][i], normal.values[3 * i + c])) << i << " " << c << ": " << p[c][i];
            EXPECT_TRUE(same_bits(p[3 + c][i], depth.values[i])) << i << " " << c << ": " << p[3 + c][i];
        }
    // One value image alone: R, G, B without a layer name; PFM likewise untouched.
    write_file_atomic(d / "n.exr", encode_value_image(normal, d / "n.exr"));
    const auto q = exr_channels(d / "n.exr", {"R", "G", "B"}, w, h);
    for (std::size_t i = 0; i < 4; ++i)
        for (std::size_t c = 0; c < 3; ++c) EXPECT_TRUE(same_bits(q[c][i], normal.values[3 * i + c]));
    write_file_atomic(d / "n.pfm", encode_value_image(normal, d / "n.pfm"));
    const Film pfm = read_pfm(d / "n.pfm");
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 2; ++x)
            for (int c = 0; c < 3; ++c) EXPECT_TRUE(same_bits(pfm.at(x, y)[c], normal.values[3 * (2 * y + x) + c]));
    // No display format takes plain values (aov_display_image makes them showable first).
    EXPECT_THROW(encode_value_image(normal, d / "n.png"), IoError);
    fs::remove_all(d);
}

TEST(ImageIo, FailedWritesLeaveNothingBehind) {
    const fs::path d = temp_dir("atomic");
    const Film f = gradient(2, 2);
    EXPECT_THROW(write_image(f, d / "missing_dir" / "a.png", {}), IoError);
    EXPECT_THROW(write_image(f, d / "a.bmp", {}), IoError);
    EXPECT_THROW(read_image(d / "a.bmp"), InputError);
    // The target is a directory: the rename fails, the temporary file is removed.
    fs::create_directories(d / "taken.png" / "x");
    EXPECT_THROW(write_image(f, d / "taken.png", {}), IoError);
    EXPECT_EQ(file_count(d), 1u); // only taken.png/
    fs::remove_all(d);
}

// The one writer (src/io/output_file.cpp): several files all or nothing, never over a FIFO or a
// folder, a symbolic link replaced rather than followed, temporaries removed by
// remove_partial_outputs.
TEST(ImageIo, AtomicWriterAllOrNothing) {
    const fs::path d = temp_dir("all_or_nothing");
    fs::create_directories(d / "b.txt");
    EXPECT_THROW(write_files_atomic({{d / "a.txt", "first"}, {d / "b.txt", "second"}}), IoError);
    EXPECT_FALSE(fs::exists(d / "a.txt")); // a.txt could have been written, but b.txt could not
    EXPECT_EQ(file_count(d), 1u);          // only b.txt/: no temporary file
    write_files_atomic({{d / "a.txt", "first"}, {d / "c.txt", "third"}});
    std::ifstream a(d / "a.txt"), c(d / "c.txt");
    std::string sa, sc;
    std::getline(a, sa);
    std::getline(c, sc);
    EXPECT_EQ(sa, "first");
    EXPECT_EQ(sc, "third");
    fs::remove_all(d);
}

TEST(ImageIo, AtomicWriterRefusesSpecialFilesAndReplacesLinks) {
    const fs::path d = temp_dir("special");
    ASSERT_EQ(::mkfifo((d / "fifo").c_str(), 0600), 0);
    EXPECT_THROW(write_file_atomic(d / "fifo", "x"), IoError);
    EXPECT_TRUE(fs::is_fifo(d / "fifo"));
    EXPECT_THROW(check_output_path(d), IoError);                     // a folder
    EXPECT_THROW(check_output_path(d / "no" / "such.png"), IoError); // its folder is missing
    EXPECT_NO_THROW(check_output_path(d / "new.png"));
    // A link to a file elsewhere: the link is replaced, the file it points at is untouched.
    { std::ofstream(d / "target") << "keep"; }
    fs::create_symlink(d / "target", d / "link");
    write_file_atomic(d / "link", "new");
    EXPECT_FALSE(fs::is_symlink(d / "link"));
    std::ifstream t(d / "target");
    std::string s;
    std::getline(t, s);
    EXPECT_EQ(s, "keep");
    EXPECT_EQ(file_count(d), 3u); // fifo, target, link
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
