#include "segue/view/renderer.h"

#include "segue/view/image.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <array>
#include <vector>

namespace segue {

namespace {

constexpr const char* kMeshVs = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_nrm;
layout(location = 2) in vec4 a_m0;
layout(location = 3) in vec4 a_m1;
layout(location = 4) in vec4 a_m2;
layout(location = 5) in vec4 a_m3;
layout(location = 6) in vec4 a_col;
uniform mat4 u_vp;
uniform mat4 u_flatten;
uniform int u_shadow;
out vec3 v_nrm;
out vec4 v_col;
void main() {
  mat4 m = mat4(a_m0, a_m1, a_m2, a_m3);
  vec4 w = m * vec4(a_pos, 1.0);
  if (u_shadow == 1) w = u_flatten * w;
  gl_Position = u_vp * w;
  v_nrm = mat3(m) * a_nrm;
  v_col = a_col;
}
)";

// u_two_sided: meshes from files may wind their triangles either way, so the side facing the
// camera is lit.
constexpr const char* kMeshFs = R"(#version 330 core
in vec3 v_nrm;
in vec4 v_col;
uniform int u_lit;
uniform int u_two_sided;
uniform int u_shadow;
uniform vec4 u_shadow_color;
out vec4 o_col;
void main() {
  if (u_shadow == 1) { o_col = u_shadow_color; return; }
  if (u_lit == 0) { o_col = v_col; return; }
  vec3 n = normalize(u_two_sided == 1 && !gl_FrontFacing ? -v_nrm : v_nrm);
  vec3 key = normalize(vec3(0.35, 0.9, 0.45));
  float diffuse = max(dot(n, key), 0.0);
  float sky = 0.5 + 0.5 * n.y;
  vec3 c = v_col.rgb * (0.28 + 0.22 * sky + 0.62 * diffuse);
  o_col = vec4(min(c, vec3(1.0)), v_col.a);
}
)";

// Linear blend skinning, 3x4 joint matrices (rows) from a buffer texture, 3 texels per joint:
// once a frame into a buffer (transform feedback, no rasterizing): the shadow pass and
// the lit pass then draw the posed vertices, so the costly part (12 palette fetches a vertex)
// runs once instead of twice.
// Two ways to read the palette: a uniform array (fast under llvmpipe; its size is set from
// GL_MAX_VERTEX_UNIFORM_VECTORS when the program is made) or, for skeletons larger than that,
// a buffer texture.
constexpr const char* kSkinTfHead = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_nrm;
layout(location = 2) in ivec4 a_joints;
layout(location = 3) in vec4 a_weights;
out vec3 o_pos;
out vec3 o_nrm;
)";
constexpr const char* kSkinTfUniform = R"(
uniform vec4 u_pal[3 * JOINTS];
vec4 row(int i) { return u_pal[i]; }
)";
constexpr const char* kSkinTfTexture = R"(
uniform samplerBuffer u_palette;
vec4 row(int i) { return texelFetch(u_palette, i); }
)";
// Rows of the vertex's blended 3x4 matrix (both skinning programs, after row()).
constexpr const char* kBlendRows = R"(
void blend_rows(out vec4 r0, out vec4 r1, out vec4 r2) {
  r0 = vec4(0.0); r1 = vec4(0.0); r2 = vec4(0.0);
  for (int k = 0; k < 4; ++k) {
    int j = a_joints[k];
    if (j >= 0) {
      float w = a_weights[k];
      r0 += w * row(3 * j);
      r1 += w * row(3 * j + 1);
      r2 += w * row(3 * j + 2);
    }
  }
}
)";
constexpr const char* kSkinTfMain = R"(
void main() {
  vec4 r0, r1, r2;
  blend_rows(r0, r1, r2);
  vec4 p = vec4(a_pos, 1.0);
  o_pos = vec3(dot(r0, p), dot(r1, p), dot(r2, p));
  o_nrm = vec3(dot(r0.xyz, a_nrm), dot(r1.xyz, a_nrm), dot(r2.xyz, a_nrm));
}
)";

// Posed bodies: positions and normals from the skinning pass; UVs and vertex colours from the
// mesh. u_color and the vertex colours are in display (sRGB) values, converted once on upload.
// Skinning in the draw itself, for bodies drawn once a frame (capsule shadows): no separate
// pass writing posed vertices (under llvmpipe vertex work runs on the calling thread, and the
// extra pass and its stream-out cost more than skinning twice would save).
constexpr const char* kSkinDrawHead = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_nrm;
layout(location = 2) in ivec4 a_joints;
layout(location = 3) in vec4 a_weights;
layout(location = 4) in vec2 a_uv;
layout(location = 5) in vec4 a_vcol;
uniform mat4 u_vp;
uniform vec4 u_color;
out vec3 v_nrm;
out vec4 v_col;
out vec2 v_uv;
)";
constexpr const char* kSkinDrawMain = R"(
void main() {
  vec4 r0, r1, r2;
  blend_rows(r0, r1, r2);
  vec4 p = vec4(a_pos, 1.0);
  gl_Position = u_vp * vec4(dot(r0, p), dot(r1, p), dot(r2, p), 1.0);
  v_nrm = vec3(dot(r0.xyz, a_nrm), dot(r1.xyz, a_nrm), dot(r2.xyz, a_nrm));
  v_col = u_color * a_vcol;
  v_uv = a_uv;
}
)";

