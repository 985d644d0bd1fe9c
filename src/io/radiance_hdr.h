// The Radiance HDR (RGBE) reader behind read_image and load_environment_image.
#pragma once

#include <string_view>
#include <vector>

#include "shade/color.h"
#include "shade/io.h"

namespace shade::detail {

/// A decoded Radiance picture, top row first.
struct RadianceImage {
    int width = 0, height = 0;
    std::vector<Rgb> pixels;
};

/// Decode a Radiance `.hdr` file (Ward 1991, "Real Pixels", Graphics Gems II; the header,
/// `-Y H +X W` resolution line, flat or run-length encoded RGBE scanlines). Every read is
/// bounds-checked: a truncated or malformed file throws InputError naming `name`; an image
/// wider than `max_width` or taller than `max_height` is refused before any pixel is decoded,
/// and memory grows only with the rows actually decoded.
RadianceImage decode_radiance_hdr(std::string_view bytes, const std::string& name, int max_width, int max_height);

} // namespace shade::detail
