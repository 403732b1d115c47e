#include "segue/io/scene.h"

#include <assimp/scene.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <string_view>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "segue/base/file.h"
#include "segue/base/memory.h"
#include "segue/base/text.h"
#include "assimp_import.h"
#include "detail/scene_materials.h"

extern char** environ;

namespace segue {

namespace {

// A rigid transform with a uniform scale taken out (node transforms may scale: FBX unit scales).
struct Xf {
  double m[4][4];
};
Xf from_ai(const aiMatrix4x4& a) {
  const float* p = &a.a1;
  Xf x{};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) x.m[r][c] = p[r * 4 + c];
  return x;
}
Xf mul(const Xf& a, const Xf& b) {
  Xf x{};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += a.m[r][k] * b.m[k][c];
      x.m[r][c] = s;
    }
  return x;
}
Xf identity_xf() {
  Xf x{};
  for (int i = 0; i < 4; ++i) x.m[i][i] = 1;
  return x;
}
// Inverse of an affine matrix (3x3 part inverted in general).
Xf inverse(const Xf& a) {
  const auto& m = a.m;
  const double det =
      m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  Xf x = identity_xf();
  if (std::abs(det) < 1e-300) return x;
  const double id = 1.0 / det;
  x.m[0][0] = (m[1][1] * m[2][2] - m[1][2] * m[2][1]) * id;
  x.m[0][1] = (m[0][2] * m[2][1] - m[0][1] * m[2][2]) * id;
  x.m[0][2] = (m[0][1] * m[1][2] - m[0][2] * m[1][1]) * id;
  x.m[1][0] = (m[1][2] * m[2][0] - m[1][0] * m[2][2]) * id;
  x.m[1][1] = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) * id;
  x.m[1][2] = (m[0][2] * m[1][0] - m[0][0] * m[1][2]) * id;
  x.m[2][0] = (m[1][0] * m[2][1] - m[1][1] * m[2][0]) * id;
  x.m[2][1] = (m[0][1] * m[2][0] - m[0][0] * m[2][1]) * id;
  x.m[2][2] = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) * id;
  for (int r = 0; r < 3; ++r) x.m[r][3] = -(x.m[r][0] * m[0][3] + x.m[r][1] * m[1][3] + x.m[r][2] * m[2][3]);
  return x;
}
Vec3 position(const Xf& x) { return {x.m[0][3], x.m[1][3], x.m[2][3]}; }
Vec3 apply_point(const Xf& x, Vec3 v) {
  return {x.m[0][0] * v.x + x.m[0][1] * v.y + x.m[0][2] * v.z + x.m[0][3], x.m[1][0] * v.x + x.m[1][1] * v.y + x.m[1][2] * v.z + x.m[1][3],
          x.m[2][0] * v.x + x.m[2][1] * v.y + x.m[2][2] * v.z + x.m[2][3]};
}
// The rotation of the 3x3 part (columns normalized: scale removed).
Quat rotation(const Xf& x) {
  Vec3 c[3];
  for (int k = 0; k < 3; ++k) c[k] = normalize(Vec3{x.m[0][k], x.m[1][k], x.m[2][k]}, Vec3{k == 0 ? 1.0 : 0.0, k == 1 ? 1.0 : 0.0, k == 2 ? 1.0 : 0.0});
  return quat_from_mat3({{{c[0].x, c[1].x, c[2].x}, {c[0].y, c[1].y, c[2].y}, {c[0].z, c[1].z, c[2].z}}});
}
Xf trs(Vec3 t, Quat r, Vec3 s) {
  const Mat3 R = quat_to_mat3(r);
  Xf x = identity_xf();
  const double sc[3] = {s.x, s.y, s.z};
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) x.m[i][k] = R.m[i][k] * sc[k];
  x.m[0][3] = t.x;
  x.m[1][3] = t.y;
  x.m[2][3] = t.z;
  return x;
}

Vec3 vec_of(const aiVectorKey& k) { return {k.mValue.x, k.mValue.y, k.mValue.z}; }
Quat quat_of(const aiQuatKey& k) { return quat_normalize({k.mValue.w, k.mValue.x, k.mValue.y, k.mValue.z}); }

}  // namespace

bool is_scene_file(const std::string& path) {
  const std::string e = lower_extension(path);
  return e == ".fbx" || e == ".gltf" || e == ".glb";
}

namespace {
// `images_beside`: the character's own folder holds its image files (false when read from memory).
Result<SceneMotion> from_scene(const aiScene* sc, const std::string& path, bool images_beside = true);
// The importer settings every read uses.
using detail::configure_assimp;
using detail::kAssimpFlags;
}  // namespace