constexpr const char* kPosedVs = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_nrm;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in vec4 a_vcol;
uniform mat4 u_vp;
uniform mat4 u_flatten;
uniform int u_shadow;
uniform vec4 u_color;
out vec3 v_nrm;
out vec4 v_col;
out vec2 v_uv;
void main() {
  vec4 w = vec4(a_pos, 1.0);
  if (u_shadow == 1) w = u_flatten * w;
  gl_Position = u_vp * w;
  v_nrm = a_nrm;
  v_col = u_color * a_vcol;
  v_uv = a_uv;
}
)";

// u_mode: 0 opaque, 1 mask (fragments under u_cutoff dropped), 2 blend.
constexpr const char* kPosedFs = R"(#version 330 core
in vec3 v_nrm;
in vec4 v_col;
in vec2 v_uv;
uniform int u_two_sided;
uniform int u_shadow;
uniform vec4 u_shadow_color;
uniform int u_has_tex;
uniform sampler2D u_tex;
uniform int u_mode;
uniform float u_cutoff;
out vec4 o_col;
void main() {
  vec4 base = v_col;
  if (u_has_tex == 1) base *= texture(u_tex, v_uv);
  if (u_mode == 1 && base.a < u_cutoff) discard;
  if (u_shadow == 1) { o_col = u_shadow_color; return; }
  vec3 n = normalize(u_two_sided == 1 && !gl_FrontFacing ? -v_nrm : v_nrm);
  vec3 key = normalize(vec3(0.35, 0.9, 0.45));
  float diffuse = max(dot(n, key), 0.0);
  float sky = 0.5 + 0.5 * n.y;
  vec3 c = base.rgb * (0.28 + 0.22 * sky + 0.62 * diffuse);
  o_col = vec4(min(c, vec3(1.0)), u_mode == 2 ? base.a : 1.0);
}
)";

constexpr const char* kLineVs = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec4 a_col;
uniform mat4 u_vp;
out vec4 v_col;
void main() { gl_Position = u_vp * vec4(a_pos, 1.0); v_col = a_col; }
)";

constexpr const char* kLineFs = R"(#version 330 core
in vec4 v_col;
out vec4 o_col;
void main() { o_col = v_col; }
)";

Result<GLuint> compile(GLenum type, const char* src) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    glDeleteShader(s);
    return Error(std::string("GL shader: ") + log);
  }
  return s;
}

// `fs` null: a vertex-only program whose outputs o_pos, o_nrm are captured (transform feedback).
Result<GLuint> program(const char* vs, const char* fs) {
  auto v = compile(GL_VERTEX_SHADER, vs);
  if (!v) return v.error();
  const GLuint p = glCreateProgram();
  glAttachShader(p, *v);
  if (fs) {
    auto f = compile(GL_FRAGMENT_SHADER, fs);
    if (!f) return f.error();
    glAttachShader(p, *f);
    glDeleteShader(*f);
  } else {
    const char* outs[] = {"o_pos", "o_nrm"};
    glTransformFeedbackVaryings(p, 2, outs, GL_INTERLEAVED_ATTRIBS);
  }
  glLinkProgram(p);
  glDeleteShader(*v);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetProgramInfoLog(p, sizeof log, nullptr, log);
    return Error(std::string("GL program: ") + log);
  }
  return p;
}

struct Mesh {
  GLuint vao = 0, vbo = 0, ibo = 0, inst = 0;
  GLsizei count = 0;
};

// Vertex: position, normal (6 floats). Instance: 4 columns + colour (20 floats).
void make_mesh(Mesh& m, const std::vector<float>& verts, const std::vector<unsigned>& idx) {
  glGenVertexArrays(1, &m.vao);
  glBindVertexArray(m.vao);
  glGenBuffers(1, &m.vbo);
  glBindBuffer(GL_ARRAY_BUFFER, m.vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(verts.size() * sizeof(float)), verts.data(), GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), reinterpret_cast<void*>(3 * sizeof(float)));
  glGenBuffers(1, &m.ibo);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.ibo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(idx.size() * sizeof(unsigned)), idx.data(), GL_STATIC_DRAW);
  m.count = static_cast<GLsizei>(idx.size());
  glGenBuffers(1, &m.inst);
  glBindBuffer(GL_ARRAY_BUFFER, m.inst);
  for (int k = 0; k < 5; ++k) {
    glEnableVertexAttribArray(static_cast<GLuint>(2 + k));
    glVertexAttribPointer(static_cast<GLuint>(2 + k), 4, GL_FLOAT, GL_FALSE, 20 * sizeof(float),
                          reinterpret_cast<void*>(static_cast<std::size_t>(k) * 4 * sizeof(float)));
    glVertexAttribDivisor(static_cast<GLuint>(2 + k), 1);
  }
  glBindVertexArray(0);
}

// Unit sphere (radius 1), `rings` x `segs`.
void sphere(std::vector<float>& v, std::vector<unsigned>& i, int rings, int segs) {
  for (int r = 0; r <= rings; ++r)
    for (int s = 0; s <= segs; ++s) {
      const double th = kPi * r / rings, ph = 2 * kPi * s / segs;
      const float x = static_cast<float>(std::sin(th) * std::cos(ph)), y = static_cast<float>(std::cos(th)),
                  z = static_cast<float>(std::sin(th) * std::sin(ph));
      v.insert(v.end(), {x, y, z, x, y, z});
    }
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segs; ++s) {
      const unsigned a = static_cast<unsigned>(r * (segs + 1) + s), b = a + static_cast<unsigned>(segs + 1);
      i.insert(i.end(), {a, b, a + 1, a + 1, b, b + 1});
    }
}

