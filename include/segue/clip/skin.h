#pragma once
// Skinned meshes bound to a skeleton's rest pose, and linear blend skinning.
//
// A mesh is stored in the rest (bind) pose in world coordinates, in the skeleton's length unit.
// segue's rest frames are aligned with the world, so joint j's skinning transform on a frame is
// its world rotation W_j and x -> W_j (x - b_j) + p_j (b_j: rest position, p_j: position on the
// frame). `skin_palette` writes these as 3x4 row-major matrices, what the GPU shader reads.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "segue/clip/clip.h"
#include "segue/clip/material.h"
#include "segue/math/quat.h"
#include "segue/skeleton/skeleton.h"

namespace segue {

struct SkinnedMesh {
  std::string name;
  std::vector<Vec3> positions, normals;  // bind pose, world coordinates
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<std::array<int, 4>> joints;     // per vertex: up to 4 skeleton joints (-1: none)
  std::vector<std::array<float, 4>> weights;  // per vertex: their weights, summing to 1
  // Per vertex or empty: texture coordinates (origin top-left, material.h) and linear RGBA colours.
  std::vector<std::array<float, 2>> uvs;
  std::vector<std::array<float, 4>> colors;
  Material material;
  // Identifies the mesh's contents for caches (GPU buffers): a new number whenever a mesh is
  // made or changed through these functions.
  std::uint64_t id = 0;
};

std::uint64_t next_mesh_id();

// 12 floats per joint: rows of [W_j | p_j - W_j b_j]. A mesh bound to another pose than the rest
// (`bind_rotations` B_j: its joints' world rotations; `rest` then its positions) uses W_j B_j^-1.
void skin_palette(std::span<const Quat> world_rotations, std::span<const Vec3> world_positions, std::span<const Vec3> rest, std::vector<float>& out,
                  std::span<const Quat> bind_rotations = {});

// The mesh's vertices on a frame (CPU reference of the shader).
std::vector<Vec3> skin_positions(const SkinnedMesh& mesh, std::span<const float> palette);

// How high a skinned body's soles stand while its feet are planted: the median, over up to 24
// frames with a foot in contact (`contacts`: per frame, bit 0 left, bit 1 right), of the lowest
// vertex of the body on that frame, in the skeleton's units (0 when no frame has a contact).
// A character retargeted from another body keeps its feet's joints where the source's were, and
// its soles then float or sink by this much. O(24 x (joints + vertices)).
double planted_sole_height(const Skeleton& s, const Clip& clip, std::span<const SkinnedMesh> meshes, std::span<const Vec3> rest,
                           std::span<const std::uint8_t> contacts);

// Scales positions (e.g. to metres) in place.
void scale_mesh(SkinnedMesh& mesh, double factor);

// A mesh with the pose it is bound to: joint world rotations (empty: the rest, all identity) and
// positions. What exporters write as inverse bind matrices and skin_palette takes.
struct Body {
  std::vector<SkinnedMesh> meshes;
  std::vector<Quat> bind_rotations;
  std::vector<Vec3> bind_positions;
};
// The mannequin, a Body made for any skeleton: view/mannequin.h.

}  // namespace segue
