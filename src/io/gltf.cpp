#include "segue/io/gltf.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>

#include <sstream>
#include <tiny_gltf.h>  // Debian's libtinygltf2d holds the implementation

#include "segue/base/file.h"
#include "segue/clip/fk.h"
#include "segue/clip/units.h"

namespace segue {

namespace {
// Appends floats to the one buffer and makes a view and an accessor for them.
int add_accessor(tinygltf::Model& m, const std::vector<float>& data, int type, int count, bool minmax = false) {
  auto& buf = m.buffers[0].data;
  while (buf.size() % 4) buf.push_back(0);
  const std::size_t offset = buf.size();
  buf.resize(offset + data.size() * sizeof(float));
  std::memcpy(buf.data() + offset, data.data(), data.size() * sizeof(float));
  tinygltf::BufferView v;
  v.buffer = 0;
  v.byteOffset = offset;
  v.byteLength = data.size() * sizeof(float);
  m.bufferViews.push_back(v);
  tinygltf::Accessor a;
  a.bufferView = static_cast<int>(m.bufferViews.size()) - 1;
  a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  a.count = static_cast<std::size_t>(count);
  a.type = type;
  if (minmax && !data.empty()) {
    a.minValues = {static_cast<double>(*std::min_element(data.begin(), data.end()))};
    a.maxValues = {static_cast<double>(*std::max_element(data.begin(), data.end()))};
  }
  m.accessors.push_back(a);
  return static_cast<int>(m.accessors.size()) - 1;
}
}  // namespace

Status save_glb(const Skeleton& s, const Clip& c, const std::string& path, const GltfExportOptions& o) {
  const int J = s.num_joints(), n = c.num_frames();
  if (J == 0) return Error("glTF export: the skeleton has no joints", path);
  if (c.num_joints() != J) return Error("glTF export: the clip does not match the skeleton", path);
  double unit = o.metres_per_unit;
  if (unit <= 0) unit = guess_metres_per_unit(s);
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "segue";
  m.buffers.resize(1);
  // Nodes: joint j is node j.
  std::vector<Vec3> world(static_cast<std::size_t>(J));
  for (int j = 0; j < J; ++j) {
    tinygltf::Node node;
    node.name = s.name(j);
    const Vec3 off = s.offset(j) * unit;
    node.translation = {off.x, off.y, off.z};
    world[static_cast<std::size_t>(j)] = (s.parent(j) >= 0 ? world[static_cast<std::size_t>(s.parent(j))] : Vec3{}) + off;
    m.nodes.push_back(node);
  }
  std::vector<int> roots;
  for (int j = 0; j < J; ++j) {
    if (s.parent(j) >= 0) m.nodes[static_cast<std::size_t>(s.parent(j))].children.push_back(j);
    else roots.push_back(j);
  }
  // Skin: inverse bind matrices (column major) undo each joint's world transform in the pose the
  // meshes are bound to (the rest: a translation only).
  const Body* body = o.body && !o.body->meshes.empty() ? o.body : nullptr;
  std::vector<float> ibm;
  for (int j = 0; j < J; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    const Quat b = body && !body->bind_rotations.empty() ? body->bind_rotations[uj] : quat_identity();
    const Vec3 w = body && !body->bind_positions.empty() ? body->bind_positions[uj] * unit : world[uj];
    const Quat bi = quat_conj(b);
    const Mat3 r = quat_to_mat3(bi);
    const Vec3 t = quat_rotate(bi, w) * -1.0;
    const float mat[16] = {static_cast<float>(r.m[0][0]), static_cast<float>(r.m[1][0]), static_cast<float>(r.m[2][0]), 0,
                           static_cast<float>(r.m[0][1]), static_cast<float>(r.m[1][1]), static_cast<float>(r.m[2][1]), 0,
                           static_cast<float>(r.m[0][2]), static_cast<float>(r.m[1][2]), static_cast<float>(r.m[2][2]), 0,
                           static_cast<float>(t.x),       static_cast<float>(t.y),       static_cast<float>(t.z),       1};
    ibm.insert(ibm.end(), mat, mat + 16);
  }
  tinygltf::Skin skin;
  skin.name = "skeleton";
  for (int j = 0; j < J; ++j) skin.joints.push_back(j);
  skin.skeleton = roots.front();
  skin.inverseBindMatrices = add_accessor(m, ibm, TINYGLTF_TYPE_MAT4, J);
  m.skins.push_back(skin);
  // The scene: an armature node holding the skeleton's roots.
  tinygltf::Node arm;
  arm.name = "Armature";
  arm.children = roots;
  m.nodes.push_back(arm);
  tinygltf::Scene scene;
  scene.name = "segue";
  scene.nodes = {static_cast<int>(m.nodes.size()) - 1};
  if (body) {
    // One mesh with a primitive per body mesh, on a node of its own (glTF ignores a skinned mesh
    // node's transform), skinned by the skin.
    tinygltf::Mesh mesh;
    mesh.name = "body";
    for (const SkinnedMesh& sm : body->meshes) {
      if (sm.positions.empty() || sm.triangles.empty()) continue;
      std::vector<float> pos, nrm, wts;
      for (std::size_t v = 0; v < sm.positions.size(); ++v) {
        const Vec3 p = sm.positions[v] * unit;
        pos.insert(pos.end(), {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)});
        const Vec3 q = v < sm.normals.size() ? normalize(sm.normals[v], {0, 1, 0}) : Vec3{0, 1, 0};
        nrm.insert(nrm.end(), {static_cast<float>(q.x), static_cast<float>(q.y), static_cast<float>(q.z)});
        for (int k = 0; k < 4; ++k) wts.push_back(sm.joints[v][static_cast<std::size_t>(k)] >= 0 ? sm.weights[v][static_cast<std::size_t>(k)] : 0.0f);
      }
      tinygltf::Primitive prim;
      const int pa = add_accessor(m, pos, TINYGLTF_TYPE_VEC3, static_cast<int>(sm.positions.size()));
      // POSITION needs per-component bounds.
      std::array<double, 3> lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
      for (std::size_t v = 0; v < pos.size(); v += 3)
        for (std::size_t k = 0; k < 3; ++k) {
          lo[k] = std::min(lo[k], static_cast<double>(pos[v + k]));
          hi[k] = std::max(hi[k], static_cast<double>(pos[v + k]));
        }
      m.accessors[static_cast<std::size_t>(pa)].minValues = {lo[0], lo[1], lo[2]};
      m.accessors[static_cast<std::size_t>(pa)].maxValues = {hi[0], hi[1], hi[2]};
      prim.attributes["POSITION"] = pa;
      prim.attributes["NORMAL"] = add_accessor(m, nrm, TINYGLTF_TYPE_VEC3, static_cast<int>(sm.positions.size()));
      prim.attributes["WEIGHTS_0"] = add_accessor(m, wts, TINYGLTF_TYPE_VEC4, static_cast<int>(sm.positions.size()));
      // JOINTS_0 as unsigned shorts, indices as unsigned ints: raw bytes in the same buffer.
      auto raw = [&](const void* data, std::size_t bytes, int component, int type, std::size_t count, int target) {
        auto& buf = m.buffers[0].data;
        while (buf.size() % 4) buf.push_back(0);
        const std::size_t offset = buf.size();
        buf.resize(offset + bytes);
        std::memcpy(buf.data() + offset, data, bytes);
        tinygltf::BufferView bv;
        bv.buffer = 0;
        bv.byteOffset = offset;
        bv.byteLength = bytes;
        bv.target = target;
        m.bufferViews.push_back(bv);
        tinygltf::Accessor a;
        a.bufferView = static_cast<int>(m.bufferViews.size()) - 1;
        a.componentType = component;
        a.count = count;
        a.type = type;
        m.accessors.push_back(a);
        return static_cast<int>(m.accessors.size()) - 1;
      };
      std::vector<std::uint16_t> jts;
      for (const auto& jv : sm.joints)
        for (int k = 0; k < 4; ++k) jts.push_back(static_cast<std::uint16_t>(std::max(0, jv[static_cast<std::size_t>(k)])));
      prim.attributes["JOINTS_0"] = raw(jts.data(), jts.size() * 2, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4, sm.positions.size(), TINYGLTF_TARGET_ARRAY_BUFFER);
      prim.indices = raw(sm.triangles.data(), sm.triangles.size() * 12, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, sm.triangles.size() * 3, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
      prim.mode = TINYGLTF_MODE_TRIANGLES;
      mesh.primitives.push_back(prim);
    }
    if (!mesh.primitives.empty()) {
      m.meshes.push_back(mesh);
      tinygltf::Node mn;
      mn.name = "body";
      mn.mesh = 0;
      mn.skin = 0;
      m.nodes.push_back(mn);
      scene.nodes.push_back(static_cast<int>(m.nodes.size()) - 1);
    }
  }
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  // Animation.
  if (n > 0) {
    std::vector<float> times(static_cast<std::size_t>(n));
    for (int f = 0; f < n; ++f) times[static_cast<std::size_t>(f)] = static_cast<float>(f * c.frame_time());
    const int input = add_accessor(m, times, TINYGLTF_TYPE_SCALAR, n, true);
    tinygltf::Animation anim;
    anim.name = o.animation_name;
    const auto channel = [&](int node, const char* what, const std::vector<float>& values, int type) {
      tinygltf::AnimationSampler sm;
      sm.input = input;
      sm.output = add_accessor(m, values, type, n);
      sm.interpolation = "LINEAR";
      anim.samplers.push_back(sm);
      tinygltf::AnimationChannel ch;
      ch.sampler = static_cast<int>(anim.samplers.size()) - 1;
      ch.target_node = node;
      ch.target_path = what;
      anim.channels.push_back(ch);
    };
    for (int j = 0; j < J; ++j) {
      std::vector<float> q;
      Quat prev{1, 0, 0, 0};
      for (int f = 0; f < n; ++f) {
        Quat r = quat_normalize(c.rotation(f, j));
        if (quat_dot(r, prev) < 0) r = quat_neg(r);  // continuous signs: linear interpolation takes the short way
        prev = r;
        q.insert(q.end(), {static_cast<float>(r.x), static_cast<float>(r.y), static_cast<float>(r.z), static_cast<float>(r.w)});  // glTF: x y z w
      }
      channel(j, "rotation", q, TINYGLTF_TYPE_VEC4);
      bool moves = j == 0;
      for (int f = 0; f < n && !moves; ++f) moves = length(c.translation(f, j) - s.offset(j)) > 1e-9 * (1 + length(s.offset(j)));
      if (moves) {
        std::vector<float> t;
        for (int f = 0; f < n; ++f) {
          const Vec3 p = c.translation(f, j) * unit;
          t.insert(t.end(), {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)});
        }
        channel(j, "translation", t, TINYGLTF_TYPE_VEC3);
      }
    }
    m.animations.push_back(anim);
  }
  tinygltf::TinyGLTF writer;
  std::ostringstream out;
  if (!writer.WriteGltfSceneToStream(&m, out, false, true)) return Error("glTF export: tinygltf could not write the model", path);
  return write_file_atomic(path, out.str());
}

}  // namespace segue
