// Image files: PNG (8-bit sRGB through the sensor, via stb_image_write), PFM and OpenEXR (linear
// float radiance, untouched). Every writer encodes into memory first and then writes the file
// atomically, so a failed or interrupted render never leaves a half-written image behind.
#include <atomic>
#include <cstring>
#include <fstream>
#include <sstream>

#include <Imath/half.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfRgbaFile.h>
#include <ImfStdIO.h>
#include <png.h>
#include <stb/stb_image.h>
#include <stb/stb_image_write.h>
#include <unistd.h>
#include <zlib.h>

#include "radiance_hdr.h"
#include "shade/io.h"

namespace shade {

namespace {

void sink_to_string(void* ctx, void* data, int size) {
    static_cast<std::string*>(ctx)->append(static_cast<char*>(data), size);
}

// PNG through libpng of `samples`: 8 or 16 bits per channel (16-bit samples big-endian), 3 or 4
// channels (RGB or RGBA), rows top first.
std::string encode_png(int width, int height, int channels, int bits, const std::uint8_t* samples) {
    std::string out;
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!png || !info) {
        png_destroy_write_struct(&png, &info);
        throw IoError("PNG encoding failed: out of memory");
    }
    const std::size_t row = static_cast<std::size_t>(width) * channels * (bits / 8);
    std::vector<png_bytep> rows(height);
    for (int y = 0; y < height; ++y) rows[y] = const_cast<png_bytep>(samples + row * y);
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        throw IoError("PNG encoding failed");
    }
    png_set_write_fn(
        png, &out,
        [](png_structp p, png_bytep data, png_size_t n) {
            static_cast<std::string*>(png_get_io_ptr(p))->append(reinterpret_cast<char*>(data), n);
        },
        nullptr);
    png_set_IHDR(png, info, width, height, bits, channels == 4 ? PNG_COLOR_TYPE_RGBA : PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_sRGB(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
    // Speed over the last percent of size (docs/performance.md#writing-png): zlib level 1 with
    // run-length matching on the SUB filter's residuals is about 4x faster than libpng's default
    // (level 6, adaptive filters) and, on renders, about as small.
    png_set_compression_level(png, 1);
    png_set_filter(png, 0, PNG_FILTER_SUB);
    png_set_compression_strategy(png, Z_RLE);
    png_set_rows(png, info, rows.data());
    png_write_png(png, info, PNG_TRANSFORM_IDENTITY, nullptr);
    png_destroy_write_struct(&png, &info);
    return out;
}

// JPEG of 8-bit RGB samples, rows top first.
std::string encode_jpeg(int width, int height, const std::uint8_t* rgb, int quality) {
    std::string out;
    if (!stbi_write_jpg_to_func(sink_to_string, &out, width, height, 3, rgb, quality))
        throw IoError("JPEG encoding failed");
    return out;
}

// 8-bit samples (3 or 4 channels; 3 for JPEG) as the display format `ext` names (.png, .jpg).
std::string encode_8bit(const std::string& ext, int width, int height, int channels, const std::uint8_t* samples,
                        const OutputOptions& output) {
    if (ext == ".png") return encode_png(width, height, channels, 8, samples);
    return encode_jpeg(width, height, samples, std::clamp(output.jpeg_quality, 1, 100));
}

// Radiance HDR of the three channels `at(i)` gives for pixel i (RGBE: negatives as 0).
template <class RgbAt> std::string encode_hdr(int width, int height, const RgbAt& at) {
    std::vector<float> rgb;
    const std::size_t n = static_cast<std::size_t>(width) * height;
    rgb.reserve(n * 3);
    for (std::size_t i = 0; i < n; ++i) {
        const Rgb c = at(i);
        rgb.insert(rgb.end(), {std::max(c.x, 0.0f), std::max(c.y, 0.0f), std::max(c.z, 0.0f)});
    }
    std::string out;
    if (!stbi_write_hdr_to_func(sink_to_string, &out, width, height, 3, rgb.data()))
        throw IoError("Radiance HDR encoding failed");
    return out;
}

// PFM (Portable Float Map, P. Debevec's HDRShop format): "PF\n<w> <h>\n<scale>\n" then rows of
// RGB float32, bottom row first; a negative scale means little-endian.
template <class RgbAt> std::string encode_pfm(int width, int height, const RgbAt& at) {
    std::string out = "PF\n" + std::to_string(width) + " " + std::to_string(height) + "\n-1.0\n";
    const std::size_t header = out.size();
    out.resize(header + static_cast<std::size_t>(width) * height * 12);
    char* p = out.data() + header;
    for (int y = height - 1; y >= 0; --y)
        for (int x = 0; x < width; ++x) {
            const Rgb c = at(static_cast<std::size_t>(y) * width + x);
            const float v[3] = {c.x, c.y, c.z};
            std::memcpy(p, v, 12); // x86-64 and aarch64 Linux are little-endian
            p += 12;
        }
    return out;
}

// OpenEXR: R, G, B (and A) channels, 32-bit float or 16-bit half; radiance premultiplied by
// alpha, as EXR defines.
std::string encode_exr(const Film& film, bool half, bool alpha) {
    Imf::StdOSStream stream;
    Imf::Header header(film.width, film.height);
    const Imf::PixelType type = half ? Imf::HALF : Imf::FLOAT;
    const bool with_alpha = alpha && !film.alpha.empty();
    for (const char* ch : {"R", "G", "B"}) header.channels().insert(ch, Imf::Channel(type));
    if (with_alpha) header.channels().insert("A", Imf::Channel(type));
    Imf::OutputFile file(stream, header);
    Imf::FrameBuffer fb;
    const std::size_t n = film.pixels.size();
    std::vector<float> planes(n * 4);
    std::vector<Imath::half> hplanes(half ? n * 4 : 0);
    for (std::size_t i = 0; i < n; ++i) {
        planes[i] = film.pixels[i].x;
        planes[n + i] = film.pixels[i].y;
        planes[2 * n + i] = film.pixels[i].z;
        planes[3 * n + i] = film.alpha.empty() ? 1.0f : film.alpha[i];
    }
    for (std::size_t i = 0; half && i < planes.size(); ++i) hplanes[i] = Imath::half(planes[i]);
    const char* names[4] = {"R", "G", "B", "A"};
    for (int c = 0; c < (with_alpha ? 4 : 3); ++c) {
        char* base =
            half ? reinterpret_cast<char*>(hplanes.data() + c * n) : reinterpret_cast<char*>(planes.data() + c * n);
        const std::size_t es = half ? sizeof(Imath::half) : sizeof(float);
        fb.insert(names[c], Imf::Slice(type, base, es, es * film.width));
    }
    file.setFrameBuffer(fb);
    file.writePixels(film.height);
    return stream.str();
}

} // namespace

std::string encode_display_image(const DisplayImage& image, const std::filesystem::path& path,
                                 const OutputOptions& output, bool dither) {
    const std::string ext = lower_extension(path);
    const bool jpeg = ext == ".jpg" || ext == ".jpeg";
    if (ext != ".png" && !jpeg)
        throw IoError(path.string() + ": a display image is written as .png or .jpg, not '" + ext + "'");
    if (!jpeg && output.png_bits == 16) {
        const std::vector<std::uint16_t> q = quantize16(image, dither);
        std::vector<std::uint8_t> bytes(q.size() * 2); // big-endian samples
        for (std::size_t i = 0; i < q.size(); ++i) {
            bytes[2 * i] = static_cast<std::uint8_t>(q[i] >> 8);
            bytes[2 * i + 1] = static_cast<std::uint8_t>(q[i] & 0xFF);
        }
        return encode_png(image.width, image.height, image.channels(), 16, bytes.data());
    }
    if (jpeg && image.has_alpha) { // JPEG has no alpha: dropped before quantising
        DisplayImage rgb{image.width, image.height, false, {}};
        rgb.values.reserve(image.values.size() / 4 * 3);
        for (std::size_t i = 0; i < image.values.size(); i += 4)
            rgb.values.insert(rgb.values.end(), image.values.begin() + i, image.values.begin() + i + 3);
        return encode_display_image(rgb, path, output, dither);
    }
    return encode_8bit(ext, image.width, image.height, image.channels(), quantize8(image, dither).data(), output);
}

void write_display_image(const DisplayImage& image, const std::filesystem::path& path, const OutputOptions& output,
                         bool dither) {
    write_file_atomic(path, encode_display_image(image, path, output, dither));
}

namespace {
// The layers as one EXR in memory: channels "<name>.R", ... (".R" without a name: "R", ...).
std::string encode_exr_layers(const std::vector<ExrLayer>& layers, const std::filesystem::path& path) {
    if (layers.empty()) throw IoError(path.string() + ": no layers to write");
    const auto size = [](const ExrLayer& l) {
        return std::visit([](const auto* img) { return std::pair(img->width, img->height); }, l.image);
    };
    const auto [w, h] = size(layers[0]);
    try {
        Imf::StdOSStream stream;
        Imf::Header header(w, h);
        Imf::FrameBuffer fb;
        for (const ExrLayer& layer : layers) {
            if (size(layer) != std::pair(w, h)) throw IoError(path.string() + ": layers differ in size");
            // Interleaved floats: a film's Rgb, or a value image's channels (one channel: grey).
            const float* data = nullptr;
            std::size_t stride = 3; // floats per pixel
            bool grey = false;
            if (const Film* const* f = std::get_if<const Film*>(&layer.image)) {
                static_assert(sizeof(Rgb) == 3 * sizeof(float));
                data = reinterpret_cast<const float*>((*f)->pixels.data());
            } else {
                const ValueImage& v = *std::get<const ValueImage*>(layer.image);
                data = v.values.data();
                stride = v.channels.size();
                grey = stride == 1;
            }
            char* base = const_cast<char*>(reinterpret_cast<const char*>(data));
            const char* comp[3] = {"R", "G", "B"};
            for (int c = 0; c < 3; ++c) {
                const std::string ch = layer.name.empty() ? comp[c] : layer.name + "." + comp[c];
                header.channels().insert(ch, Imf::Channel(Imf::FLOAT));
                fb.insert(ch, Imf::Slice(Imf::FLOAT, base + sizeof(float) * (grey ? 0 : c), sizeof(float) * stride,
                                         sizeof(float) * stride * w));
            }
        }
        Imf::OutputFile file(stream, header);
        file.setFrameBuffer(fb);
        file.writePixels(h);
        return stream.str();
    } catch (const IoError&) {
        throw;
    } catch (const std::exception& e) {
        throw IoError(path.string() + ": EXR encoding failed: " + e.what());
    }
}
} // namespace

void write_exr_layers(const std::vector<ExrLayer>& layers, const std::filesystem::path& path) {
    write_file_atomic(path, encode_exr_layers(layers, path));
}

std::string encode_value_image(const ValueImage& image, const std::filesystem::path& path) {
    const std::string ext = lower_extension(path);
    const auto at = [&](std::size_t i) { return image.rgb(i); };
    try {
        if (ext == ".exr") return encode_exr_layers({{"", &image}}, path);
        if (ext == ".pfm") return encode_pfm(image.width, image.height, at);
        if (ext == ".hdr") return encode_hdr(image.width, image.height, at);
    } catch (const IoError&) {
        throw;
    } catch (const std::exception& e) {
        throw IoError(path.string() + ": encoding failed: " + e.what());
    }
    throw IoError(path.string() + ": plain values are written as .exr, .pfm or .hdr, not '" + ext + "'");
}

bool is_hdr_extension(const std::filesystem::path& path) {
    const std::string ext = lower_extension(path);
    return ext == ".exr" || ext == ".hdr" || ext == ".pfm";
}

std::string encode_image(const Film& film, const std::filesystem::path& path, const SensorSettings& sensor,
                         const OutputOptions& output) {
    const std::string ext = lower_extension(path);
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") { // display formats: through the sensor
        const bool png = ext == ".png", alpha = output.alpha && !film.alpha.empty();
        // 8 bits (an 8-bit PNG, a JPEG without alpha) developed and quantised in one pass; the
        // same bytes as through the display image.
        if (png ? output.png_bits != 16 : !alpha)
            return encode_8bit(ext, film.width, film.height, alpha ? 4 : 3, develop8(film, sensor, alpha).data(),
                               output);
        return encode_display_image(develop(film, sensor, output.alpha), path, output, sensor.dither);
    }
    std::string bytes;
    try {
        const auto at = [&](std::size_t i) { return film.pixels[i]; };
        if (ext == ".pfm")
            bytes = encode_pfm(film.width, film.height, at);
        else if (ext == ".hdr")
            bytes = encode_hdr(film.width, film.height, at);
        else if (ext == ".exr")
            bytes = encode_exr(film, output.exr_half, output.alpha);
        else
            throw IoError(path.string() + ": unknown output format '" + ext + "' (expected " +
                          choice_list(kImageExtensions) + ")");
    } catch (const IoError&) {
        throw;
    } catch (const std::exception& e) {
        throw IoError(path.string() + ": encoding failed: " + e.what());
    }
    return bytes;
}

