#include "segue/io/gltf.h"

#include <algorithm>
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
  // Skin: inverse bind matrices (column major) undo each joint's rest world translation.
  std::vector<float> ibm;
  for (int j = 0; j < J; ++j) {
    const Vec3 w = world[static_cast<std::size_t>(j)];
    const float mat[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, static_cast<float>(-w.x), static_cast<float>(-w.y), static_cast<float>(-w.z), 1};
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
