// Image comparison: RMSE, PSNR, SSIM and the maximum error between two images of equal size, and
// a heat map of their difference. Two films compare their linear radiance, two display images
// their display values (the CLI decides, docs/cli.md#shade-compare); alpha is not compared.
#pragma once

#include "shade/image.h"

namespace shade {

/// How far `test` is from `reference`.
struct ImageDifference {
    double rmse = 0;      ///< sqrt(mean over pixels and channels of (a - b)^2)
    double psnr = 0;      ///< 20 log10(peak / rmse) in dB; infinite for identical images
    double ssim = 1;      ///< mean SSIM of the Rec.709 luminance (Wang et al. 2004), 11x11 Gaussian, sigma 1.5
    double max_error = 0; ///< largest |a - b| over pixels and channels; NaN when any difference is NaN
};

/// Compare two films (or two display images) of the same size. `peak` is the signal range L of PSNR and SSIM (1 for
/// display values). Images smaller than the 11x11 window use one window over the whole image.
/// Throws std::invalid_argument when the sizes differ.
ImageDifference compare_images(const Film& reference, const Film& test, float peak);
ImageDifference compare_images(const DisplayImage& reference, const DisplayImage& test, float peak);

/// A heat map of max-over-channels |a - b| / scale, through a black-purple-red-yellow-white ramp:
/// display values, opaque, to write with write_display_image. Pixels beyond the smaller image stay black.
DisplayImage difference_heatmap(const Film& a, const Film& b, float scale);
DisplayImage difference_heatmap(const DisplayImage& a, const DisplayImage& b, float scale);

} // namespace shade