namespace {
Result<SceneMotion> read_scene_here(const std::string& path) {
  {
    // Same checks as every reader: a regular, readable file (no FIFOs, no devices).
    auto f = MappedFile::open(path);
    if (!f) return f.error();
    if (f->text().empty()) return Error("empty file (expected an FBX or glTF character)", path);
  }
  Assimp::Importer imp;
  configure_assimp(imp);
  const aiScene* sc = imp.ReadFile(path, kAssimpFlags);
  if (!sc || !sc->mRootNode)
    return Error(std::string("cannot read this file as ") + (lower_extension(path) == ".fbx" ? "FBX" : "glTF") + ": " + imp.GetErrorString(), path);
  return from_scene(sc, path);
}

Result<SceneMotion> read_scene_memory_here(std::span<const std::uint8_t> bytes, const std::string& format, const std::string& name) {
  if (bytes.empty()) return Error("empty file (expected an FBX or glTF character)", name);
  Assimp::Importer imp;
  configure_assimp(imp);
  const aiScene* sc = imp.ReadFileFromMemory(bytes.data(), bytes.size(), kAssimpFlags, format.c_str());
  if (!sc || !sc->mRootNode) return Error("cannot read this as " + format + ": " + imp.GetErrorString(), name);
  return from_scene(sc, name, false);
}

// ---- Isolation: Assimp's parsers crash on some malformed files (fuzzing found a SEGV in its
// glTF 2 importer on a skin without inverse bind matrices). The import runs in a forked child
// that sends the result back through a pipe; a child killed by a signal becomes an error about
// the file. Costs a fork (about 1 ms) and a copy of the result.
struct Writer {
  std::string b;
  template <class T>
  void pod(const T& v) {
    b.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void str(const std::string& s) {
    pod(static_cast<std::uint64_t>(s.size()));
    b += s;
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    pod(static_cast<std::uint64_t>(v.size()));
    if (!v.empty()) b.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
};
struct Reader {
  std::string_view b;
  bool ok = true;
  template <class T>
  T pod() {
    T v{};
    if (b.size() < sizeof v) {
      ok = false;
      return v;
    }
    std::memcpy(&v, b.data(), sizeof v);
    b.remove_prefix(sizeof v);
    return v;
  }
  std::string str() {
    const auto n = pod<std::uint64_t>();
    if (!ok || n > b.size()) return ok = false, std::string();
    std::string s(b.substr(0, n));
    b.remove_prefix(n);
    return s;
  }
  template <class T>
  std::vector<T> vec() {
    const auto n = pod<std::uint64_t>();
    if (!ok || n > b.size() / std::max<std::size_t>(1, sizeof(T))) return ok = false, std::vector<T>();
    std::vector<T> v(n);
    if (n > 0) std::memcpy(v.data(), b.data(), n * sizeof(T));  // an empty vector's data() may be null
    b.remove_prefix(n * sizeof(T));
    return v;
  }
};

std::string serialize(const Result<SceneMotion>& r) {
  Writer w;
  w.pod(static_cast<std::uint8_t>(r.ok()));
  if (!r) {
    w.str(r.error().message);
    w.str(r.error().file);
    w.pod(r.error().line);
    w.pod(r.error().column);
    return w.b;
  }
  const SceneMotion& m = *r;
  const Skeleton& s = m.skeleton;
  w.pod(s.num_joints());
  for (int j = 0; j < s.num_joints(); ++j) {
    w.str(s.name(j));
    w.pod(s.parent(j));
    w.pod(s.offset(j));
  }
  w.pod(m.clip.num_frames());
  w.pod(m.clip.frame_time());
  for (int f = 0; f < m.clip.num_frames(); ++f) {
    w.b.append(reinterpret_cast<const char*>(m.clip.rotations(f).data()), m.clip.rotations(f).size_bytes());
    w.b.append(reinterpret_cast<const char*>(m.clip.translations(f).data()), m.clip.translations(f).size_bytes());
  }
  // Textures once each (materials share them), then meshes naming them by index.
  std::vector<const Texture*> textures;
  for (const SkinnedMesh& x : m.meshes)
    if (const Texture* t = x.material.texture.get(); t && std::find(textures.begin(), textures.end(), t) == textures.end()) textures.push_back(t);
  w.pod(static_cast<std::uint64_t>(textures.size()));
  for (const Texture* t : textures) {
    w.str(t->name);
    w.str(t->mime_type);
    w.vec(t->bytes);
  }
  w.pod(static_cast<std::uint64_t>(m.meshes.size()));
  for (const SkinnedMesh& x : m.meshes) {
    w.str(x.name);
    w.vec(x.positions);
    w.vec(x.normals);
    w.vec(x.triangles);
    w.vec(x.joints);
    w.vec(x.weights);
    w.vec(x.uvs);
    w.vec(x.colors);
    const Material& mt = x.material;
    w.str(mt.name);
    w.pod(mt.base_color);
    const auto ti = std::find(textures.begin(), textures.end(), mt.texture.get());
    w.pod(static_cast<std::int64_t>(mt.texture ? ti - textures.begin() : -1));
    w.pod(static_cast<std::uint8_t>(mt.alpha_mode));
    w.pod(mt.alpha_cutoff);
    w.pod(static_cast<std::uint8_t>(mt.double_sided));
    w.pod(static_cast<std::uint8_t>(mt.authored));
  }
  w.vec(m.bind_positions);
  w.str(m.animation);
  w.pod(m.animations);
  w.pod(m.ticks_per_second);
  w.pod(static_cast<std::uint64_t>(m.warnings.size()));
  for (const auto& x : m.warnings) w.str(x);
  return w.b;
}

Result<SceneMotion> deserialize(std::string_view bytes, const std::string& name) {
  Reader r{bytes};
  const bool ok = r.pod<std::uint8_t>() != 0;
  if (!r.ok) return Error("reading this file stopped without a result", name);
  if (!ok) {
    Error e;
    e.message = r.str();
    e.file = r.str();
    e.line = r.pod<int>();
    e.column = r.pod<int>();
    return e;
  }
  SceneMotion m;
  const int nj = r.pod<int>();
  if (!r.ok || nj < 1 || nj > 1000000) return Error("reading this file gave no skeleton", name);
  SkeletonBuilder sb;
  for (int j = 0; j < nj && r.ok; ++j) {
    std::string n = r.str();
    const int p = r.pod<int>();
    const Vec3 off = r.pod<Vec3>();
    sb.add_joint(std::move(n), p, off, p < 0 ? layout_position_rotation(EulerOrder::ZYX) : layout_rotation(EulerOrder::ZYX));
  }
  auto sk = sb.build();
  if (!r.ok || !sk) return Error("reading this file gave a broken skeleton", name);
  m.skeleton = std::move(sk).value();
  const int nf = r.pod<int>();
  const double dt = r.pod<double>();
  if (!r.ok || nf < 1 || static_cast<std::size_t>(nf) * static_cast<std::size_t>(nj) * (sizeof(Quat) + sizeof(Vec3)) > r.b.size())
    return Error("reading this file gave a broken animation", name);
  m.clip = Clip(nj, nf, dt);
  for (int f = 0; f < nf; ++f) {
    std::memcpy(m.clip.rotations(f).data(), r.b.data(), m.clip.rotations(f).size_bytes());
    r.b.remove_prefix(m.clip.rotations(f).size_bytes());
    std::memcpy(m.clip.translations(f).data(), r.b.data(), m.clip.translations(f).size_bytes());
    r.b.remove_prefix(m.clip.translations(f).size_bytes());
  }
  std::vector<std::shared_ptr<const Texture>> textures;
  const auto nt = r.pod<std::uint64_t>();
  for (std::uint64_t k = 0; k < nt && r.ok; ++k) {
    Texture t;
    t.id = next_texture_id();
    t.name = r.str();
    t.mime_type = r.str();
    t.bytes = r.vec<std::uint8_t>();
    textures.push_back(std::make_shared<const Texture>(std::move(t)));
  }
  const auto nm = r.pod<std::uint64_t>();
  for (std::uint64_t k = 0; k < nm && r.ok; ++k) {
    SkinnedMesh x;
    x.id = next_mesh_id();
    x.name = r.str();
    x.positions = r.vec<Vec3>();
    x.normals = r.vec<Vec3>();
    x.triangles = r.vec<std::array<std::uint32_t, 3>>();
    x.joints = r.vec<std::array<int, 4>>();
    x.weights = r.vec<std::array<float, 4>>();
    x.uvs = r.vec<std::array<float, 2>>();
    x.colors = r.vec<std::array<float, 4>>();
    Material& mt = x.material;
    mt.name = r.str();
    mt.base_color = r.pod<std::array<float, 4>>();
    const auto ti = r.pod<std::int64_t>();
    if (ti >= 0 && static_cast<std::uint64_t>(ti) < textures.size()) mt.texture = textures[static_cast<std::size_t>(ti)];
    const auto am = r.pod<std::uint8_t>();
    mt.alpha_mode = am <= 2 ? static_cast<AlphaMode>(am) : AlphaMode::Opaque;
    mt.alpha_cutoff = r.pod<float>();
    mt.double_sided = r.pod<std::uint8_t>() != 0;
    mt.authored = r.pod<std::uint8_t>() != 0;
    m.meshes.push_back(std::move(x));
  }
  m.bind_positions = r.vec<Vec3>();
  m.animation = r.str();
  m.animations = r.pod<int>();
  m.ticks_per_second = r.pod<double>();
  const auto nw = r.pod<std::uint64_t>();
  for (std::uint64_t k = 0; k < nw && r.ok; ++k) m.warnings.push_back(r.str());
  if (!r.ok) return Error("reading this file gave a truncated result", name);
  return m;
}

// True when this process runs more than one thread (Linux: /proc/self/task lists them).
bool other_threads() {
  std::error_code ec;
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator("/proc/self/task", ec)) {
    (void)e;
    if (++n > 1) return true;
  }
  return false;
}

bool in_process_forced() {
  // SEGUE_ASSIMP_IN_PROCESS=1: trusted files, no fork (a fork costs about 0.1 s on machines
  // where copying page tables is slow, such as some virtual machines).
  const char* e = std::getenv("SEGUE_ASSIMP_IN_PROCESS");
  return e && std::string_view(e) == "1";
}

// A forked reader: the child runs `read` and sends the serialized result through the pipe.
struct Child {
  pid_t pid = -1;
  int fd = -1;
};

template <class F>
Child spawn(F&& read) {
  int fds[2];
  if (::pipe(fds) != 0) return {};
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    return {};
  }
  if (pid == 0) {
    ::close(fds[0]);
    const std::string bytes = serialize(read());
    (void)write_all(fds[1], bytes.data(), bytes.size());  // a short result is refused by deserialize
    ::close(fds[1]);
    ::_exit(0);
  }
  ::close(fds[1]);
  return {pid, fds[0]};
}

Result<SceneMotion> collect(Child c, const std::string& name) {
  const std::string bytes = read_to_end(c.fd);
  ::close(c.fd);
  int status = 0;
  while (::waitpid(c.pid, &status, 0) < 0 && errno == EINTR) {}
  // Killed by a signal, or (under a sanitizer, which catches the signal) exited with an error.
  const std::string how = WIFSIGNALED(status) ? "signal " + std::to_string(WTERMSIG(status)) : "exit " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status) || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return Error("reading this file crashed the reader (" + how + "): it is malformed, or uses something Assimp 5.2 mishandles", name);
  return deserialize(bytes, name);
}