void write_image(const Film& film, const std::filesystem::path& path, const SensorSettings& sensor,
                 const OutputOptions& output) {
    write_file_atomic(path, encode_image(film, path, sensor, output));
}

Film read_pfm(const std::filesystem::path& path) {
    const std::string data = read_text_file(path);
    std::istringstream in(data);
    std::string magic;
    int w = 0, h = 0;
    double scale = 0;
    in >> magic >> w >> h >> scale;
    const auto fail = [&](const std::string& what) { throw InputError(Diagnostic{path.string(), 0, 0, what}); };
    if (!in || (magic != "PF" && magic != "Pf")) fail("not a PFM file (expected 'PF' or 'Pf' header)");
    if (w <= 0 || h <= 0 || w > 65536 || h > 65536 || scale == 0) fail("bad PFM header");
    in.get(); // the single whitespace after the scale
    const int channels = magic == "PF" ? 3 : 1;
    const std::size_t offset = static_cast<std::size_t>(in.tellg());
    const std::size_t need = static_cast<std::size_t>(w) * h * channels * 4;
    if (data.size() < offset + need) fail("truncated PFM data");
    const bool swap = scale > 0; // big-endian data on a little-endian machine
    Film film(w, h);
    const char* p = data.data() + offset;
    for (int y = h - 1; y >= 0; --y)
        for (int x = 0; x < w; ++x) {
            float v[3];
            for (int c = 0; c < channels; ++c, p += 4) {
                char b[4];
                std::memcpy(b, p, 4);
                if (swap) std::swap(b[0], b[3]), std::swap(b[1], b[2]);
                std::memcpy(&v[c], b, 4);
            }
            film.at(x, y) = channels == 3 ? Rgb{v[0], v[1], v[2]} : Rgb{v[0], v[0], v[0]};
        }
    return film;
}

