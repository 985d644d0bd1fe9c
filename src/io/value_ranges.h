// The valid ranges of the numbers scene and model files give, one table for every reader: the
// scene reader checks its fields against these, and the model loaders (OBJ/MTL, glTF, Assimp)
// check the same quantities against the same ranges, so that no file passes on a value that
// would make NaN or infinite pixels (docs/models.md#checked-values). Internal to io/.
#pragma once

#include <sstream>
#include <string>

namespace shade::detail {

/// A closed interval; NaN is in none.
struct ValueRange {
    double lo, hi;
    bool contains(double v) const { return v >= lo && v <= hi; }
};

inline constexpr ValueRange kColorRange{0, 1e30};          ///< colours, emission, light colours: >= 0, finite
inline constexpr ValueRange kIntensityRange{0, 1e30};      ///< light and environment intensities
inline constexpr ValueRange kShininessRange{0, 1e6};       ///< the specular exponent (MTL Ns)
inline constexpr ValueRange kCoordinateRange{-1e30, 1e30}; ///< positions, vectors, transform entries
inline constexpr ValueRange kUnitRange{0, 1};              ///< metallic, roughness, opacity
inline constexpr ValueRange kIorRange{1e-3, 100};          ///< index of refraction
inline constexpr ValueRange kConeDegrees{0, 90};           ///< spot cut-off angles, degrees

/// "what: V is out of range, expected a number in [lo, hi]", the readers' one message for it.
inline std::string out_of_range(const std::string& what, double v, ValueRange r) {
    std::ostringstream s;
    s << what << ": " << v << " is out of range, expected a number in [" << r.lo << ", " << r.hi << "]";
    return s.str();
}

} // namespace shade::detail