// Open cylinder of radius 1 from y = 0 to y = 1.
void cylinder(std::vector<float>& v, std::vector<unsigned>& i, int segs) {
  for (int s = 0; s <= segs; ++s) {
    const double ph = 2 * kPi * s / segs;
    const float x = static_cast<float>(std::cos(ph)), z = static_cast<float>(std::sin(ph));
    v.insert(v.end(), {x, 0, z, x, 0, z, x, 1, z, x, 0, z});
  }
  for (int s = 0; s < segs; ++s) {
    const unsigned a = static_cast<unsigned>(2 * s);
    i.insert(i.end(), {a, a + 1, a + 2, a + 2, a + 1, a + 3});
  }
}

void put_color(std::vector<float>& out, const Color& c) { out.insert(out.end(), {c.r, c.g, c.b, c.a}); }

// Columns of the transform taking the unit cylinder onto the bone a -> b with radius r.
void bone_instance(std::vector<float>& out, const Vec3& a, const Vec3& b, double r, const Color& c) {
  const Vec3 axis = b - a;
  const double len = length(axis);
  const Vec3 y = axis / std::max(len, 1e-12);
  const Vec3 helper = std::fabs(y.y) < 0.9 ? Vec3{0, 1, 0} : Vec3{1, 0, 0};
  const Vec3 x = normalize(cross(helper, y)), z = cross(x, y);
  const auto f = [](double v) { return static_cast<float>(v); };
  out.insert(out.end(),
             {f(x.x * r), f(x.y * r), f(x.z * r), 0, f(axis.x), f(axis.y), f(axis.z), 0, f(z.x * r), f(z.y * r), f(z.z * r), 0, f(a.x), f(a.y), f(a.z), 1});
  put_color(out, c);
}

void ball_instance(std::vector<float>& out, const Vec3& p, float r, const Color& c, float squash = 1) {
  const auto f = [](double v) { return static_cast<float>(v); };
  out.insert(out.end(), {r, 0, 0, 0, 0, r * squash, 0, 0, 0, 0, r, 0, f(p.x), f(p.y), f(p.z), 1});
  put_color(out, c);
}

}  // namespace

// A skinned mesh on the GPU: positions+normals, joints (int), weights; triangles; UVs and
// vertex colours (`abo`, 6 floats a vertex) when the mesh has either.
struct SkinBuffers {
  GLuint vao = 0, vbo = 0, jbo = 0, ibo = 0, abo = 0;
  GLsizei count = 0;
  bool used = false;
  bool uvs = false, colors = false;
};

// A decoded texture on the GPU (0: the image could not be decoded; drawn without it).
struct GpuTexture {
  GLuint tex = 0;
  bool used = false;
  bool used_before = false;  // decoding was tried (a failed decode is not retried every frame)
};

// sRGB display value of a linear channel (what the shaders work in).
float to_display(float linear) { return linear <= 0.0031308f ? 12.92f * linear : 1.055f * std::pow(linear, 1 / 2.4f) - 0.055f; }

// One drawn body's posed vertices (positions and normals, 6 floats each), written by the skinning
// pass; a VAO over them with the mesh's triangles.
struct Posed {
  GLuint vao = 0, vbo = 0;
  GLsizei vertices = 0;
  GLuint ibo = 0;  // the mesh's (not owned)
};

struct Renderer::Impl {
  GLuint mesh_prog = 0, line_prog = 0, skin_tf_prog = 0, skin_tf_tex_prog = 0, posed_prog = 0;
  GLuint skin_draw_prog = 0, skin_draw_tex_prog = 0;  // skinning in the draw: palette from uniforms, from the buffer texture
  GLuint prog = 0;                                    // the program draw_skins draws with
  int uniform_joints = 0;                             // skeletons up to this size read their palette from uniforms
  std::vector<std::vector<Posed>> posed;              // per skin of the draw list, per mesh
  GLuint palette_buf = 0, palette_tex = 0;
  std::map<std::uint64_t, SkinBuffers> skins;    // by SkinnedMesh::id; unused ones are freed after each draw
  std::map<std::uint64_t, GpuTexture> textures;  // by Texture::id; likewise
  Mesh ball, bone;
  GLuint line_vao = 0, line_vbo = 0;
  std::vector<float> scratch, balls, bones, lines;