std::variant<Film, DisplayImage> read_image(const std::filesystem::path& path) {
    const std::string ext = lower_extension(path);
    if (ext == ".pfm") return read_pfm(path);
    if (ext == ".exr") return read_exr(path);
    const auto fail = [&](const std::string& what) { throw InputError(Diagnostic{path.string(), 0, 0, what}); };
    if (std::find(std::begin(kImageExtensions), std::end(kImageExtensions), ext) == std::end(kImageExtensions))
        fail("unknown image format '" + ext + "' (expected " + choice_list(kImageExtensions) + ")");
    const std::string bytes = read_file_bytes(path);
    if (ext == ".hdr") {
        detail::RadianceImage img = detail::decode_radiance_hdr(bytes, path.string(), 65536, 16384);
        Film film(img.width, img.height);
        film.pixels = std::move(img.pixels);
        return film;
    }
    const auto* raw = reinterpret_cast<const unsigned char*>(bytes.data());
    if (bytes.size() >= (1u << 31)) fail("image file is too large");
    const int len = static_cast<int>(bytes.size());
    int w = 0, h = 0, n = 0;
    if (!stbi_info_from_memory(raw, len, &w, &h, &n))
        fail(std::string("not a readable image: ") + stbi_failure_reason());
    if (w > 65536 || h > 65536 || static_cast<long long>(w) * h > (1ll << 30)) fail("image is too large");
    DisplayImage image;
    image.width = w;
    image.height = h;
    image.values.resize(static_cast<std::size_t>(w) * h * 3);
    {
        // Display values as stored (16-bit PNGs keep their precision); no linearisation.
        stbi_us* data = stbi_load_16_from_memory(raw, len, &w, &h, &n, 3);
        if (!data) fail(std::string("cannot decode: ") + stbi_failure_reason());
        for (std::size_t i = 0; i < image.values.size(); ++i)
            image.values[i] = static_cast<float>(data[i]) * (1.0f / 65535.0f);
        stbi_image_free(data);
    }
    return image;
}

