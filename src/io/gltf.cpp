#include "segue/io/gltf.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <map>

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

// Appends raw bytes to the one buffer (4-byte aligned) with a view and an accessor for them:
// JOINTS_0 as unsigned shorts, indices as unsigned ints.
int add_raw_accessor(tinygltf::Model& m, const void* data, std::size_t bytes, int component, int type, std::size_t count, int target) {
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
}

// One save_glb: the joints as nodes (joint j is node j), the skin, the body's meshes, the
// animation, in metres.
class GlbWriter {
 public:
  GlbWriter(const Skeleton& s, const Clip& c, const GltfExportOptions& o, double unit) : s_(s), c_(c), o_(o), unit_(unit), J_(s.num_joints()) {
    m_.asset.version = "2.0";
    m_.asset.generator = "segue";
    m_.buffers.resize(1);
  }

  std::string write() {
    add_joint_nodes();
    add_skin();
    tinygltf::Scene scene = armature_scene();
    if (const Body* body = o_.body && !o_.body->meshes.empty() ? o_.body : nullptr) add_body(*body, scene);
    m_.scenes.push_back(scene);
    m_.defaultScene = 0;
    if (c_.num_frames() > 0) add_animation();
    tinygltf::TinyGLTF writer;
    std::ostringstream out;
    if (!writer.WriteGltfSceneToStream(&m_, out, false, true)) return {};
    return out.str();
  }

 private:
  void add_joint_nodes() {
    world_.resize(J_);
    for (int j = 0; j < J_; ++j) {
      tinygltf::Node node;
      node.name = s_.name(j);
      const Vec3 off = s_.offset(j) * unit_;
      node.translation = {off.x, off.y, off.z};
      world_[j] = (s_.parent(j) >= 0 ? world_[s_.parent(j)] : Vec3{}) + off;
      m_.nodes.push_back(node);
    }
    for (int j = 0; j < J_; ++j) {
      if (s_.parent(j) >= 0)
        m_.nodes[s_.parent(j)].children.push_back(j);
      else
        roots_.push_back(j);
    }
  }

