// The model loaders behind load_model (io.h), one per library.
#pragma once

#include "shade/io.h"

namespace shade::detail {

/// What a model's node graph may place in all (each instance of a mesh counted again), and how
/// many node visits its walk may make: a graph that instances one subtree exponentially often
/// is refused while it is walked.
inline constexpr std::size_t kMaxInstancedTriangles = std::size_t(1) << 26;
inline constexpr std::size_t kMaxInstances = std::size_t(1) << 20;
inline constexpr std::size_t kMaxNodeVisits = std::size_t(1) << 22;

/// Counts what a walk of a node graph visits and places; throws InputError naming the file, with
/// the limit passed, as soon as one is.
class InstanceBudget {
  public:
    explicit InstanceBudget(const std::filesystem::path& path) : m_path(path) {}
    /// One node entered.
    void visit() {
        if (++m_visits > kMaxNodeVisits) refuse(kMaxNodeVisits, " node instances");
    }
    /// One mesh of `triangles` placed.
    void add(std::size_t triangles) {
        m_triangles += triangles;
        if (++m_instances > kMaxInstances) refuse(kMaxInstances, " mesh instances");
        if (m_triangles > kMaxInstancedTriangles) refuse(kMaxInstancedTriangles, " triangles");
    }

  private:
    [[noreturn]] void refuse(std::size_t limit, const char* what) const {
        throw InputError(Diagnostic{m_path.string(), 0, 0,
                                    "the node graph places more than " + std::to_string(limit) + what +
                                        " (it instances the same nodes too often)"});
    }
    const std::filesystem::path& m_path;
    std::size_t m_triangles = 0, m_instances = 0, m_visits = 0;
};

/// Throws InputError naming the file (and header line) unless `bytes` is a PLY file whose header
/// is well formed, with element counts up to 2^28, and whose body holds exactly what the header
/// declares (ASCII: numbers token by token; binary: the bytes each property needs).
void check_ply(std::string_view bytes, const std::filesystem::path& path);
/// Throws InputError naming the file and line when a COLLADA document nests elements or nodes
/// (instanced nodes included) deeper than 512, has an instance_node cycle, or expands its node
/// graph to more than kMaxInstances nodes or kMaxInstancedTriangles triangles.
void check_collada(std::string_view xml, const std::filesystem::path& path);

/// glTF 2.0 via tinygltf (docs/models.md#gltf).
Model load_gltf(const std::filesystem::path& path, Warnings* warnings, bool allow_outside_paths);
/// COLLADA, PLY, STL via Assimp (docs/models.md#collada-ply-and-stl).
Model load_assimp(const std::filesystem::path& path, float crease_angle, Warnings* warnings, bool allow_outside_paths);
} // namespace shade::detail