// The reader program (segue-scene-reader, scene_reader_main) for processes with other threads:
// SEGUE_SCENE_READER, else the build tree's, else the installed one; "" when there is none.
std::string reader_program() {
  if (const char* e = std::getenv("SEGUE_SCENE_READER"); e && *e) return e;
  for (const char* p : {SEGUE_SCENE_READER_BUILD, SEGUE_SCENE_READER_INSTALL})
    if (::access(p, X_OK) == 0) return p;
  return {};
}

// The reader program on `args`, its output through a pipe (posix_spawn: no fork of this
// process's threads and locks, so safe where fork is not).
Child spawn_program(const std::string& program, const std::vector<std::string>& args) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) return {};
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
  std::vector<char*> argv{const_cast<char*>(program.c_str())};
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, program.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  ::close(fds[1]);
  if (rc != 0) {
    ::close(fds[0]);
    return {};
  }
  return {pid, fds[0]};
}

// In a process with other threads (Python with any thread running, the viewer), through the
// reader program; without it, refused: fork there can leave the child waiting for a lock another
// thread held (a database build loading files on several threads hung so under the sanitizers),
// and Assimp in this process can crash it. `memory`: bytes to read (written to a private
// temporary the program reads), else `path` is read.
Result<SceneMotion> read_in_program(const std::string& path, std::span<const std::uint8_t> memory, const std::string& format, const std::string& name) {
  const std::string program = reader_program();
  if (program.empty())
    return Error(
        "cannot read FBX or glTF safely in a process running other threads: the reader program segue-scene-reader is not installed (set "
        "SEGUE_SCENE_READER to it, or SEGUE_ASSIMP_IN_PROCESS=1 for trusted files)",
        name);
  std::string tmp;
  std::vector<std::string> args{path};
  if (!format.empty()) {
    std::error_code ec;
    tmp = (std::filesystem::temp_directory_path(ec) / ("segue-scene-XXXXXX")).string();
    const int fd = ::mkstemp(tmp.data());
    if (fd < 0) return Error(std::string("cannot make a temporary file for the reader: ") + std::strerror(errno), name);
    const bool ok = write_all(fd, memory.data(), memory.size());
    ::close(fd);
    if (!ok) {
      ::unlink(tmp.c_str());
      return Error("cannot write a temporary file for the reader", name);
    }
    args = {tmp, format, name};
  }
  const Child c = spawn_program(program, args);
  if (c.pid < 0) {
    if (!tmp.empty()) ::unlink(tmp.c_str());
    return Error("cannot start the reader program " + program, name);
  }
  auto r = collect(c, name);
  if (!tmp.empty()) ::unlink(tmp.c_str());
  return r;
}