Film read_exr(const std::filesystem::path& path) {
    try {
        Imf::StdISStream stream;
        stream.str(read_file_bytes(path));
        Imf::InputFile file(stream);
        const Imath::Box2i dw = file.header().dataWindow();
        const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
        Film film(w, h);
        Imf::FrameBuffer fb;
        char* base = reinterpret_cast<char*>(film.pixels.data()) -
                     (static_cast<std::ptrdiff_t>(dw.min.x) + static_cast<std::ptrdiff_t>(dw.min.y) * w) * sizeof(Rgb);
        const std::size_t xs = sizeof(Rgb), ys = sizeof(Rgb) * w;
        fb.insert("R", Imf::Slice(Imf::FLOAT, base + 0, xs, ys));
        fb.insert("G", Imf::Slice(Imf::FLOAT, base + 4, xs, ys));
        fb.insert("B", Imf::Slice(Imf::FLOAT, base + 8, xs, ys));
        file.setFrameBuffer(fb);
        file.readPixels(dw.min.y, dw.max.y);
        return film;
    } catch (const InputError&) {
        throw;
    } catch (const std::exception& e) {
        throw InputError(Diagnostic{path.string(), 0, 0, std::string("cannot read EXR: ") + e.what()});
    }
}

EnvironmentImage load_environment_image(const std::filesystem::path& path) {
    constexpr int kMaxWidth = 32768, kMaxHeight = 16384;
    const auto fail = [&](const std::string& what) { throw InputError(Diagnostic{path.string(), 0, 0, what}); };
    const std::string ext = lower_extension(path);
    if (ext != ".hdr" && ext != ".exr") fail("unknown environment image format '" + ext + "' (expected .hdr or .exr)");
    const std::string bytes = read_file_bytes(path);
    EnvironmentImage img;
    if (ext == ".hdr") {
        detail::RadianceImage hdr = detail::decode_radiance_hdr(bytes, path.string(), kMaxWidth, kMaxHeight);
        img.width = hdr.width;
        img.height = hdr.height;
        img.texels = std::move(hdr.pixels);
    } else {
        try {
            Imf::StdISStream stream;
            stream.str(bytes);
            Imf::RgbaInputFile file(stream);
            const Imath::Box2i dw = file.dataWindow();
            const long w = static_cast<long>(dw.max.x) - dw.min.x + 1, h = static_cast<long>(dw.max.y) - dw.min.y + 1;
            if (w <= 0 || h <= 0 || w > kMaxWidth || h > kMaxHeight)
                fail("image of " + std::to_string(w) + " x " + std::to_string(h) + " is too large or empty");
            std::vector<Imf::Rgba> px(static_cast<std::size_t>(w) * h);
            file.setFrameBuffer(px.data() - dw.min.x - static_cast<std::ptrdiff_t>(dw.min.y) * w, 1,
                                static_cast<std::size_t>(w));
            file.readPixels(dw.min.y, dw.max.y);
            img.width = static_cast<int>(w);
            img.height = static_cast<int>(h);
            img.texels.reserve(px.size());
            for (const Imf::Rgba& p : px) img.texels.push_back({float(p.r), float(p.g), float(p.b)});
        } catch (const InputError&) {
            throw;
        } catch (const std::exception& e) {
            fail(std::string("cannot read the EXR image: ") + e.what());
        }
    }
    for (Rgb& t : img.texels) {
        if (!is_finite(t)) fail("the image has non-finite radiance (NaN or infinity)");
        t = max(t, Rgb{0, 0, 0}); // lossy codecs (DWAA/DWAB) ring slightly below zero
    }
    return img;
}