  void draw_lines(const std::vector<float>& data, GLenum mode, const Mat4& vp) {
    if (data.empty()) return;
    glUseProgram(line_prog);
    glUniformMatrix4fv(glGetUniformLocation(line_prog, "u_vp"), 1, GL_FALSE, vp.data());
    glBindVertexArray(line_vao);
    glBindBuffer(GL_ARRAY_BUFFER, line_vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.size() * sizeof(float)), data.data(), GL_STREAM_DRAW);
    glDrawArrays(mode, 0, static_cast<GLsizei>(data.size() / 7));
    glBindVertexArray(0);
  }
  SkinBuffers& upload(const SkinnedMesh& mesh) {
    SkinBuffers& b = skins[mesh.id];
    b.used = true;
    if (b.vao) return b;
    std::vector<float> v;
    v.reserve(mesh.positions.size() * 10);
    std::vector<int> jt;
    jt.reserve(mesh.positions.size() * 4);
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
      const Vec3 p = mesh.positions[i], n = i < mesh.normals.size() ? mesh.normals[i] : Vec3{0, 1, 0};
      v.insert(v.end(),
               {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z), static_cast<float>(n.x), static_cast<float>(n.y),
                static_cast<float>(n.z)});
      const auto& w = mesh.weights[i];
      v.insert(v.end(), {w[0], w[1], w[2], w[3]});
      for (int k = 0; k < 4; ++k) jt.push_back(mesh.joints[i][k]);
    }
    glGenVertexArrays(1, &b.vao);
    glBindVertexArray(b.vao);
    glGenBuffers(1, &b.vbo);
    glBindBuffer(GL_ARRAY_BUFFER, b.vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(float)), v.data(), GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 10 * sizeof(float), nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 10 * sizeof(float), reinterpret_cast<void*>(3 * sizeof(float)));
    glEnableVertexAttribArray(3);
    glVertexAttribPointer(3, 4, GL_FLOAT, GL_FALSE, 10 * sizeof(float), reinterpret_cast<void*>(6 * sizeof(float)));
    glGenBuffers(1, &b.jbo);
    glBindBuffer(GL_ARRAY_BUFFER, b.jbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(jt.size() * sizeof(int)), jt.data(), GL_STATIC_DRAW);
    glEnableVertexAttribArray(2);
    glVertexAttribIPointer(2, 4, GL_INT, 4 * sizeof(int), nullptr);
    glGenBuffers(1, &b.ibo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, b.ibo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.triangles.size() * sizeof(mesh.triangles[0])), mesh.triangles.data(), GL_STATIC_DRAW);
    b.count = static_cast<GLsizei>(mesh.triangles.size() * 3);
    glBindVertexArray(0);
    const std::size_t nv = mesh.positions.size();
    b.uvs = mesh.uvs.size() == nv;
    b.colors = mesh.colors.size() == nv;
    if (b.uvs || b.colors) {
      std::vector<float> a;
      a.reserve(nv * 6);
      for (std::size_t i = 0; i < nv; ++i) {
        const auto uv = b.uvs ? mesh.uvs[i] : std::array<float, 2>{0, 0};
        const auto c = b.colors ? mesh.colors[i] : std::array<float, 4>{1, 1, 1, 1};
        a.insert(a.end(), {uv[0], uv[1], to_display(c[0]), to_display(c[1]), to_display(c[2]), c[3]});
      }
      glGenBuffers(1, &b.abo);
      glBindBuffer(GL_ARRAY_BUFFER, b.abo);
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(a.size() * sizeof(float)), a.data(), GL_STATIC_DRAW);
      glBindVertexArray(b.vao);  // for skinning in the draw (attributes 4, 5)
      glEnableVertexAttribArray(4);
      glVertexAttribPointer(4, 2, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
      glEnableVertexAttribArray(5);
      glVertexAttribPointer(5, 4, GL_FLOAT, GL_FALSE, 6 * sizeof(float), reinterpret_cast<void*>(2 * sizeof(float)));
      glBindVertexArray(0);
    }
    return b;
  }
  // The texture's GL name, decoded and uploaded (with mipmaps) the first time it is drawn.
  GLuint texture(const Texture& t) {
    GpuTexture& g = textures[t.id];
    g.used = true;
    if (g.tex || g.used_before) return g.tex;
    g.used_before = true;
    auto im = decode_image(t.bytes, t.name);
    if (!im) return 0;
    glGenTextures(1, &g.tex);
    glBindTexture(GL_TEXTURE_2D, g.tex);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, im->width, im->height, 0, GL_RGBA, GL_UNSIGNED_BYTE, im->rgba.data());
    glGenerateMipmap(GL_TEXTURE_2D);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);  // glTF's default sampler
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
    return g.tex;
  }
  static void release(SkinBuffers& b) {
    glDeleteBuffers(1, &b.abo);
    glDeleteBuffers(1, &b.vbo);
    glDeleteBuffers(1, &b.jbo);
    glDeleteBuffers(1, &b.ibo);
    glDeleteVertexArrays(1, &b.vao);
  }
  // Poses every skinned body of the list into its posed buffer (one skinning pass a frame).
  void pose_skins(const DrawList& d) {
    if (posed.size() < d.skins.size()) posed.resize(d.skins.size());
    glEnable(GL_RASTERIZER_DISCARD);
    for (std::size_t k = 0; k < d.skins.size(); ++k) {
      const auto& sk = d.skins[k];
      const auto joints = static_cast<int>(sk.palette.size() / 12);
      if (joints <= uniform_joints) {
        glUseProgram(skin_tf_prog);
        glUniform4fv(glGetUniformLocation(skin_tf_prog, "u_pal"), 3 * joints, sk.palette.data());
      } else {
        glUseProgram(skin_tf_tex_prog);
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_BUFFER, palette_tex);
        glUniform1i(glGetUniformLocation(skin_tf_tex_prog, "u_palette"), 0);
        glBindBuffer(GL_TEXTURE_BUFFER, palette_buf);
        glBufferData(GL_TEXTURE_BUFFER, static_cast<GLsizeiptr>(sk.palette.size() * sizeof(float)), sk.palette.data(), GL_STREAM_DRAW);
      }
      auto& out = posed[k];
      if (out.size() < sk.meshes->size()) out.resize(sk.meshes->size());
      for (std::size_t i = 0; i < sk.meshes->size(); ++i) {
        const SkinnedMesh& mesh = (*sk.meshes)[i];
        const SkinBuffers& b = upload(mesh);
        Posed& p = out[i];
        const auto nv = static_cast<GLsizei>(mesh.positions.size());
        if (!p.vao) {
          glGenVertexArrays(1, &p.vao);
          glGenBuffers(1, &p.vbo);
        }
        glBindVertexArray(p.vao);
        glBindBuffer(GL_ARRAY_BUFFER, p.vbo);
        if (p.vertices != nv) glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(nv) * 6 * static_cast<GLsizeiptr>(sizeof(float)), nullptr, GL_STREAM_COPY);
        p.vertices = nv;
        glEnableVertexAttribArray(0);
        glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
        glEnableVertexAttribArray(1);
        glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), reinterpret_cast<void*>(3 * sizeof(float)));
        if (b.abo) {
          glBindBuffer(GL_ARRAY_BUFFER, b.abo);
          glEnableVertexAttribArray(2);
          glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
          glEnableVertexAttribArray(3);
          glVertexAttribPointer(3, 4, GL_FLOAT, GL_FALSE, 6 * sizeof(float), reinterpret_cast<void*>(2 * sizeof(float)));
        } else {  // the constant attribute values (glVertexAttrib4f below) apply
          glDisableVertexAttribArray(2);
          glDisableVertexAttribArray(3);
        }
        p.ibo = b.ibo;
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, p.ibo);
        glBindVertexArray(b.vao);
        glBindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 0, p.vbo);
        glBeginTransformFeedback(GL_POINTS);
        glDrawArrays(GL_POINTS, 0, nv);
        glEndTransformFeedback();
      }
    }
    glBindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 0, 0);
    glDisable(GL_RASTERIZER_DISCARD);
    glBindVertexArray(0);
  }
  // Draws the bodies: opaque and masked meshes first, then blended ones over them without
  // writing depth. `lit`: the lit pass (materials, culling, blending); else the shadow pass
  // (shapes only). `direct`: skinned in the draw (skin_draw programs, the mesh's own buffers);
  // else the posed buffers of pose_skins with the posed program (its u_vp, u_flatten, u_shadow set).
  void draw_skins(const DrawList& d, bool lit, bool direct, const Mat4& vp) {
    glVertexAttrib2f(direct ? 4 : 2, 0, 0);
    glVertexAttrib4f(direct ? 5 : 3, 1, 1, 1, 1);
    if (!direct) prog = posed_prog;
    for (const bool blended : {false, true}) {
      if (blended && !lit) break;
      for (std::size_t k = 0; k < d.skins.size() && (direct || k < posed.size()); ++k) {
        const auto& sk = d.skins[k];
        bool palette_set = false;
        for (std::size_t i = 0; i < sk.meshes->size() && (direct || i < posed[k].size()); ++i) {
          const SkinnedMesh& mesh = (*sk.meshes)[i];
          const Material& mt = mesh.material;
          const bool blend = lit && mt.authored && mt.alpha_mode == AlphaMode::Blend;
          if (blend != blended) continue;
          if (direct && !palette_set) {
            use_palette(sk, vp);
            palette_set = true;
          }
          set_material(sk, mesh, lit);
          if (blend) {
            glEnable(GL_BLEND);
            glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
            glDepthMask(GL_FALSE);
          }
          const bool cull = lit && mt.authored && !mt.double_sided;
          if (cull) glEnable(GL_CULL_FACE);
          glBindVertexArray(direct ? upload(mesh).vao : posed[k][i].vao);
          glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(mesh.triangles.size() * 3), GL_UNSIGNED_INT, nullptr);
          if (cull) glDisable(GL_CULL_FACE);
          if (blend) {
            glDisable(GL_BLEND);
            glDepthMask(GL_TRUE);
          }
        }
      }
    }
    glBindVertexArray(0);
  }
  // Skinning in the draw: the program for this skin's skeleton size, its palette and view.
  void use_palette(const DrawList::Skin& sk, const Mat4& vp) {
    const auto joints = static_cast<int>(sk.palette.size() / 12);
    prog = joints <= uniform_joints ? skin_draw_prog : skin_draw_tex_prog;
    glUseProgram(prog);
    glUniformMatrix4fv(glGetUniformLocation(prog, "u_vp"), 1, GL_FALSE, vp.data());
    glUniform1i(glGetUniformLocation(prog, "u_shadow"), 0);
    glUniform1i(glGetUniformLocation(prog, "u_two_sided"), 1);
    if (prog == skin_draw_prog) {
      glUniform4fv(glGetUniformLocation(prog, "u_pal"), 3 * joints, sk.palette.data());
    } else {
      glActiveTexture(GL_TEXTURE0);
      glBindTexture(GL_TEXTURE_BUFFER, palette_tex);
      glUniform1i(glGetUniformLocation(prog, "u_palette"), 0);
      glBindBuffer(GL_TEXTURE_BUFFER, palette_buf);
      glBufferData(GL_TEXTURE_BUFFER, static_cast<GLsizeiptr>(sk.palette.size() * sizeof(float)), sk.palette.data(), GL_STREAM_DRAW);
    }
  }
  // The posed program's material uniforms for one mesh: its authored look (mixed with the
  // character's colour by the skin's tint) or the character's colour.
  void set_material(const DrawList::Skin& sk, const SkinnedMesh& mesh, bool lit) {
    const Material& mt = mesh.material;
    Color c = sk.color;
    GLuint tex = 0;
    int mode = 0;
    if (mt.authored) {
      const float t = sk.tint;
      const auto mix = [t](float authored, float own) { return authored * (1 - t) + own * t; };
      c = {mix(to_display(mt.base_color[0]), c.r), mix(to_display(mt.base_color[1]), c.g), mix(to_display(mt.base_color[2]), c.b), mt.base_color[3]};
      if (mt.texture && mesh.uvs.size() == mesh.positions.size()) tex = texture(*mt.texture);
      mode = mt.alpha_mode == AlphaMode::Mask ? 1 : mt.alpha_mode == AlphaMode::Blend ? 2 : 0;
    }
    glUniform4f(glGetUniformLocation(prog, "u_color"), c.r, c.g, c.b, c.a);
    // The shadow pass keeps cut-outs (mask) but not textures' colours.
    glUniform1i(glGetUniformLocation(prog, "u_has_tex"), tex && (lit || mode == 1) ? 1 : 0);
    glUniform1i(glGetUniformLocation(prog, "u_mode"), mode);
    glUniform1f(glGetUniformLocation(prog, "u_cutoff"), mt.alpha_cutoff);
    if (tex) {
      glActiveTexture(GL_TEXTURE1);
      glBindTexture(GL_TEXTURE_2D, tex);
      glUniform1i(glGetUniformLocation(prog, "u_tex"), 1);
      glActiveTexture(GL_TEXTURE0);
    }
  }
  // One line segment, two vertices of position and colour, appended to `lines`.
  void add_line(const Vec3& a, const Vec3& b, const Color& c) {
    lines.insert(lines.end(),
                 {static_cast<float>(a.x), static_cast<float>(a.y), static_cast<float>(a.z), c.r, c.g, c.b, c.a, static_cast<float>(b.x),
                  static_cast<float>(b.y), static_cast<float>(b.z), c.r, c.g, c.b, c.a});
  }

  void draw_ground(const DrawList& d, const Mat4& vp, const RenderStyle& st) {
    // Ground and grid: a square around what is drawn and the camera's target, snapped to the grid.
    const double g = d.grid_step > 0 ? d.grid_step : 100;
    const double span = std::max({d.hi.x - d.lo.x, d.hi.z - d.lo.z, 4 * g}) * 0.5 + 3 * g;
    const double cx = std::round((d.lo.x + d.hi.x) * 0.5 / g) * g, cz = std::round((d.lo.z + d.hi.z) * 0.5 / g) * g;
    const int n = std::min(400, static_cast<int>(std::ceil(span / g)));
    lines.clear();
    if (st.grid_on) {
      // The plane as two triangles (drawn with the line program as a triangle list).
      const double e = n * g;
      std::vector<float> quad;
      const Color c = st.ground;
      for (const auto& [px, pz] : {std::pair{-e, -e}, {e, -e}, {e, e}, {-e, -e}, {e, e}, {-e, e}})
        quad.insert(quad.end(), {static_cast<float>(cx + px), 0, static_cast<float>(cz + pz), c.r, c.g, c.b, 1});
      glEnable(GL_POLYGON_OFFSET_FILL);
      glPolygonOffset(1, 1);
      draw_lines(quad, GL_TRIANGLES, vp);
      glDisable(GL_POLYGON_OFFSET_FILL);
      for (int k = -n; k <= n; ++k) {
        add_line({cx + k * g, 0, cz - e}, {cx + k * g, 0, cz + e}, st.grid);
        add_line({cx - e, 0, cz + k * g}, {cx + e, 0, cz + k * g}, st.grid);
      }
      draw_lines(lines, GL_LINES, vp);
    }
  }

  // Planar shadows: everything projected along the light onto y = 0, each pixel darkened once
  // (the stencil), blended over the ground.
  void draw_shadows(const DrawList& d, const Mat4& vp, const Mat4& flatten, const RenderStyle& st) {
    if (!st.shadow_on) return;
    glUniform1i(glGetUniformLocation(mesh_prog, "u_shadow"), 1);
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glEnable(GL_STENCIL_TEST);
    glStencilFunc(GL_EQUAL, 0, 0xFF);
    glStencilOp(GL_KEEP, GL_KEEP, GL_INCR);
    glDepthMask(GL_FALSE);
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(-1, -1);
    draw_instances(bone, bones);
    draw_instances(ball, balls);
    if (!st.mesh_shadows && !d.shadow_bones.empty()) {
      scratch.clear();
      for (const auto& b : d.shadow_bones) bone_instance(scratch, b.a, b.b, b.radius, b.color);
      draw_instances(bone, scratch);
      scratch.clear();
      for (const auto& b : d.shadow_bones) ball_instance(scratch, b.b, b.radius, b.color);
      draw_instances(ball, scratch);
    }
    if (!d.skins.empty() && st.mesh_shadows) {
      glUseProgram(posed_prog);
      glUniformMatrix4fv(glGetUniformLocation(posed_prog, "u_vp"), 1, GL_FALSE, vp.data());
      glUniformMatrix4fv(glGetUniformLocation(posed_prog, "u_flatten"), 1, GL_FALSE, flatten.data());
      glUniform4f(glGetUniformLocation(posed_prog, "u_shadow_color"), 0.05f, 0.06f, 0.08f, st.shadow_alpha);
      glUniform1i(glGetUniformLocation(posed_prog, "u_shadow"), 1);
      draw_skins(d, false, false, vp);
      glUseProgram(mesh_prog);
    }
    glDisable(GL_POLYGON_OFFSET_FILL);
    glDepthMask(GL_TRUE);
    glDisable(GL_STENCIL_TEST);
    glDisable(GL_BLEND);
  }

  void draw_lit(const DrawList& d, const Mat4& vp, bool direct) {
    glUniform1i(glGetUniformLocation(mesh_prog, "u_shadow"), 0);
    glUniform1i(glGetUniformLocation(mesh_prog, "u_lit"), d.lit ? 1 : 0);
    draw_instances(bone, bones);
    draw_instances(ball, balls);
    if (!d.skins.empty()) {
      if (!direct) {
        glUseProgram(posed_prog);
        glUniformMatrix4fv(glGetUniformLocation(posed_prog, "u_vp"), 1, GL_FALSE, vp.data());
        glUniform1i(glGetUniformLocation(posed_prog, "u_shadow"), 0);
        glUniform1i(glGetUniformLocation(posed_prog, "u_two_sided"), 1);
      }
      draw_skins(d, true, direct, vp);
    }
  }

  // GPU copies of meshes and textures no longer drawn are freed.
  void release_unused() {
    for (auto it = textures.begin(); it != textures.end();) {
      if (!it->second.used) {
        glDeleteTextures(1, &it->second.tex);
        it = textures.erase(it);
      } else {
        it->second.used = false;
        ++it;
      }
    }
    for (auto it = skins.begin(); it != skins.end();) {
      if (!it->second.used) {
        release(it->second);
        it = skins.erase(it);
      } else {
        it->second.used = false;
        ++it;
      }
    }
  }

  // Trajectories over the ground; the skeleton over bodies.
  void draw_overlays(const DrawList& d, const Mat4& vp) {
    lines.clear();
    for (const auto& l : d.lines) add_line(l.a, l.b, l.color);
    draw_lines(lines, GL_LINES, vp);
    if (!d.overlay.empty()) {
      lines.clear();
      for (const auto& l : d.overlay) add_line(l.a, l.b, l.color);
      glDisable(GL_DEPTH_TEST);
      draw_lines(lines, GL_LINES, vp);
      glEnable(GL_DEPTH_TEST);
    }
  }

  void draw_instances(const Mesh& m, const std::vector<float>& inst) {
    if (inst.empty()) return;
    glBindVertexArray(m.vao);
    glBindBuffer(GL_ARRAY_BUFFER, m.inst);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(inst.size() * sizeof(float)), inst.data(), GL_STREAM_DRAW);
    glDrawElementsInstanced(GL_TRIANGLES, m.count, GL_UNSIGNED_INT, nullptr, static_cast<GLsizei>(inst.size() / 20));
    glBindVertexArray(0);
  }
};