template <class F>
Result<SceneMotion> isolated(const std::string& name, F&& read, const std::string& path, std::span<const std::uint8_t> memory = {},
                             const std::string& format = {}) {
  if (in_process_forced()) return read();
  if (other_threads()) return read_in_program(path, memory, format, name);
  const Child c = spawn(read);
  if (c.pid < 0) return read();  // no pipe or no fork: read in this process
  return collect(c, name);
}
}  // namespace

int scene_reader_main(int argc, char** argv) {
  if (argc != 2 && argc != 4) {
    std::fprintf(stderr, "usage: segue-scene-reader FILE | BYTES_FILE FORMAT NAME\n(segue runs it to read FBX and glTF apart from a process with threads)\n");
    return 1;
  }
  Result<SceneMotion> r = Error("unread");
  if (argc == 2) {
    r = read_scene_here(argv[1]);
  } else {
    auto bytes = read_text_file(argv[1], std::size_t{1} << 31);
    if (!bytes) {
      r = Error(bytes.error().message, argv[3]);
    } else {
      const auto* p = reinterpret_cast<const std::uint8_t*>(bytes->data());
      r = read_scene_memory_here({p, bytes->size()}, argv[2], argv[3]);
    }
  }
  const std::string out = serialize(r);
  return write_all(1, out.data(), out.size()) ? 0 : 1;
}

std::vector<Result<SceneMotion>> read_scenes(const std::vector<std::string>& paths, int jobs, const std::function<void(long long, long long)>& progress) {
  std::vector<Result<SceneMotion>> out;
  out.reserve(paths.size());
  if (in_process_forced() || other_threads() || paths.size() < 2) {  // one at a time (read_scene isolates each)
    for (const auto& p : paths) {
      out.push_back(read_scene(p));
      if (progress) progress(static_cast<long long>(out.size()), static_cast<long long>(paths.size()));
    }
    return out;
  }
  if (jobs <= 0) jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  // A window of up to `jobs` readers; results are collected in order (a later child whose pipe
  // is full waits for its turn, never the other way round).
  std::vector<Child> children(paths.size());
  std::size_t next = 0;
  auto start = [&](std::size_t i) { children[i] = spawn([&, i] { return read_scene_here(paths[i]); }); };
  for (; next < paths.size() && next < static_cast<std::size_t>(jobs); ++next) start(next);
  for (std::size_t i = 0; i < paths.size(); ++i) {
    out.push_back(children[i].pid < 0 ? read_scene_here(paths[i]) : collect(children[i], paths[i]));
    if (next < paths.size()) start(next++);
    if (progress) progress(static_cast<long long>(out.size()), static_cast<long long>(paths.size()));
  }
  return out;
}

Result<SceneMotion> read_scene(const std::string& path) {
  return isolated(
      path, [&] { return read_scene_here(path); }, path);
}

Result<SceneMotion> read_scene_memory(std::span<const std::uint8_t> bytes, const std::string& format, const std::string& name) {
  return isolated(
      name, [&] { return read_scene_memory_here(bytes, format, name); }, name, bytes, format);
}

namespace {

// FBX or glTF through Assimp, to a skeleton, a clip and skinned meshes, in stages:
// index_nodes (every node by name, with its rest world transform), find_joints (the nodes meshes
// bind to and the first animation moves; an error when there are none), find_common_ancestor,
// drop_placement_nodes (the scene's placement above the skeleton is not a joint), order_joints
// (parents first), build_skeleton (bind pose), sample_animation (the animation's own key rate,
// sampled per block of frames) and read_mesh (each skinned mesh, in world coordinates at bind).
struct SceneReader {
  SceneReader(const aiScene* scene, const std::string& file, bool images_beside) : sc(scene), path(file), looks(scene, images_beside ? file : "") {}
  const aiScene* sc;
  const std::string& path;
  detail::MaterialReader looks;
  SceneMotion out;
  std::map<std::string, const aiNode*> by_name;
  std::map<const aiNode*, Xf> rest_world;
  std::set<const aiNode*> wanted;
  std::map<std::string, Xf> bind_of;  // bone name -> bind world (mesh world * offset^-1)
  std::map<const aiNode*, std::vector<unsigned>> mesh_nodes;
  const aiAnimation* anim = nullptr;
  std::map<const aiNode*, const aiNodeAnim*> channel;
  const aiNode* lca = nullptr;
  std::vector<const aiNode*> order;
  std::map<const aiNode*, int> index;
  int nj = 0;
  std::vector<Quat> bind_rot;

  // The animation's frames: they fall on its keys (times in ticks).
  struct KeyTimes {
    double first = 0, step = 1, dt = 1.0 / 30;
    int frames = 1;
  };
  // One joint as the sampler walks it: its rest TRS and its channel's key cursors.
  struct AnimatedJoint {
    Vec3 t, s;
    Quat r;
    const aiNodeAnim* ch = nullptr;
    unsigned kp = 0, kr = 0, ks = 0;  // key cursors
  };
  struct Animated {
    std::vector<AnimatedJoint> joints;
    bool uniform = true;  // every scale uniform: transforms compose as rotation, translation, one scale
    Xf base;              // the world of the nodes above the skeleton, at rest
    Quat base_r;
    Vec3 base_t;
    double base_s = 1;
  };

