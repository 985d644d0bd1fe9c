// The model loaders behind load_model (io.h), one per library.
#pragma once

#include "shade/io.h"

namespace shade::detail {
/// glTF 2.0 via tinygltf (docs/models.md#gltf).
Model load_gltf(const std::filesystem::path& path, Warnings* warnings, bool allow_outside_paths);
/// COLLADA, PLY, STL via Assimp (docs/models.md#collada-ply-and-stl).
Model load_assimp(const std::filesystem::path& path, float crease_angle, Warnings* warnings, bool allow_outside_paths);
} // namespace shade::detail