  // Inverse bind matrices (column major) undo each joint's world transform in the pose the
  // meshes are bound to (the rest: a translation only).
  void add_skin() {
    const Body* body = o_.body && !o_.body->meshes.empty() ? o_.body : nullptr;
    std::vector<float> ibm;
    for (int j = 0; j < J_; ++j) {
      const Quat b = body && !body->bind_rotations.empty() ? body->bind_rotations[j] : quat_identity();
      const Vec3 w = body && !body->bind_positions.empty() ? body->bind_positions[j] * unit_ : world_[j];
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
    for (int j = 0; j < J_; ++j) skin.joints.push_back(j);
    skin.skeleton = roots_.front();
    skin.inverseBindMatrices = add_accessor(m_, ibm, TINYGLTF_TYPE_MAT4, J_);
    m_.skins.push_back(skin);
  }

  // The scene: an armature node holding the skeleton's roots.
  tinygltf::Scene armature_scene() {
    tinygltf::Node arm;
    arm.name = "Armature";
    arm.children = roots_;
    m_.nodes.push_back(arm);
    tinygltf::Scene scene;
    scene.name = "segue";
    scene.nodes = {static_cast<int>(m_.nodes.size()) - 1};
    return scene;
  }

  // One glTF mesh per body mesh, under the body mesh's name, each on a node of its own (glTF
  // ignores a skinned mesh node's transform) skinned by the skin, with its material.
  void add_body(const Body& body, tinygltf::Scene& scene) {
    for (const SkinnedMesh& sm : body.meshes) {
      if (sm.positions.empty() || sm.triangles.empty()) continue;
      tinygltf::Mesh mesh;
      mesh.name = sm.name.empty() ? "body" : sm.name;
      mesh.primitives.push_back(primitive(sm));
      mesh.primitives.back().material = material(sm.material);
      m_.meshes.push_back(mesh);
      tinygltf::Node mn;
      mn.name = mesh.name;
      mn.mesh = static_cast<int>(m_.meshes.size()) - 1;
      mn.skin = 0;
      m_.nodes.push_back(mn);
      scene.nodes.push_back(static_cast<int>(m_.nodes.size()) - 1);
    }
  }

  // The material's index, written once per distinct look. A mesh without an authored look (the
  // mannequin) gets a plain one in segue's character colour.
  int material(const Material& mt) {
    tinygltf::Material g;
    g.name = mt.name.empty() ? "material" : mt.name;
    auto& pbr = g.pbrMetallicRoughness;
    if (mt.authored) {
      pbr.baseColorFactor = {mt.base_color[0], mt.base_color[1], mt.base_color[2], mt.base_color[3]};
      g.doubleSided = mt.double_sided;
      g.alphaMode = alpha_mode_name(mt.alpha_mode);
      if (mt.alpha_mode == AlphaMode::Mask) g.alphaCutoff = mt.alpha_cutoff;
      if (mt.texture) pbr.baseColorTexture.index = texture(*mt.texture);
    } else {
      pbr.baseColorFactor = {0.79, 0.17, 0.03, 1};  // linear of the viewer's orange (0.90, 0.45, 0.20)
      g.doubleSided = true;
    }
    pbr.metallicFactor = 0;  // characters are not metal; glTF's default (1) would draw them dark
    pbr.roughnessFactor = 0.7;
    for (std::size_t i = 0; i < m_.materials.size(); ++i)
      if (m_.materials[i] == g) return static_cast<int>(i);
    m_.materials.push_back(g);
    return static_cast<int>(m_.materials.size()) - 1;
  }

  // The texture's index: the image's bytes in the binary buffer, unchanged, once per image.
  int texture(const Texture& t) {
    if (auto it = textures_.find(t.id); it != textures_.end()) return it->second;
    auto& buf = m_.buffers[0].data;
    while (buf.size() % 4) buf.push_back(0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = buf.size();
    v.byteLength = t.bytes.size();
    buf.insert(buf.end(), t.bytes.begin(), t.bytes.end());
    m_.bufferViews.push_back(v);
    tinygltf::Image im;
    im.name = t.name;
    im.mimeType = t.mime_type;
    im.bufferView = static_cast<int>(m_.bufferViews.size()) - 1;
    m_.images.push_back(im);
    if (m_.samplers.empty()) {
      tinygltf::Sampler sampler;  // repeat, linear, mipmapped: glTF's defaults, said outright
      sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
      sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
      m_.samplers.push_back(sampler);
    }
    tinygltf::Texture tex;
    tex.source = static_cast<int>(m_.images.size()) - 1;
    tex.sampler = 0;
    m_.textures.push_back(tex);
    return textures_[t.id] = static_cast<int>(m_.textures.size()) - 1;
  }

  tinygltf::Primitive primitive(const SkinnedMesh& sm) {
    std::vector<float> pos, nrm, wts;
    for (std::size_t v = 0; v < sm.positions.size(); ++v) {
      const Vec3 p = sm.positions[v] * unit_;
      pos.insert(pos.end(), {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)});
      const Vec3 q = v < sm.normals.size() ? normalize(sm.normals[v], {0, 1, 0}) : Vec3{0, 1, 0};
      nrm.insert(nrm.end(), {static_cast<float>(q.x), static_cast<float>(q.y), static_cast<float>(q.z)});
      for (int k = 0; k < 4; ++k) wts.push_back(sm.joints[v][k] >= 0 ? sm.weights[v][k] : 0.0f);
    }
    tinygltf::Primitive prim;
    const int count = static_cast<int>(sm.positions.size());
    const int pa = add_accessor(m_, pos, TINYGLTF_TYPE_VEC3, count);
    // POSITION needs per-component bounds.
    std::array<double, 3> lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (std::size_t v = 0; v < pos.size(); v += 3)
      for (std::size_t k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], static_cast<double>(pos[v + k]));
        hi[k] = std::max(hi[k], static_cast<double>(pos[v + k]));
      }
    m_.accessors[pa].minValues = {lo[0], lo[1], lo[2]};
    m_.accessors[pa].maxValues = {hi[0], hi[1], hi[2]};
    prim.attributes["POSITION"] = pa;
    prim.attributes["NORMAL"] = add_accessor(m_, nrm, TINYGLTF_TYPE_VEC3, count);
    prim.attributes["WEIGHTS_0"] = add_accessor(m_, wts, TINYGLTF_TYPE_VEC4, count);
    if (sm.uvs.size() == sm.positions.size()) {  // both glTF's and segue's UVs start top-left
      std::vector<float> uv;
      uv.reserve(sm.uvs.size() * 2);
      for (const auto& t : sm.uvs) uv.insert(uv.end(), {t[0], t[1]});
      prim.attributes["TEXCOORD_0"] = add_accessor(m_, uv, TINYGLTF_TYPE_VEC2, count);
    }
    if (sm.colors.size() == sm.positions.size()) {
      std::vector<float> col;
      col.reserve(sm.colors.size() * 4);
      for (const auto& c : sm.colors) col.insert(col.end(), {c[0], c[1], c[2], c[3]});
      prim.attributes["COLOR_0"] = add_accessor(m_, col, TINYGLTF_TYPE_VEC4, count);
    }
    std::vector<std::uint16_t> jts;
    for (const auto& jv : sm.joints)
      for (int k = 0; k < 4; ++k) jts.push_back(static_cast<std::uint16_t>(std::max(0, jv[k])));
    prim.attributes["JOINTS_0"] = add_raw_accessor(m_, jts.data(), jts.size() * 2, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4,
                                                   sm.positions.size(), TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.indices = add_raw_accessor(m_, sm.triangles.data(), sm.triangles.size() * 12, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                                    sm.triangles.size() * 3, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    return prim;
  }

  // Every joint's rotation; the translation of the root and of any joint that moves off its offset.
  void add_animation() {
    const int n = c_.num_frames();
    std::vector<float> times(n);
    for (int f = 0; f < n; ++f) times[f] = static_cast<float>(f * c_.frame_time());
    const int input = add_accessor(m_, times, TINYGLTF_TYPE_SCALAR, n, true);
    tinygltf::Animation anim;
    anim.name = o_.animation_name;
    const auto channel = [&](int node, const char* what, const std::vector<float>& values, int type) {
      tinygltf::AnimationSampler sm;
      sm.input = input;
      sm.output = add_accessor(m_, values, type, n);
      sm.interpolation = "LINEAR";
      anim.samplers.push_back(sm);
      tinygltf::AnimationChannel ch;
      ch.sampler = static_cast<int>(anim.samplers.size()) - 1;
      ch.target_node = node;
      ch.target_path = what;
      anim.channels.push_back(ch);
    };
    for (int j = 0; j < J_; ++j) {
      std::vector<float> q;
      Quat prev{1, 0, 0, 0};
      for (int f = 0; f < n; ++f) {
        Quat r = quat_normalize(c_.rotation(f, j));
        if (quat_dot(r, prev) < 0) r = quat_neg(r);  // continuous signs: linear interpolation takes the short way
        prev = r;
        q.insert(q.end(), {static_cast<float>(r.x), static_cast<float>(r.y), static_cast<float>(r.z), static_cast<float>(r.w)});  // glTF: x y z w
      }
      channel(j, "rotation", q, TINYGLTF_TYPE_VEC4);
      bool moves = j == 0;
      for (int f = 0; f < n && !moves; ++f) moves = length(c_.translation(f, j) - s_.offset(j)) > 1e-9 * (1 + length(s_.offset(j)));
      if (!moves) continue;
      std::vector<float> t;
      for (int f = 0; f < n; ++f) {
        const Vec3 p = c_.translation(f, j) * unit_;
        t.insert(t.end(), {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)});
      }
      channel(j, "translation", t, TINYGLTF_TYPE_VEC3);
    }
    m_.animations.push_back(anim);
  }

  const Skeleton& s_;
  const Clip& c_;
  const GltfExportOptions& o_;
  const double unit_;
  const int J_;
  tinygltf::Model m_;
  std::vector<Vec3> world_;                // joint positions at rest, metres
  std::map<std::uint64_t, int> textures_;  // Texture::id -> glTF texture
  std::vector<int> roots_;
};

}  // namespace

Status save_glb(const Skeleton& s, const Clip& c, const std::string& path, const GltfExportOptions& o) {
  if (s.num_joints() == 0) return Error("glTF export: the skeleton has no joints", path);
  if (c.num_joints() != s.num_joints()) return Error("glTF export: the clip does not match the skeleton", path);
  const double unit = o.metres_per_unit > 0 ? o.metres_per_unit : guess_metres_per_unit(s);
  const std::string bytes = GlbWriter(s, c, o, unit).write();
  if (bytes.empty()) return Error("glTF export: tinygltf could not write the model", path);
  return write_file_atomic(path, bytes);
}

}  // namespace segue
