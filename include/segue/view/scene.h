#pragma once
// What the viewer draws, as plain data (no GL): characters (a skeleton and a clip each, placed
// side by side or overlaid), and per frame a draw list of bones (capsules or lines), joints,
// root trajectories and foot contact markers. The GL renderer (renderer.h) and tests consume it.
//
// Lengths are metres (Character::make converts). Sizes scale with each character's rest height H: solid bones have
// radius 0.16 x length clamped to [0.012 H, 0.035 H]; bones shorter than 0.5% of H (zero offsets,
// finger stubs) are drawn as joints only, so every skeleton family (CMU, Mixamo, Bandai, Truebones,
// the canonical humanoid) looks like a body.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "segue/clip/clip.h"
#include "segue/skeleton/skeleton.h"
#include "segue/clip/skin.h"

namespace segue {

enum class RenderMode { Lines, Solid };

struct Color {
  float r = 1, g = 1, b = 1, a = 1;
};

// Distinct colours for characters side by side: orange, blue, green, purple, yellow, repeating.
Color character_color(int index);

struct Character {
  std::string name;
  Skeleton skeleton;
  Clip clip;
  Color color{0.90f, 0.45f, 0.20f, 1};
  Vec3 offset{};                       // world translation added to the root
  std::vector<std::uint8_t> contacts;  // per frame: bit 0 left foot, bit 1 right foot (may be empty)
  int feet[2] = {-1, -1};              // joints of the left and right foot, or -1
  double height = 1;                   // rest height in metres
  double metres_per_unit = 1;          // of skeleton and clip as stored here: make() converts to metres
  double source_metres_per_unit = 1;   // the file's unit, as guessed by make()
  // The joint that carries the body through the scene, which cameras follow and trajectories
  // trace: joint 0, unless joint 0 stays put and a child of it moves (Bandai Namco's files have a
  // motionless joint_Root at the origin above which Hips travel).
  int body = 0;
  // The body drawn in solid mode: the character's own skinned meshes (bound to `skeleton`'s rest
  // pose, metres), or the procedural mannequin made from the skeleton (skin.h).
  std::shared_ptr<const std::vector<SkinnedMesh>> meshes;
  std::vector<Vec3> rest;   // joint positions in the meshes' bind pose, metres
  std::vector<Quat> bind;   // joint world rotations in that pose; empty: the rest (identity)
  bool own_meshes = false;  // meshes came from a character file, not the mannequin

  // Converts to metres (the unit guessed from the rest height), fills height, feet (through the
  // humanoid joint mapping) and contacts. `meshes` (in the skeleton's unit, bound to its rest
  // pose): the character's own; empty: the mannequin.
  static Character make(std::string name, Skeleton skeleton, Clip clip, Color color = {0.90f, 0.45f, 0.20f, 1}, std::vector<SkinnedMesh> meshes = {});
  int frame_at(double seconds) const;   // clamped to the clip
  Vec3 body_position(int frame) const;  // world position of `body` (offset included)
};

struct SceneOptions {
  RenderMode mode = RenderMode::Solid;
  bool body = true;       // solid mode: draw each character's skinned body (mesh or mannequin)
  bool skeleton = false;  // solid mode with bodies: also draw the skeleton, as lines over them
  bool grid = true, shadow = true, trajectory = true, contacts = true;
  int highlight_character = -1, highlight_joint = -1;  // drawn in the highlight colour
  Color highlight{1.0f, 0.85f, 0.1f, 1};
};

struct DrawList {
  struct Bone {
    Vec3 a, b;
    float radius;
    Color color;
  };
  struct Ball {
    Vec3 center;
    float radius;
    Color color;
  };
  struct Line {
    Vec3 a, b;
    Color color;
  };
  std::vector<Bone> bones;
  std::vector<Ball> balls;
  std::vector<Line> lines;  // trajectories
  // Skinned bodies: meshes in their bind pose and the frame's palette (skin_palette, metres).
  // A mesh with an authored material (material.h) is drawn as its author made it, mixed with
  // `color` by `tint` (0: as authored; highlighting mixes half); the mannequin is drawn in `color`.
  struct Skin {
    std::shared_ptr<const std::vector<SkinnedMesh>> meshes;
    std::vector<float> palette;
    Color color;
    float tint = 0;
  };
  std::vector<Skin> skins;
  // The bodies' stand-in for cheap shadows: capsules along their bones, a little thicker than the
  // skeleton's (RenderStyle::mesh_shadows off draws these instead of the meshes' shadows).
  std::vector<Bone> shadow_bones;
  std::vector<Line> overlay;  // drawn over everything (the skeleton over a body)
  bool lit = true;            // solid: shaded; lines: flat
  Vec3 lo{}, hi{};            // bounds of what is drawn (for the grid and framing)
  double grid_step = 100;     // one metre in the first character's units
};

// The draw list of each character at its frame frames[i] (clamped).
DrawList build_draw_list(const std::vector<Character>& characters, const std::vector<int>& frames, const SceneOptions& options);

// World position of every joint of a character at a frame (offset applied).
std::vector<Vec3> joint_positions(const Character& c, int frame);

}  // namespace segue