Result<std::unique_ptr<Renderer>> Renderer::create() {
  std::unique_ptr<Renderer> r(new Renderer());
  r->impl_ = std::make_unique<Impl>();
  Impl& m = *r->impl_;
  auto mp = program(kMeshVs, kMeshFs);
  if (!mp) return mp.error();
  auto lp = program(kLineVs, kLineFs);
  if (!lp) return lp.error();
  GLint vectors = 0;
  glGetIntegerv(GL_MAX_VERTEX_UNIFORM_VECTORS, &vectors);
  m.uniform_joints = std::clamp((vectors - 32) / 3, 0, 256);
  const std::string uniform_vs =
      std::string(kSkinTfHead) + "#define JOINTS " + std::to_string(std::max(1, m.uniform_joints)) + "\n" + kSkinTfUniform + kBlendRows + kSkinTfMain;
  const std::string texture_vs = std::string(kSkinTfHead) + kSkinTfTexture + kBlendRows + kSkinTfMain;
  auto tp = program(uniform_vs.c_str(), nullptr);
  if (!tp) return tp.error();
  auto tt = program(texture_vs.c_str(), nullptr);
  if (!tt) return tt.error();
  m.skin_tf_tex_prog = *tt;
  const std::string uniform_draw =
      std::string(kSkinDrawHead) + "#define JOINTS " + std::to_string(std::max(1, m.uniform_joints)) + "\n" + kSkinTfUniform + kBlendRows + kSkinDrawMain;
  const std::string texture_draw = std::string(kSkinDrawHead) + kSkinTfTexture + kBlendRows + kSkinDrawMain;
  auto sd = program(uniform_draw.c_str(), kPosedFs);
  if (!sd) return sd.error();
  m.skin_draw_prog = *sd;
  auto sdt = program(texture_draw.c_str(), kPosedFs);
  if (!sdt) return sdt.error();
  m.skin_draw_tex_prog = *sdt;
  auto pp = program(kPosedVs, kPosedFs);
  if (!pp) return pp.error();
  m.skin_tf_prog = *tp;
  m.posed_prog = *pp;
  m.mesh_prog = *mp;
  m.line_prog = *lp;
  glGenBuffers(1, &m.palette_buf);
  glBindBuffer(GL_TEXTURE_BUFFER, m.palette_buf);
  glBufferData(GL_TEXTURE_BUFFER, 12 * sizeof(float), nullptr, GL_STREAM_DRAW);
  glGenTextures(1, &m.palette_tex);
  glBindTexture(GL_TEXTURE_BUFFER, m.palette_tex);
  glTexBuffer(GL_TEXTURE_BUFFER, GL_RGBA32F, m.palette_buf);
  std::vector<float> v;
  std::vector<unsigned> i;
  sphere(v, i, 7, 12);  // small on screen: 168 triangles are round enough, and llvmpipe pays per triangle
  make_mesh(m.ball, v, i);
  v.clear();
  i.clear();
  cylinder(v, i, 12);
  make_mesh(m.bone, v, i);
  glGenVertexArrays(1, &m.line_vao);
  glBindVertexArray(m.line_vao);
  glGenBuffers(1, &m.line_vbo);
  glBindBuffer(GL_ARRAY_BUFFER, m.line_vbo);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 7 * sizeof(float), nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, 7 * sizeof(float), reinterpret_cast<void*>(3 * sizeof(float)));
  glBindVertexArray(0);
  if (const GLenum e = glGetError(); e != GL_NO_ERROR) return Error("GL error " + std::to_string(e) + " while setting up the renderer");
  return r;
}

