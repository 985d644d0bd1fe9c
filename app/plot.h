// Plots drawn by shade itself, as SVG: the Fresnel reflectance against the angle of incidence
// (glass, water, the measured metals; the lecture's Real-Time Rendering figure) and the
// spotlight falloff. Every value comes from the shading core.
#pragma once

#include <string>
#include <vector>

namespace shade::app {

/// Fresnel reflectance from 0 to 90 degrees: glass (1.5) and water (1.333), exact dielectric;
/// each measured metal, exact conductor (Rec.709 luminance of its RGB reflectance, drawn in
/// its normal-incidence colour); and gold with the lecture's approximation, dashed.
std::string fresnel_plot_svg();

/// Spot factor against the angle from the axis for a cut-off and several exponents.
std::string spot_plot_svg(float cutoff_degrees, const std::vector<float>& exponents);

} // namespace shade::app