std::shared_ptr<const Texture> fallback_texture() {
    static const std::shared_ptr<const Texture> t = [] {
        std::vector<Vec4f> texels(64);
        for (int i = 0; i < 64; ++i) texels[i] = ((i % 8) + (i / 8)) % 2 ? Vec4f{1, 0, 1, 1} : Vec4f{0, 0, 0, 1};
        return std::shared_ptr<const Texture>(make_texture(8, 8, std::move(texels)));
    }();
    return t;
}

namespace {
// 8-bit RGBA to linear texels, each output texel the mean of a `step` x `step` block (step 1:
// the image as it is; a power of two when a large texture is downsampled).
std::shared_ptr<const Texture> texture_from_rgba(const unsigned char* px, int w, int h, int step, bool srgb, Wrap wu,
                                                 Wrap wv) {
    const int ow = std::max(w / step, 1), oh = std::max(h / step, 1);
    std::vector<Vec4f> texels(static_cast<std::size_t>(ow) * oh);
    float lut[256];
    for (int i = 0; i < 256; ++i)
        lut[i] = srgb ? srgb_decode(static_cast<float>(i) / 255.0f) : static_cast<float>(i) / 255.0f;
    for (int y = 0; y < oh; ++y)
        for (int x = 0; x < ow; ++x) {
            float sum[4] = {0, 0, 0, 0};
            int count = 0;
            for (int j = y * step; j < std::min((y + 1) * step, h); ++j)
                for (int i = x * step; i < std::min((x + 1) * step, w); ++i, ++count) {
                    const unsigned char* p = px + 4 * (static_cast<std::size_t>(j) * w + i);
                    for (int c = 0; c < 3; ++c) sum[c] += lut[p[c]];
                    sum[3] += static_cast<float>(p[3]) / 255.0f;
                }
            const float k = 1.0f / static_cast<float>(count);
            texels[static_cast<std::size_t>(y) * ow + x] = {sum[0] * k, sum[1] * k, sum[2] * k, sum[3] * k};
        }
    return make_texture(ow, oh, std::move(texels), wu, wv);
}
} // namespace