Renderer::~Renderer() {
  if (!impl_) return;
  for (Mesh* m : {&impl_->ball, &impl_->bone}) {
    glDeleteBuffers(1, &m->vbo);
    glDeleteBuffers(1, &m->ibo);
    glDeleteBuffers(1, &m->inst);
    glDeleteVertexArrays(1, &m->vao);
  }
  glDeleteBuffers(1, &impl_->line_vbo);
  glDeleteVertexArrays(1, &impl_->line_vao);
  for (auto& [id, b] : impl_->skins) Impl::release(b);
  for (auto& [id, t] : impl_->textures) glDeleteTextures(1, &t.tex);
  glDeleteTextures(1, &impl_->palette_tex);
  glDeleteBuffers(1, &impl_->palette_buf);
  for (auto& v : impl_->posed)
    for (Posed& p : v) {
      glDeleteBuffers(1, &p.vbo);
      glDeleteVertexArrays(1, &p.vao);
    }
  glDeleteProgram(impl_->skin_tf_prog);
  glDeleteProgram(impl_->skin_tf_tex_prog);
  glDeleteProgram(impl_->posed_prog);
  glDeleteProgram(impl_->skin_draw_prog);
  glDeleteProgram(impl_->skin_draw_tex_prog);
  glDeleteProgram(impl_->mesh_prog);
  glDeleteProgram(impl_->line_prog);
}