  Result<SceneMotion> read() {
    index_nodes();
    if (auto s = find_joints(); !s) return s.error();
    find_common_ancestor();
    drop_placement_nodes();
    order_joints();
    if (auto s = build_skeleton(); !s) return s.error();
    if (auto s = sample_animation(); !s) return s.error();
    for (const auto& [node, meshes] : mesh_nodes)
      for (unsigned mi : meshes) {
        const aiMesh* m = sc->mMeshes[mi];
        if (m->mNumBones == 0 || !(m->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
        SkinnedMesh& sm = out.meshes.emplace_back(read_mesh(node, m));
        // The name the author gave the object ("head"), not its mesh data's ("Sphere"), when
        // the node holds one mesh (a node with several materials holds a mesh per material).
        if (meshes.size() == 1 && node->mName.length > 0) sm.name = node->mName.C_Str();
        sm.material = looks.material(m->mMaterialIndex);
        detail::MaterialReader::read_vertex_attributes(m, sm);
      }
    for (std::string& w : looks.warnings) out.warnings.push_back(std::move(w));
    return std::move(out);
  }

  // Nodes by name; the node world transforms at rest.
  void index_nodes() {
    {
      std::vector<std::pair<const aiNode*, Xf>> st{{sc->mRootNode, from_ai(sc->mRootNode->mTransformation)}};
      while (!st.empty()) {
        auto [n, w] = st.back();
        st.pop_back();
        by_name.emplace(n->mName.C_Str(), n);
        rest_world[n] = w;
        for (unsigned c = 0; c < n->mNumChildren; ++c) st.push_back({n->mChildren[c], mul(w, from_ai(n->mChildren[c]->mTransformation))});
      }
    }
  }

  Status find_joints() {
    // Joints: nodes skinned meshes bind to, and nodes the first animation moves, with the nodes
    // between them and their lowest common ancestor.
    for (const auto& [n, w] : rest_world)
      for (unsigned k = 0; k < n->mNumMeshes; ++k) mesh_nodes[n].push_back(n->mMeshes[k]);
    for (const auto& [node, meshes] : mesh_nodes)
      for (unsigned mi : meshes) {
        const aiMesh* m = sc->mMeshes[mi];
        for (unsigned b = 0; b < m->mNumBones; ++b) {
          const std::string bn = m->mBones[b]->mName.C_Str();
          if (auto it = by_name.find(bn); it != by_name.end()) {
            wanted.insert(it->second);
            bind_of.emplace(bn, mul(rest_world[node], inverse(from_ai(m->mBones[b]->mOffsetMatrix))));
          }
        }
      }
    anim = sc->mNumAnimations > 0 ? sc->mAnimations[0] : nullptr;
    out.animations = static_cast<int>(sc->mNumAnimations);
    if (anim) {
      out.animation = anim->mName.C_Str();
      out.ticks_per_second = anim->mTicksPerSecond;
      for (unsigned c = 0; c < anim->mNumChannels; ++c)
        if (auto it = by_name.find(anim->mChannels[c]->mNodeName.C_Str()); it != by_name.end()) {
          channel[it->second] = anim->mChannels[c];
          wanted.insert(it->second);
        }
    }
    if (wanted.empty()) {
      unsigned verts = 0;
      for (unsigned i = 0; i < sc->mNumMeshes; ++i) verts += sc->mMeshes[i]->mNumVertices;
      return Error("no skeleton here: the file holds " + std::to_string(sc->mNumMeshes) + " meshes (" + std::to_string(verts) +
                       " vertices) without bones and " + std::to_string(sc->mNumAnimations) +
                       " animations moving no node; segue reads characters (skinned meshes) and skeletal animation",
                   path);
    }
    return Ok{};
  }

  void find_common_ancestor() {
    // Parents (Assimp nodes know theirs) and the lowest common ancestor.
    auto depth = [](const aiNode* n) {
      int d = 0;
      for (; n->mParent; n = n->mParent) ++d;
      return d;
    };
    lca = *wanted.begin();
    for (const aiNode* n : wanted) {
      const aiNode* a = lca;
      const aiNode* b = n;
      while (depth(a) > depth(b)) a = a->mParent;
      while (depth(b) > depth(a)) b = b->mParent;
      while (a != b) {
        a = a->mParent;
        b = b->mParent;
      }
      lca = a;
    }
  }

  void drop_placement_nodes() {
    // Nodes above the skeleton that hold only the scene's placement (Blender's armature object: a
    // constant scale 100 and the axis turn) are not joints: while the common ancestor has a single
    // wanted child path and does not move, step down.
    auto constant_channel = [&](const aiNode* n) {
      const auto it = channel.find(n);
      if (it == channel.end()) return true;
      const aiNodeAnim* ch = it->second;
      auto same_v = [](const aiVectorKey* k, unsigned c) {
        for (unsigned i = 1; i < c; ++i)
          if (!(k[i].mValue == k[0].mValue)) return false;
        return true;
      };
      bool same_r = true;
      for (unsigned i = 1; i < ch->mNumRotationKeys; ++i) same_r = same_r && ch->mRotationKeys[i].mValue == ch->mRotationKeys[0].mValue;
      return same_r && same_v(ch->mPositionKeys, ch->mNumPositionKeys) && same_v(ch->mScalingKeys, ch->mNumScalingKeys);
    };
    while (!bind_of.count(lca->mName.C_Str()) && constant_channel(lca)) {
      const aiNode* only = nullptr;
      int count = 0;
      for (unsigned c = 0; c < lca->mNumChildren; ++c) {
        bool holds = false;
        for (const aiNode* n : wanted)
          for (const aiNode* a = n; a && !holds; a = a->mParent) holds = a == lca->mChildren[c];
        if (holds) {
          only = lca->mChildren[c];
          ++count;
        }
      }
      if (count != 1) break;
      if (auto it = channel.find(lca); it != channel.end() && it->second->mNumRotationKeys > 0) {
        // Its constant keys are its placement: bake them into the node's rest transform.
        const aiNodeAnim* ch = it->second;
        const aiVector3D p = ch->mNumPositionKeys ? ch->mPositionKeys[0].mValue : aiVector3D();
        const aiVector3D sc3 = ch->mNumScalingKeys ? ch->mScalingKeys[0].mValue : aiVector3D(1, 1, 1);
        const aiQuaternion q = ch->mRotationKeys[0].mValue;
        Xf placed = trs({p.x, p.y, p.z}, quat_normalize({q.w, q.x, q.y, q.z}), {sc3.x, sc3.y, sc3.z});
        const Xf above = lca->mParent ? rest_world[lca->mParent] : identity_xf();
        const Xf old_world = rest_world[lca], new_world = mul(above, placed);
        // Everything below moves with it: recompute the rest worlds of the subtree.
        const Xf delta = mul(new_world, inverse(old_world));
        for (auto& [n, w] : rest_world)
          for (const aiNode* a = n; a; a = a->mParent)
            if (a == lca) {
              w = mul(delta, w);
              break;
            }
      }
      wanted.erase(lca);
      channel.erase(lca);
      lca = only;
    }
  }

  void order_joints() {
    std::set<const aiNode*> joints;
    for (const aiNode* n : wanted)
      for (const aiNode* a = n; a; a = a->mParent) {
        joints.insert(a);
        if (a == lca) break;
      }
    // Preorder from the common ancestor: parents before children.
    std::vector<const aiNode*> st{lca};
    while (!st.empty()) {
      const aiNode* n = st.back();
      st.pop_back();
      index[n] = static_cast<int>(order.size());
      order.push_back(n);
      for (unsigned c = n->mNumChildren; c-- > 0;)
        if (joints.count(n->mChildren[c])) st.push_back(n->mChildren[c]);
    }
    nj = static_cast<int>(order.size());
  }

  Status build_skeleton() {
    // Bind pose: the bone's bind where a mesh gives one, else the rest world transform carried from
    // the nearest bound ancestor (so a non-bone joint moves rigidly with its bound parent).
    std::vector<Xf> bind(static_cast<std::size_t>(nj));
    for (int j = 0; j < nj; ++j) {
      const aiNode* n = order[j];
      if (auto it = bind_of.find(n->mName.C_Str()); it != bind_of.end()) {
        bind[j] = it->second;
      } else if (j > 0 && n->mParent && index.count(n->mParent)) {
        bind[j] = mul(bind[index[n->mParent]], from_ai(n->mTransformation));
      } else {
        bind[j] = rest_world[n];
      }
    }
    SkeletonBuilder sb;
    out.bind_positions.resize(nj);
    bind_rot.resize(nj);
    for (int j = 0; j < nj; ++j) {
      const aiNode* n = order[j];
      const int p = j == 0 ? -1 : index[n->mParent];
      const Vec3 bp = position(bind[j]);
      out.bind_positions[j] = bp;
      bind_rot[j] = rotation(bind[j]);
      const Vec3 off = p >= 0 ? bp - out.bind_positions[p] : bp;
      sb.add_joint(n->mName.C_Str(), p, off, p < 0 ? layout_position_rotation(EulerOrder::ZYX) : layout_rotation(EulerOrder::ZYX));
    }
    auto sk = sb.build();
    if (!sk) return Error(sk.error().message, path);
    out.skeleton = std::move(sk).value();
    return Ok{};
  }

  Status sample_animation() {
    if (!anim || channel.empty()) {
      out.clip = Clip(nj, 1, 1.0 / 30.0);
      for (int j = 0; j < nj; ++j) {
        out.clip.rotation(0, j) = quat_identity();
        out.clip.translation(0, j) = out.skeleton.offset(j);
      }
      if (!anim) out.warnings.push_back(path + ": no animation; the bind pose is one frame");
      return Ok{};
    }
    auto k = key_times();
    if (!k) return k.error();
    out.clip = Clip(nj, k->frames, k->dt);
    sample_blocks(*k, animated_joints());
    return Ok{};
  }

  Result<KeyTimes> key_times() const {
    const double tps = anim->mTicksPerSecond > 0 ? anim->mTicksPerSecond : 25.0;
    // The key rate: the densest channel's mean spacing (key times are floats: glTF's seconds
    // become float milliseconds, so single spacings are off by 1e-4); the frame time it gives is
    // snapped to a whole number of frames per second when within 0.01.
    double first = 1e300, last = -1e300;
    unsigned most = 0;
    double most_span = 0;
    for (const auto& [n, ch] : channel) {
      auto scan = [&](const auto* keys, unsigned count) {
        if (count == 0) return;
        first = std::min(first, static_cast<double>(keys[0].mTime));
        last = std::max(last, static_cast<double>(keys[count - 1].mTime));
        if (count > most) {
          most = count;
          most_span = keys[count - 1].mTime - keys[0].mTime;
        }
      };
      scan(ch->mPositionKeys, ch->mNumPositionKeys);
      scan(ch->mRotationKeys, ch->mNumRotationKeys);
      scan(ch->mScalingKeys, ch->mNumScalingKeys);
    }
    // Frames fall on the keys: the sampling step is the keys' own spacing in ticks. Only the frame
    // time is snapped: an FBX that Blender wrote from a BVH with "Frame Time: 0.0166667" keys at
    // 59.9988 per second, and sampling at 1/60 s drifted off its keys (a 3% interpolation by the
    // clip's end, and a slerp on every frame).
    KeyTimes k;
    k.step = most > 1 && most_span > 0 ? most_span / (most - 1) : 1.0;
    if (!(last >= first)) last = first = 0;
    k.first = first;
    k.dt = k.step / tps;
    if (const double fps = 1.0 / k.dt; std::abs(fps - std::round(fps)) < 0.01 && std::round(fps) > 0) k.dt = 1.0 / std::round(fps);
    // A crafted file's key rate or span would make the clip whatever size it says: the rate must
    // be one a capture has (0.0001 to 1 s a frame, as the database's), and the frames must fit
    // the memory budget (a key at 66,666 s beside a 30 fps channel asked for 10 GB).
    if (!(k.dt >= 1e-4 && k.dt <= 1.0))
      return Error("the animation's keys come " + std::to_string(1.0 / k.dt) + " times a second (expected 1 to 10,000: a frame time of 0.0001 to 1 s)", path);
    const double frames = std::round((last - first) / k.step) + 1;
    if (!(frames >= 1 && frames <= 1e7))
      return Error("the animation's keys span " + std::to_string(static_cast<long long>(std::min(frames, 9e18))) + " frames (expected 1 to 10^7)", path);
    k.frames = static_cast<int>(frames);
    const double seconds = (last - first) / tps;
    if (const std::string m = memory_problem(frames * nj * (sizeof(Quat) + sizeof(Vec3)) * 3,
                                             "the animation's keys span " + std::to_string(seconds) + " s (" + std::to_string(k.frames) + " frames)");
        !m.empty())
      return Error(m, path);
    return k;
  }

  Animated animated_joints() const {
    // World transforms per frame: nodes above the skeleton at rest, joints animated. Per joint
    // its rest TRS and channel are looked up once, and each channel's keys are walked with a
    // cursor (frame times only grow). Where every scale is uniform (skeletons almost always:
    // FBX unit scales are) transforms compose as rotation, translation and one scale factor;
    // otherwise as 4x4 matrices.
    const aiNode* above = lca->mParent;
    const Xf base = above ? rest_world.at(above) : identity_xf();
    Animated a;
    a.base = base;
    std::vector<AnimatedJoint>& js = a.joints;
    js.resize(nj);
    auto uniform = [](Vec3 v) { return std::abs(v.x - v.y) <= 1e-6 * std::abs(v.x) && std::abs(v.x - v.z) <= 1e-6 * std::abs(v.x); };
    bool& all_uniform = a.uniform;
    for (int j = 0; j < nj; ++j) {
      const aiNode* n = order[j];
      aiVector3D s0, p0;
      aiQuaternion r0;
      n->mTransformation.Decompose(s0, r0, p0);
      AnimatedJoint& J = js[j];
      J.t = {p0.x, p0.y, p0.z};
      J.s = {s0.x, s0.y, s0.z};
      J.r = quat_normalize({r0.w, r0.x, r0.y, r0.z});
      all_uniform = all_uniform && uniform(J.s);
      if (auto it = channel.find(n); it != channel.end()) {
        J.ch = it->second;
        for (unsigned k = 0; k < J.ch->mNumScalingKeys; ++k) all_uniform = all_uniform && uniform(vec_of(J.ch->mScalingKeys[k]));
      }
    }
    aiVector3D bs, bp;
    aiQuaternion bq;
    aiMatrix4x4 base_ai;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) base_ai[static_cast<unsigned>(r)][static_cast<unsigned>(c)] = static_cast<float>(base.m[r][c]);
    base_ai.Decompose(bs, bq, bp);
    all_uniform = all_uniform && uniform({bs.x, bs.y, bs.z});
    a.base_r = quat_normalize({bq.w, bq.x, bq.y, bq.z});
    a.base_t = {bp.x, bp.y, bp.z};
    a.base_s = bs.x;
    return a;
  }

  void sample_blocks(const KeyTimes& times, Animated joints);
  SkinnedMesh read_mesh(const aiNode* node, const aiMesh* m);
};

void SceneReader::sample_blocks(const KeyTimes& times, Animated aj) {
  // Linear interpolation at time t between the keys around the cursor, which moves forward.
  // A key within a thousandth of a frame of t is t's (key times are floats: glTF's become
  // float milliseconds), so keys on frames are taken as they are, without interpolating.
  const double step = times.step, first = times.first;
  const double eps = 1e-3 * step;
  auto at_vec = [eps](const aiVectorKey* k, unsigned n, unsigned& c, double t) {
    while (c + 1 < n && k[c + 1].mTime <= t + eps) ++c;
    if (c + 1 >= n || t <= k[c].mTime + eps) return vec_of(k[c]);
    const double u = (t - k[c].mTime) / std::max(1e-300, k[c + 1].mTime - k[c].mTime);
    const Vec3 a = vec_of(k[c]), b = vec_of(k[c + 1]);
    return a + (b - a) * u;
  };
  auto at_quat = [eps](const aiQuatKey* k, unsigned n, unsigned& c, double t) {
    while (c + 1 < n && k[c + 1].mTime <= t + eps) ++c;
    if (c + 1 >= n || t <= k[c].mTime + eps) return quat_of(k[c]);
    const double u = (t - k[c].mTime) / std::max(1e-300, k[c + 1].mTime - k[c].mTime);
    return quat_slerp(quat_of(k[c]), quat_of(k[c + 1]), u);
  };
  // In blocks of frames, joint by joint (parents first) within a block: each joint's key arrays
  // are read in runs and the block's world transforms stay in cache. (Frame by frame, every
  // joint's three key arrays are separate streams that miss the cache on long clips; whole
  // clips joint by joint need arrays whose fresh pages cost more than the misses.)
  // World per joint and frame of the block: rotation, position, uniform scale (or a 4x4 matrix).
  const std::size_t NF = static_cast<std::size_t>(times.frames), block = 64;
  const bool all_uniform = aj.uniform;
  const Xf& base = aj.base;
  std::vector<Quat> wrot(static_cast<std::size_t>(nj) * block);
  std::vector<Quat> wrel(wrot.size());  // world rotation away from the bind pose
  std::vector<Vec3> wpos(wrot.size());
  std::vector<double> wscale(all_uniform ? wrot.size() : 0);
  std::vector<Xf> wxf(all_uniform ? 0 : wrot.size());
  const Quat base_r = aj.base_r;
  const Vec3 base_t = aj.base_t;
  const double base_s = aj.base_s;
  for (std::size_t f0 = 0; f0 < NF; f0 += block)
    for (int j = 0; j < nj; ++j) {
      AnimatedJoint& J = aj.joints[j];
      const int p = out.skeleton.parent(j);
      const std::size_t jo = static_cast<std::size_t>(j) * block, po0 = p >= 0 ? static_cast<std::size_t>(p) * block : 0;
      const Quat bind_c = quat_conj(bind_rot[j]);
      for (std::size_t f = f0; f < std::min(NF, f0 + block); ++f) {
        const std::size_t o = jo + (f - f0), po = po0 + (f - f0);  // this frame's slots in the block
        const double t = first + static_cast<double>(f) * step;
        Vec3 tp = J.t, ts = J.s;
        Quat tr = J.r;
        if (J.ch) {  // components not keyed keep the node's own
          if (J.ch->mNumPositionKeys) tp = at_vec(J.ch->mPositionKeys, J.ch->mNumPositionKeys, J.kp, t);
          if (J.ch->mNumRotationKeys) tr = at_quat(J.ch->mRotationKeys, J.ch->mNumRotationKeys, J.kr, t);
          if (J.ch->mNumScalingKeys) ts = at_vec(J.ch->mScalingKeys, J.ch->mNumScalingKeys, J.ks, t);
        }
        if (all_uniform) {
          const Quat pr = p >= 0 ? wrot[po] : base_r;
          const Vec3 pt = p >= 0 ? wpos[po] : base_t;
          const double ps = p >= 0 ? wscale[po] : base_s;
          // Products of unit quaternions stay unit to rounding; only the stored rotation is normalized.
          wrot[o] = pr * tr;
          wpos[o] = pt + quat_rotate(pr, tp * ps);
          wscale[o] = ps * ts.x;
        } else {
          wxf[o] = mul(p >= 0 ? wxf[po] : base, trs(tp, tr, ts));
          wrot[o] = rotation(wxf[o]);
          wpos[o] = position(wxf[o]);
        }
        // Rotation away from the bind pose (segue's rest frames are the world's).
        const Quat wr = wrel[o] = wrot[o] * bind_c;
        const int fi = static_cast<int>(f);
        if (p >= 0) {
          const Quat pwr = wrel[po];
          out.clip.rotation(fi, j) = quat_normalize(quat_inv_mul(pwr, wr));
          out.clip.translation(fi, j) = quat_rotate(quat_conj(pwr), wpos[o] - wpos[po]);
        } else {
          out.clip.rotation(fi, j) = quat_normalize(wr);
          out.clip.translation(fi, j) = wpos[o];
        }
      }
    }
}

SkinnedMesh SceneReader::read_mesh(const aiNode* node, const aiMesh* m) {
  SkinnedMesh sm;
  sm.id = next_mesh_id();
  sm.name = m->mName.C_Str();
  const Xf w = rest_world.at(node);
  const Quat wrot = rotation(w);
  sm.positions.reserve(m->mNumVertices);
  for (unsigned v = 0; v < m->mNumVertices; ++v) {
    sm.positions.push_back(apply_point(w, {m->mVertices[v].x, m->mVertices[v].y, m->mVertices[v].z}));
    sm.normals.push_back(m->mNormals ? normalize(quat_rotate(wrot, Vec3{m->mNormals[v].x, m->mNormals[v].y, m->mNormals[v].z}), {0, 1, 0}) : Vec3{0, 1, 0});
  }
  for (unsigned f = 0; f < m->mNumFaces; ++f)
    if (m->mFaces[f].mNumIndices == 3) sm.triangles.push_back({m->mFaces[f].mIndices[0], m->mFaces[f].mIndices[1], m->mFaces[f].mIndices[2]});
  // Smooth normals from the triangles (area-weighted), facing the way the triangles wind:
  // files' own normals are often split per face or unnormalized by exporters.
  {
    std::vector<Vec3> acc(sm.positions.size(), Vec3{});
    for (const auto& t : sm.triangles) {
      const Vec3 a = sm.positions[t[0]], b = sm.positions[t[1]], c = sm.positions[t[2]];
      const Vec3 nrm = cross(b - a, c - a);
      for (std::uint32_t k : t) acc[k] += nrm;
    }
    for (std::size_t v = 0; v < acc.size(); ++v)
      if (length(acc[v]) > 0) sm.normals[v] = normalize(acc[v]);
  }
  sm.joints.assign(m->mNumVertices, {-1, -1, -1, -1});
  sm.weights.assign(m->mNumVertices, {0, 0, 0, 0});
  for (unsigned b = 0; b < m->mNumBones; ++b) {
    const aiBone* bone = m->mBones[b];
    const auto it = by_name.find(bone->mName.C_Str());
    if (it == by_name.end() || !index.count(it->second)) continue;
    const int j = index.at(it->second);
    for (unsigned k = 0; k < bone->mNumWeights; ++k) {
      const unsigned v = bone->mWeights[k].mVertexId;
      if (v >= m->mNumVertices) continue;
      auto& jw = sm.joints[v];
      auto& ww = sm.weights[v];
      // Keep the 4 largest (LimitBoneWeights already cut to 4).
      int slot = 0;
      for (int s = 1; s < 4; ++s)
        if (ww[s] < ww[slot]) slot = s;
      if (bone->mWeights[k].mWeight > ww[slot]) {
        ww[slot] = bone->mWeights[k].mWeight;
        jw[slot] = j;
      }
    }
  }
  for (auto& ww : sm.weights) {
    const float s = ww[0] + ww[1] + ww[2] + ww[3];
    if (s > 0)
      for (float& x : ww) x /= s;
  }
  return sm;
}

Result<SceneMotion> from_scene(const aiScene* sc, const std::string& path, bool images_beside) { return SceneReader(sc, path, images_beside).read(); }

}  // namespace

}  // namespace segue