std::shared_ptr<const Texture> decode_texture(const unsigned char* data, std::size_t size, const std::string& name,
                                              bool srgb, Wrap wrap_u, Wrap wrap_v, Warnings* warnings) {
    int w = 0, h = 0, n = 0;
    const auto warn = [&](const std::string& what) {
        if (warnings) warnings->push_back({name, 0, 0, "texture: " + what + "; using a checkerboard in its place"});
        return fallback_texture();
    };
    if (size > (1u << 31)) return warn("too large");
    const int len = static_cast<int>(size);
    if (!stbi_info_from_memory(data, len, &w, &h, &n))
        return warn(std::string("cannot decode (") + stbi_failure_reason() + ")");
    const long long texels = static_cast<long long>(w) * h;
    if (w <= 0 || h <= 0 || w > 16384 || h > 16384 || texels > kMaxDecodedTexels)
        return warn(std::to_string(w) + " x " + std::to_string(h) + " is too large (at most " +
                    std::to_string(kMaxDecodedTexels) + " texels are decoded)");
    unsigned char* px = stbi_load_from_memory(data, len, &w, &h, &n, 4);
    if (!px) return warn(std::string("cannot decode (") + stbi_failure_reason() + ")");
    int step = 1;
    while (texels / (static_cast<long long>(step) * step) > kMaxTextureTexels) step *= 2;
    if (step > 1 && warnings)
        warnings->push_back({name, 0, 0,
                             "texture of " + std::to_string(w) + " x " + std::to_string(h) + " downsampled to " +
                                 std::to_string(std::max(w / step, 1)) + " x " +
                                 std::to_string(std::max(h / step, 1))});
    auto t = texture_from_rgba(px, w, h, step, srgb, wrap_u, wrap_v);
    stbi_image_free(px);
    return t;
}

std::shared_ptr<const Texture> load_texture(const std::filesystem::path& path, bool srgb, Wrap wrap_u, Wrap wrap_v,
                                            Warnings* warnings) {
    std::string bytes;
    try {
        bytes = read_file_bytes(path);
    } catch (const InputError& e) {
        if (warnings) {
            Diagnostic d = e.diagnostics()[0];
            d.message = "texture: " + d.message + "; using a checkerboard in its place";
            warnings->push_back(d);
        }
        return fallback_texture();
    }
    return decode_texture(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), path.string(), srgb,
                          wrap_u, wrap_v, warnings);
}

} // namespace shade