void Renderer::draw(const DrawList& d, const Camera& cam, int x, int y, int w, int h, const RenderStyle& st) {
  Impl& m = *impl_;
  glViewport(x, y, w, h);
  glEnable(GL_SCISSOR_TEST);
  glScissor(x, y, w, h);
  glClearColor(st.background.r, st.background.g, st.background.b, 1);
  glClearStencil(0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
  glDisable(GL_SCISSOR_TEST);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glDisable(GL_CULL_FACE);
  const Mat4 vp = mat4_mul(cam.projection(static_cast<double>(w) / std::max(1, h)), cam.view());
  m.draw_ground(d, vp, st);
  // Bodies: with their own shadows, skinned once into posed buffers that the shadow and lit
  // passes draw; with capsule shadows, skinned in the lit pass's draw.
  const bool direct = !st.mesh_shadows || !st.shadow_on;
  if (!d.skins.empty() && !direct) m.pose_skins(d);
  // Instances.
  m.bones.clear();
  m.balls.clear();
  for (const auto& b : d.bones) bone_instance(m.bones, b.a, b.b, b.radius, b.color);
  for (const auto& b : d.balls) ball_instance(m.balls, b.center, b.radius, b.color);
  glUseProgram(m.mesh_prog);
  glUniformMatrix4fv(glGetUniformLocation(m.mesh_prog, "u_vp"), 1, GL_FALSE, vp.data());
  // Planar shadow: project along the light onto y = 0.
  const double lx = -0.35, ly = -1.0, lz = -0.25;  // light direction
  Mat4 flatten{1, 0, 0, 0, static_cast<float>(-lx / ly), 0.0f, static_cast<float>(-lz / ly), 0, 0, 0, 1, 0, 0, 0.0f, 0, 1};
  flatten[13] = 0;
  glUniformMatrix4fv(glGetUniformLocation(m.mesh_prog, "u_flatten"), 1, GL_FALSE, flatten.data());
  glUniform4f(glGetUniformLocation(m.mesh_prog, "u_shadow_color"), 0.05f, 0.06f, 0.08f, st.shadow_alpha);
  m.draw_shadows(d, vp, flatten, st);
  m.draw_lit(d, vp, direct);
  m.release_unused();
  m.draw_overlays(d, vp);
  glUseProgram(0);
}

void Renderer::draw_lines(const std::vector<DrawList::Line>& lines, const Camera& cam, int w, int h) {
  Impl& m = *impl_;
  const Mat4 vp = mat4_mul(cam.projection(static_cast<double>(w) / std::max(1, h)), cam.view());
  std::vector<float> L;
  for (const auto& l : lines)
    L.insert(L.end(),
             {static_cast<float>(l.a.x), static_cast<float>(l.a.y), static_cast<float>(l.a.z), l.color.r, l.color.g, l.color.b, l.color.a,
              static_cast<float>(l.b.x), static_cast<float>(l.b.y), static_cast<float>(l.b.z), l.color.r, l.color.g, l.color.b, l.color.a});
  glDisable(GL_DEPTH_TEST);
  m.draw_lines(L, GL_LINES, vp);
  glEnable(GL_DEPTH_TEST);
}

}  // namespace segue
