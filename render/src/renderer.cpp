#include "fires/render/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "fires/render/gl.hpp"

namespace fires::render {

// --- modes ---------------------------------------------------------------------------------

const std::vector<RenderMode>& all_render_modes() {
  static const std::vector<RenderMode> modes = {RenderMode::Wireframe,
                                                RenderMode::Normals,
                                                RenderMode::Smooth,
                                                RenderMode::Flat,
                                                RenderMode::Operator,
                                                RenderMode::MeanCurvature,
                                                RenderMode::GaussianCurvature,
                                                RenderMode::Area};
  return modes;
}

const char* to_string(RenderMode mode) {
  switch (mode) {
    case RenderMode::Wireframe: return "wireframe";
    case RenderMode::Normals: return "normals";
    case RenderMode::Smooth: return "smooth";
    case RenderMode::Flat: return "flat";
    case RenderMode::Operator: return "operator";
    case RenderMode::MeanCurvature: return "mean";
    case RenderMode::GaussianCurvature: return "gaussian";
    case RenderMode::Area: return "area";
  }
  return "?";
}

const char* label(RenderMode mode) {
  switch (mode) {
    case RenderMode::Wireframe: return "Wireframe";
    case RenderMode::Normals: return "Normals";
    case RenderMode::Smooth: return "Smooth";
    case RenderMode::Flat: return "Flat";
    case RenderMode::Operator: return "Operator";
    case RenderMode::MeanCurvature: return "Mean curvature";
    case RenderMode::GaussianCurvature: return "Gaussian curvature";
    case RenderMode::Area: return "Area";
  }
  return "?";
}

std::optional<RenderMode> parse_render_mode(const std::string& name) {
  for (RenderMode m : all_render_modes())
    if (name == to_string(m)) return m;
  if (name == "mean-curvature") return RenderMode::MeanCurvature;
  if (name == "gaussian-curvature" || name == "gauss") return RenderMode::GaussianCurvature;
  return std::nullopt;
}

std::optional<ScalarField> scalar_field(RenderMode mode) {
  switch (mode) {
    case RenderMode::Operator: return ScalarField::Operator;
    case RenderMode::MeanCurvature: return ScalarField::MeanCurvature;
    case RenderMode::GaussianCurvature: return ScalarField::GaussianCurvature;
    case RenderMode::Area: return ScalarField::Area;
    default: return std::nullopt;
  }
}

// --- framebuffer ---------------------------------------------------------------------------

Framebuffer::Framebuffer(int width, int height) : width_(width), height_(height) {
  if (width < 1 || height < 1 || width > 16384 || height > 16384)
    throw std::invalid_argument("a framebuffer needs a size between 1x1 and 16384x16384");
  GLuint ids[2];
  glGenRenderbuffers(2, ids);
  color_ = ids[0];
  depth_ = ids[1];
  glBindRenderbuffer(GL_RENDERBUFFER, color_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
  glBindRenderbuffer(GL_RENDERBUFFER, depth_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
  GLuint fbo = 0;
  glGenFramebuffers(1, &fbo);
  fbo_ = fbo;
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_);
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error("the offscreen framebuffer is incomplete (status " + std::to_string(status) + ")");
  check_gl("Framebuffer");
}

Framebuffer::~Framebuffer() {
  GLuint fbo = fbo_;
  glDeleteFramebuffers(1, &fbo);
  GLuint ids[2] = {color_, depth_};
  glDeleteRenderbuffers(2, ids);
}

void Framebuffer::bind() const {
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glViewport(0, 0, width_, height_);
}

void Framebuffer::bind_default(int width, int height) {
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glViewport(0, 0, width, height);
}

namespace {
Image read_bound(int width, int height, const char* what) {
  Image image(width, height);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  std::vector<std::uint8_t> rows(image.rgba.size());
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rows.data());
  check_gl(what);
  const std::size_t stride = static_cast<std::size_t>(width) * 4;
  for (int y = 0; y < height; ++y)  // GL rows run bottom to top
    std::memcpy(image.rgba.data() + static_cast<std::size_t>(y) * stride,
                rows.data() + static_cast<std::size_t>(height - 1 - y) * stride, stride);
  return image;
}
}  // namespace

Image Framebuffer::read() const {
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
  return read_bound(width_, height_, "Framebuffer::read");
}

Image Framebuffer::read_default(int width, int height) {
  glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  glReadBuffer(GL_BACK);
  Image image = read_bound(width, height, "Framebuffer::read_default");
  return image;
}

// --- shaders -------------------------------------------------------------------------------

namespace {

// One vertex and one fragment shader, specialised per mode by #defines so each program passes
// only the varyings its mode needs: the software rasteriser pays per triangle for every
// interpolated value, and most triangles of a large mesh cover less than a pixel.
const char* kMeshVertex = R"(
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in float a_scalar;
layout(location = 3) in vec3 a_color;
uniform mat4 u_view;
uniform mat4 u_projection;
#if defined(MODE_SMOOTH) || (defined(MODE_SCALAR) && defined(SHADE))
out vec3 v_view_normal;
#endif
#if defined(MODE_FLAT)
out vec3 v_view_position;
#endif
#if defined(MODE_NORMALS)
out vec3 v_world_normal;
#endif
#if defined(MODE_SCALAR)
out float v_scalar;
#endif
#if defined(VERTEX_COLOR)
out vec3 v_color;
#endif
void main() {
  vec4 p = u_view * vec4(a_position, 1.0);
#if defined(MODE_SMOOTH) || (defined(MODE_SCALAR) && defined(SHADE))
  v_view_normal = mat3(u_view) * a_normal;
#endif
#if defined(MODE_FLAT)
  v_view_position = p.xyz;
#endif
#if defined(MODE_NORMALS)
  v_world_normal = a_normal;
#endif
#if defined(MODE_SCALAR)
  v_scalar = a_scalar;
#endif
#if defined(VERTEX_COLOR)
  v_color = a_color;
#endif
  gl_Position = u_projection * p;
}
)";

const char* kMeshFragment = R"(
#if defined(MODE_SMOOTH) || (defined(MODE_SCALAR) && defined(SHADE))
in vec3 v_view_normal;
#endif
#if defined(MODE_FLAT)
in vec3 v_view_position;
#endif
#if defined(MODE_NORMALS)
in vec3 v_world_normal;
#endif
#if defined(MODE_SCALAR)
in float v_scalar;
uniform float u_lo;
uniform float u_inv_span;
#endif
#if defined(VERTEX_COLOR)
in vec3 v_color;
#else
uniform vec3 u_base_color;
#endif
out vec4 frag_color;
const vec3 kLight = vec3(0.25, 0.35, 1.0) / length(vec3(0.25, 0.35, 1.0));
// Blinn-Phong with the viewer at infinity (half vector constant): no position varying needed.
const vec3 kHalf = (kLight + vec3(0.0, 0.0, 1.0)) / length(kLight + vec3(0.0, 0.0, 1.0));
vec3 lit(vec3 base, vec3 n) {
  float diffuse = max(dot(n, kLight), 0.0);
  float specular = pow(max(dot(n, kHalf), 0.0), 48.0);
  return base * (0.25 + 0.75 * diffuse) + vec3(0.18 * specular);
}
#if defined(MODE_SCALAR)
// ColorMap::rainbow() in closed form: the same piecewise-linear map through blue, cyan, green,
// yellow and red at t = 0, 1/4, 1/2, 3/4, 1, without indexing a uniform array per pixel.
vec3 colormap(float t) {
  float x = 4.0 * clamp(t, 0.0, 1.0);
  return clamp(vec3(x - 2.0, min(x, 4.0 - x), 2.0 - x), 0.0, 1.0);
}
#endif
void main() {
#if defined(MODE_NORMALS)
  frag_color = vec4(0.5 * normalize(v_world_normal) + 0.5, 1.0);
#elif defined(MODE_SCALAR)
  vec3 c = colormap((v_scalar - u_lo) * u_inv_span);
#if defined(SHADE)
  c = lit(c, normalize(gl_FrontFacing ? v_view_normal : -v_view_normal));
#endif
  frag_color = vec4(c, 1.0);
#else
#if defined(MODE_FLAT)
  vec3 n = normalize(cross(dFdx(v_view_position), dFdy(v_view_position)));
#else
  vec3 n = normalize(gl_FrontFacing ? v_view_normal : -v_view_normal);
#endif
#if defined(VERTEX_COLOR)
  vec3 base = v_color;
#else
  vec3 base = u_base_color;
#endif
  if (!gl_FrontFacing) base *= vec3(1.0, 0.62, 0.5);
  frag_color = vec4(lit(base, n), 1.0);
#endif
}
)";

const char* kLineVertex = R"(
layout(location = 0) in vec3 a_position;
layout(location = 3) in vec3 a_color;
uniform mat4 u_view;
uniform mat4 u_projection;
uniform float u_point_size;
out vec3 v_color;
void main() {
  v_color = a_color;
  gl_Position = u_projection * (u_view * vec4(a_position, 1.0));
  gl_PointSize = u_point_size;
}
)";

const char* kLineFragment = R"(
in vec3 v_color;
uniform bool u_round;
out vec4 frag_color;
void main() {
  if (u_round && length(gl_PointCoord - vec2(0.5)) > 0.5) discard;
  frag_color = vec4(v_color, 1.0);
}
)";

const char* kFrameVertex = R"(
layout(location = 0) in vec2 a_ndc;
layout(location = 1) in vec2 a_uv;
out vec2 v_uv;
void main() {
  v_uv = a_uv;
  gl_Position = vec4(a_ndc, 0.0, 1.0);
}
)";

const char* kFrameFragment = R"(
in vec2 v_uv;
uniform sampler2D u_texture;
uniform bool u_grey;
out vec4 frag_color;
void main() {
  vec4 c = texture(u_texture, v_uv);
  frag_color = u_grey ? vec4(c.rrr, 1.0) : vec4(c.rgb, 1.0);
}
)";

GLuint compile(GLenum type, const std::string& source, const char* what) {
  const GLuint shader = glCreateShader(type);
  const char* text = source.c_str();
  glShaderSource(shader, 1, &text, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {0};
    glGetShaderInfoLog(shader, sizeof log - 1, nullptr, log);
    glDeleteShader(shader);
    throw std::runtime_error(std::string("shader '") + what + "' does not compile: " + log);
  }
  return shader;
}

GLuint link_program(const char* vertex, const char* fragment, const std::string& defines, const char* what) {
  const std::string header = "#version 330 core\n" + defines;
  const GLuint vs = compile(GL_VERTEX_SHADER, header + vertex, what);
  const GLuint fs = compile(GL_FRAGMENT_SHADER, header + fragment, what);
  const GLuint program = glCreateProgram();
  glAttachShader(program, vs);
  glAttachShader(program, fs);
  glLinkProgram(program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {0};
    glGetProgramInfoLog(program, sizeof log - 1, nullptr, log);
    glDeleteProgram(program);
    throw std::runtime_error(std::string("shader program '") + what + "' does not link: " + log);
  }
  return program;
}

void set_matrix(GLuint program, const char* name, const Eigen::Matrix4d& m) {
  const Eigen::Matrix4f f = m.cast<float>();  // column-major like GL
  glUniformMatrix4fv(glGetUniformLocation(program, name), 1, GL_FALSE, f.data());
}

struct GpuMesh {
  std::uint64_t revision = 0;
  GLuint vao = 0, vertex_buffer = 0, scalar_buffer = 0, color_buffer = 0, triangle_buffer = 0, edge_buffer = 0;
  GLsizei triangle_indices = 0, edge_indices = 0, vertices = 0;
  bool has_colors = false;
  std::optional<ScalarField> uploaded_field;
  // normal vectors, built when first shown
  GLuint normals_vao = 0, normals_buffer = 0;
  double normals_length = -1;
  std::map<ScalarField, ScalarRange> ranges;  // robust ranges of this revision

  void release() {
    GLuint buffers[] = {vertex_buffer, scalar_buffer, color_buffer, triangle_buffer, edge_buffer, normals_buffer};
    glDeleteBuffers(6, buffers);
    GLuint arrays[] = {vao, normals_vao};
    glDeleteVertexArrays(2, arrays);
    *this = GpuMesh{};
  }
};

struct GpuLines {
  std::uint64_t revision = 0;
  GLuint vao = 0, buffer = 0;
  std::vector<GLint> first;
  std::vector<GLsizei> count;
  std::vector<bool> closed;
  void release() {
    glDeleteBuffers(1, &buffer);
    glDeleteVertexArrays(1, &vao);
    *this = GpuLines{};
  }
};

struct GpuTexture {
  std::uint64_t revision = 0;
  GLuint texture = 0;
  void release() {
    glDeleteTextures(1, &texture);
    *this = GpuTexture{};
  }
};

template <class Cache, class Items>
void drop_stale(Cache& cache, const Items& items) {
  for (auto it = cache.begin(); it != cache.end();) {
    if (items.count(it->first)) {
      ++it;
    } else {
      it->second.release();
      it = cache.erase(it);
    }
  }
}

}  // namespace

struct Renderer::Impl {
  GLuint lines = 0, frame = 0;
  std::map<std::string, GLuint> mesh_programs;  // by their #defines
  GLuint stream_vao = 0, stream_buffer = 0;     // pens, markers, frame quads: rebuilt each frame
  std::map<std::string, GpuMesh> meshes;
  std::map<std::string, GpuLines> polylines;
  std::map<std::string, GpuLines> points;  // one "line" of all points
  std::map<std::string, GpuTexture> frames;

  Impl() {
    for (const char* mode : {"MODE_SMOOTH", "MODE_FLAT", "MODE_NORMALS", "MODE_SCALAR"})
      mesh_program(mode, false, false);
    lines = link_program(kLineVertex, kLineFragment, "", "lines");
    frame = link_program(kFrameVertex, kFrameFragment, "", "frame");
    glGenVertexArrays(1, &stream_vao);
    glGenBuffers(1, &stream_buffer);
    check_gl("Renderer");
  }

  ~Impl() {
    for (auto& [n, m] : meshes) m.release();
    for (auto& [n, l] : polylines) l.release();
    for (auto& [n, l] : points) l.release();
    for (auto& [n, t] : frames) t.release();
    for (auto& [defines, p] : mesh_programs) glDeleteProgram(p);
    for (GLuint p : {lines, frame}) glDeleteProgram(p);
    glDeleteBuffers(1, &stream_buffer);
    glDeleteVertexArrays(1, &stream_vao);
  }

  GLuint mesh_program(const char* mode, bool vertex_color, bool shade) {
    std::string defines = std::string("#define ") + mode + "\n";
    if (vertex_color) defines += "#define VERTEX_COLOR\n";
    if (shade) defines += "#define SHADE\n";
    auto it = mesh_programs.find(defines);
    if (it == mesh_programs.end())
      it = mesh_programs.emplace(defines, link_program(kMeshVertex, kMeshFragment, defines, mode)).first;
    return it->second;
  }

  void upload(GpuMesh& g, const MeshData& m, std::uint64_t revision) {
    m.validate();
    if (g.vao) g.release();
    g.revision = revision;
    glGenVertexArrays(1, &g.vao);
    glBindVertexArray(g.vao);
    const std::vector<Vec3f> computed = m.normals.empty() ? m.computed_normals() : std::vector<Vec3f>();
    const std::vector<Vec3f>& normals = m.normals.empty() ? computed : m.normals;
    std::vector<float> interleaved(m.positions.size() * 6);
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
      std::memcpy(&interleaved[6 * i], m.positions[i].data(), 3 * sizeof(float));
      std::memcpy(&interleaved[6 * i + 3], normals[i].data(), 3 * sizeof(float));
    }
    glGenBuffers(1, &g.vertex_buffer);
    glBindBuffer(GL_ARRAY_BUFFER, g.vertex_buffer);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(interleaved.size() * sizeof(float)), interleaved.data(),
                 GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), reinterpret_cast<void*>(3 * sizeof(float)));
    g.vertices = static_cast<GLsizei>(m.positions.size());
    if (!m.vertex_colors.empty()) {
      std::vector<float> colors(3 * m.vertex_colors.size());
      for (std::size_t i = 0; i < m.vertex_colors.size(); ++i) {
        colors[3 * i] = m.vertex_colors[i].r;
        colors[3 * i + 1] = m.vertex_colors[i].g;
        colors[3 * i + 2] = m.vertex_colors[i].b;
      }
      glGenBuffers(1, &g.color_buffer);
      glBindBuffer(GL_ARRAY_BUFFER, g.color_buffer);
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(colors.size() * sizeof(float)), colors.data(),
                   GL_STATIC_DRAW);
      glEnableVertexAttribArray(3);
      glVertexAttribPointer(3, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
      g.has_colors = true;
    }
    std::vector<std::uint32_t> triangles;
    m.triangles(triangles);
    glGenBuffers(1, &g.triangle_buffer);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.triangle_buffer);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(triangles.size() * sizeof(std::uint32_t)),
                 triangles.data(), GL_STATIC_DRAW);
    g.triangle_indices = static_cast<GLsizei>(triangles.size());
    const std::vector<std::uint32_t> edges = m.edges();
    glGenBuffers(1, &g.edge_buffer);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.edge_buffer);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(edges.size() * sizeof(std::uint32_t)), edges.data(),
                 GL_STATIC_DRAW);
    g.edge_indices = static_cast<GLsizei>(edges.size());
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.triangle_buffer);  // the VAO keeps the triangles bound
    glBindVertexArray(0);
    check_gl("mesh upload");
  }

  void upload_field(GpuMesh& g, const MeshData& m, std::optional<ScalarField> field) {
    if (g.uploaded_field == field) return;
    glBindVertexArray(g.vao);
    auto it = field ? m.fields.find(*field) : m.fields.end();
    if (it == m.fields.end()) {
      glDisableVertexAttribArray(2);
      g.uploaded_field.reset();
    } else {
      if (!g.scalar_buffer) glGenBuffers(1, &g.scalar_buffer);
      glBindBuffer(GL_ARRAY_BUFFER, g.scalar_buffer);
      const std::vector<float> shown = shown_values(m, *field);  // boundary vertices: their neighbours' mean
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(shown.size() * sizeof(float)), shown.data(),
                   GL_STATIC_DRAW);
      glEnableVertexAttribArray(2);
      glVertexAttribPointer(2, 1, GL_FLOAT, GL_FALSE, 0, nullptr);
      g.uploaded_field = field;
    }
    glBindVertexArray(0);
  }

  void upload_normals(GpuMesh& g, const MeshData& m, double length) {
    if (g.normals_vao && g.normals_length == length) return;
    const std::vector<Vec3f> computed = m.normals.empty() ? m.computed_normals() : std::vector<Vec3f>();
    const std::vector<Vec3f>& normals = m.normals.empty() ? computed : m.normals;
    std::vector<float> segments(m.positions.size() * 6);
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
      const Vec3f a = m.positions[i], b = a + static_cast<float>(length) * normals[i];
      std::memcpy(&segments[6 * i], a.data(), 3 * sizeof(float));
      std::memcpy(&segments[6 * i + 3], b.data(), 3 * sizeof(float));
    }
    if (!g.normals_vao) {
      glGenVertexArrays(1, &g.normals_vao);
      glGenBuffers(1, &g.normals_buffer);
    }
    glBindVertexArray(g.normals_vao);
    glBindBuffer(GL_ARRAY_BUFFER, g.normals_buffer);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(segments.size() * sizeof(float)), segments.data(),
                 GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
    glBindVertexArray(0);
    g.normals_length = length;
  }

  std::optional<ScalarRange> range_of(GpuMesh& g, const MeshData& m, ScalarField field, const RenderOptions& o) {
    if (o.fixed_range) return *o.fixed_range;
    auto it = m.fields.find(field);
    if (it == m.fields.end()) return std::nullopt;
    auto r = g.ranges.find(field);
    if (r == g.ranges.end()) r = g.ranges.emplace(field, *automatic_range(m, field, o.range_rule)).first;
    return r->second;
  }

  void upload_lines(GpuLines& g, const std::vector<const std::vector<Vec3f>*>& strips,
                    const std::vector<const Color*>& colors, const std::vector<bool>& closed, std::uint64_t revision) {
    if (g.vao) g.release();
    g.revision = revision;
    std::vector<float> data;
    for (std::size_t s = 0; s < strips.size(); ++s) {
      g.first.push_back(static_cast<GLint>(data.size() / 6));
      g.count.push_back(static_cast<GLsizei>(strips[s]->size()));
      g.closed.push_back(closed[s]);
      for (const Vec3f& p : *strips[s]) {
        data.insert(data.end(), {p.x(), p.y(), p.z(), colors[s]->r, colors[s]->g, colors[s]->b});
      }
    }
    glGenVertexArrays(1, &g.vao);
    glGenBuffers(1, &g.buffer);
    glBindVertexArray(g.vao);
    glBindBuffer(GL_ARRAY_BUFFER, g.buffer);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.size() * sizeof(float)), data.data(), GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
    glEnableVertexAttribArray(3);
    glVertexAttribPointer(3, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), reinterpret_cast<void*>(3 * sizeof(float)));
    glBindVertexArray(0);
  }

  // Streams interleaved (x, y, z, r, g, b) vertices and draws them with the line program.
  void draw_stream(const std::vector<float>& data, GLenum primitive) {
    if (data.empty()) return;
    glBindVertexArray(stream_vao);
    glBindBuffer(GL_ARRAY_BUFFER, stream_buffer);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.size() * sizeof(float)), data.data(), GL_STREAM_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
    glEnableVertexAttribArray(3);
    glVertexAttribPointer(3, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), reinterpret_cast<void*>(3 * sizeof(float)));
    glDisableVertexAttribArray(1);
    glDrawArrays(primitive, 0, static_cast<GLsizei>(data.size() / 6));
    glBindVertexArray(0);
  }

  void draw_meshes(const Scene& scene, const ViewParams& view, const RenderOptions& o) {
    const std::optional<ScalarField> field = scalar_field(o.mode);
    const bool wireframe = o.mode == RenderMode::Wireframe;
    const double normal_length =
        o.normal_length > 0 ? o.normal_length : (o.normals ? 0.04 * scene.bounding_sphere().radius : 0.0);
    for (const auto& [name, item] : scene.meshes()) {
      if (!item.visible || !item.data) continue;
      const MeshData& m = *item.data;
      GpuMesh& g = meshes[name];
      if (g.revision != item.revision || !g.vao) upload(g, m, item.revision);
      const bool faces = !wireframe && o.faces && g.triangle_indices > 0;
      if (faces) {
        const char* mode = "MODE_SMOOTH";
        std::optional<ScalarRange> range;
        if (field) {
          upload_field(g, m, field);
          if (g.uploaded_field) range = range_of(g, m, *field, o);
          if (range) mode = "MODE_SCALAR";
        } else if (o.mode == RenderMode::Flat) {
          mode = "MODE_FLAT";
        } else if (o.mode == RenderMode::Normals) {
          mode = "MODE_NORMALS";
        }
        const GLuint program =
            mesh_program(mode, g.has_colors && !range && o.mode != RenderMode::Normals, range && o.shade_scalar);
        glUseProgram(program);
        glUniform3f(glGetUniformLocation(program, "u_base_color"), item.color.r, item.color.g, item.color.b);
        set_matrix(program, "u_view", view.view);
        set_matrix(program, "u_projection", view.projection);
        if (range) {
          glUniform1f(glGetUniformLocation(program, "u_lo"), static_cast<float>(range->lo));
          glUniform1f(glGetUniformLocation(program, "u_inv_span"), static_cast<float>(1.0 / (range->hi - range->lo)));
        }
        glBindVertexArray(g.vao);
        if (o.edges) {
          glEnable(GL_POLYGON_OFFSET_FILL);
          glPolygonOffset(1.0f, 1.0f);
        }
        glDrawElements(GL_TRIANGLES, g.triangle_indices, GL_UNSIGNED_INT, nullptr);
        glDisable(GL_POLYGON_OFFSET_FILL);
      }
      glUseProgram(lines);
      set_matrix(lines, "u_view", view.view);
      set_matrix(lines, "u_projection", view.projection);
      glUniform1i(glGetUniformLocation(lines, "u_round"), 0);
      glUniform1f(glGetUniformLocation(lines, "u_point_size"), o.vertex_size_px);
      if (wireframe || o.edges) {
        const Color c = wireframe ? o.wire_color : o.edge_color;
        glBindVertexArray(g.vao);
        glDisableVertexAttribArray(3);  // the edge colour is a constant attribute
        glVertexAttrib3f(3, c.r, c.g, c.b);
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.edge_buffer);
        glDrawElements(GL_LINES, g.edge_indices, GL_UNSIGNED_INT, nullptr);
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.triangle_buffer);
        if (g.has_colors) glEnableVertexAttribArray(3);
      }
      if (o.vertices) {
        glUniform1i(glGetUniformLocation(lines, "u_round"), 1);
        glBindVertexArray(g.vao);
        glDisableVertexAttribArray(3);
        glVertexAttrib3f(3, o.vertex_color.r, o.vertex_color.g, o.vertex_color.b);
        glDrawArrays(GL_POINTS, 0, g.vertices);
        if (g.has_colors) glEnableVertexAttribArray(3);
        glUniform1i(glGetUniformLocation(lines, "u_round"), 0);
      }
      if (o.normals) {
        upload_normals(g, m, normal_length);
        glBindVertexArray(g.normals_vao);
        glVertexAttrib3f(3, o.normal_color.r, o.normal_color.g, o.normal_color.b);
        glDrawArrays(GL_LINES, 0, 2 * g.vertices);
      }
      glBindVertexArray(0);
    }
  }

  void draw_polylines(const Scene& scene, const ViewParams& view) {
    glUseProgram(lines);
    set_matrix(lines, "u_view", view.view);
    set_matrix(lines, "u_projection", view.projection);
    glUniform1i(glGetUniformLocation(lines, "u_round"), 0);
    for (const bool top : {false, true}) {
      if (top) glDisable(GL_DEPTH_TEST);
      for (const auto& [name, item] : scene.polylines())
        if (item.visible && item.data && item.data->on_top == top) draw_polyline_set(name, item);
    }
    glEnable(GL_DEPTH_TEST);
    glBindVertexArray(0);
  }

  void draw_polyline_set(const std::string& name, const SceneItem<PolylineSet>& item) {
    {
      GpuLines& g = polylines[name];
      if (g.revision != item.revision || !g.vao) {
        std::vector<const std::vector<Vec3f>*> strips;
        std::vector<const Color*> colors;
        std::vector<bool> closed;
        for (const Polyline& l : item.data->lines) {
          strips.push_back(&l.points);
          colors.push_back(&l.color);
          closed.push_back(l.closed);
        }
        upload_lines(g, strips, colors, closed, item.revision);
      }
      glLineWidth(std::max(1.0f, item.data->width_px));
      glBindVertexArray(g.vao);
      for (std::size_t s = 0; s < g.first.size(); ++s)
        glDrawArrays(g.closed[s] ? GL_LINE_LOOP : GL_LINE_STRIP, g.first[s], g.count[s]);
      glLineWidth(1.0f);
    }
  }

  void draw_points(const Scene& scene, const ViewParams& view) {
    glUseProgram(lines);
    set_matrix(lines, "u_view", view.view);
    set_matrix(lines, "u_projection", view.projection);
    glUniform1i(glGetUniformLocation(lines, "u_round"), 1);
    for (const auto& [name, item] : scene.points()) {
      if (!item.visible || !item.data) continue;
      GpuLines& g = points[name];
      const PointSet& p = *item.data;
      if (g.revision != item.revision || !g.vao) {
        // per-point colours: one strip per point keeps upload_lines simple for small sets
        if (p.colors.size() == p.positions.size() && !p.colors.empty()) {
          std::vector<std::vector<Vec3f>> singles(p.positions.size());
          std::vector<const std::vector<Vec3f>*> strips;
          std::vector<const Color*> colors;
          for (std::size_t i = 0; i < p.positions.size(); ++i) {
            singles[i] = {p.positions[i]};
            strips.push_back(&singles[i]);
            colors.push_back(&p.colors[i]);
          }
          upload_lines(g, strips, colors, std::vector<bool>(strips.size(), false), item.revision);
        } else {
          upload_lines(g, {&p.positions}, {&p.color}, {false}, item.revision);
        }
      }
      glUniform1f(glGetUniformLocation(lines, "u_point_size"), p.size_px);
      glBindVertexArray(g.vao);
      for (std::size_t s = 0; s < g.first.size(); ++s) glDrawArrays(GL_POINTS, g.first[s], g.count[s]);
    }
    glUniform1i(glGetUniformLocation(lines, "u_round"), 0);
    glBindVertexArray(0);
  }

  void draw_pens(const Scene& scene, const ViewParams& view) {
    std::vector<float> segments, dots;
    for (const auto& [name, item] : scene.pens()) {
      if (!item.visible || !item.data) continue;
      const PenGlyph& p = *item.data;
      const Vec3f end = p.tip + p.length * p.direction.normalized();
      segments.insert(segments.end(), {p.tip.x(), p.tip.y(), p.tip.z(), p.color.r, p.color.g, p.color.b, end.x(),
                                       end.y(), end.z(), p.color.r, p.color.g, p.color.b});
      dots.insert(dots.end(), {p.tip.x(), p.tip.y(), p.tip.z(), 1.0f, 1.0f, 1.0f});
    }
    if (segments.empty()) return;
    glUseProgram(lines);
    set_matrix(lines, "u_view", view.view);
    set_matrix(lines, "u_projection", view.projection);
    glLineWidth(3.0f);
    glUniform1i(glGetUniformLocation(lines, "u_round"), 0);
    draw_stream(segments, GL_LINES);
    glLineWidth(1.0f);
    glUniform1i(glGetUniformLocation(lines, "u_round"), 1);
    glUniform1f(glGetUniformLocation(lines, "u_point_size"), 8.0f);
    draw_stream(dots, GL_POINTS);
    glUniform1i(glGetUniformLocation(lines, "u_round"), 0);
  }

  void draw_frames(const Scene& scene, const ViewParams& view) {
    glDisable(GL_DEPTH_TEST);
    for (const auto& [name, item] : scene.frames()) {
      if (!item.visible || !item.data) continue;
      const FrameImage& f = *item.data;
      if (f.width < 1 || f.height < 1 || (f.channels != 1 && f.channels != 3 && f.channels != 4) ||
          f.pixels.size() < static_cast<std::size_t>(f.width) * f.height * f.channels)
        continue;  // a malformed frame is skipped, never read out of bounds
      GpuTexture& t = frames[name];
      if (t.revision != item.revision || !t.texture) {
        if (!t.texture) glGenTextures(1, &t.texture);
        glBindTexture(GL_TEXTURE_2D, t.texture);
        glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
        const GLenum format = f.channels == 1 ? GL_RED : f.channels == 3 ? GL_RGB : GL_RGBA;
        const GLint internal = f.channels == 1 ? GL_R8 : f.channels == 3 ? GL_RGB8 : GL_RGBA8;
        glTexImage2D(GL_TEXTURE_2D, 0, internal, f.width, f.height, 0, format, GL_UNSIGNED_BYTE, f.pixels.data());
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        t.revision = item.revision;
      }
      // Rectangle in NDC (the placement is in viewport fractions from the top-left).
      const float x0 = 2 * f.x - 1, x1 = 2 * (f.x + f.w) - 1;
      const float y0 = 1 - 2 * f.y, y1 = 1 - 2 * (f.y + f.h);
      const float quad[] = {x0, y0, 0, 0, x1, y0, 1, 0, x0, y1, 0, 1, x1, y1, 1, 1};
      glUseProgram(frame);
      glUniform1i(glGetUniformLocation(frame, "u_texture"), 0);
      glUniform1i(glGetUniformLocation(frame, "u_grey"), f.channels == 1);
      glActiveTexture(GL_TEXTURE0);
      glBindTexture(GL_TEXTURE_2D, t.texture);
      glBindVertexArray(stream_vao);
      glBindBuffer(GL_ARRAY_BUFFER, stream_buffer);
      glBufferData(GL_ARRAY_BUFFER, sizeof quad, quad, GL_STREAM_DRAW);
      glEnableVertexAttribArray(0);
      glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 4 * sizeof(float), nullptr);
      glEnableVertexAttribArray(1);
      glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, 4 * sizeof(float), reinterpret_cast<void*>(2 * sizeof(float)));
      glDisableVertexAttribArray(3);
      glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
      glBindVertexArray(0);
      // Markers: circles in image pixels mapped into the rectangle.
      std::vector<float> circles;
      for (const FrameMarker& mk : f.markers) {
        const int n = 24;
        for (int k = 0; k < n; ++k) {
          for (int e = 0; e < 2; ++e) {
            const double a = 2 * M_PI * (k + e) / n;
            const float u = static_cast<float>((mk.x + mk.radius * std::cos(a)) / f.width);
            const float v = static_cast<float>((mk.y + mk.radius * std::sin(a)) / f.height);
            circles.insert(circles.end(),
                           {x0 + (x1 - x0) * u, y0 + (y1 - y0) * v, 0, mk.color.r, mk.color.g, mk.color.b});
          }
        }
      }
      if (!circles.empty()) {
        glUseProgram(lines);
        set_matrix(lines, "u_view", Eigen::Matrix4d::Identity());
        set_matrix(lines, "u_projection", Eigen::Matrix4d::Identity());
        glUniform1i(glGetUniformLocation(lines, "u_round"), 0);
        glLineWidth(2.0f);
        draw_stream(circles, GL_LINES);
        glLineWidth(1.0f);
      }
    }
    (void)view;
    glEnable(GL_DEPTH_TEST);
  }
};

Renderer::Renderer() : impl_(std::make_unique<Impl>()) {}
Renderer::~Renderer() = default;

void Renderer::render(const Scene& scene, const ViewParams& view, const RenderOptions& o) {
  Impl& d = *impl_;
  drop_stale(d.meshes, scene.meshes());
  drop_stale(d.polylines, scene.polylines());
  drop_stale(d.points, scene.points());
  drop_stale(d.frames, scene.frames());
  glViewport(0, 0, view.width, view.height);
  if (o.clear) {
    glClearColor(o.background.r, o.background.g, o.background.b, 1);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  }
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);
  glDisable(GL_SCISSOR_TEST);
  glEnable(GL_PROGRAM_POINT_SIZE);
  d.draw_meshes(scene, view, o);
  d.draw_polylines(scene, view);
  d.draw_points(scene, view);
  d.draw_pens(scene, view);
  d.draw_frames(scene, view);
  glUseProgram(0);
  check_gl("Renderer::render");
}

std::optional<ScalarRange> Renderer::scalar_range(const Scene& scene, const std::string& name, const RenderOptions& o) {
  const std::optional<ScalarField> field = scalar_field(o.mode);
  if (!field) return std::nullopt;
  auto it = scene.meshes().find(name);
  if (it == scene.meshes().end() || !it->second.data) return std::nullopt;
  const MeshData& m = *it->second.data;
  if (!m.fields.count(*field)) return std::nullopt;
  if (o.fixed_range) return *o.fixed_range;
  auto g = impl_->meshes.find(name);
  // Not drawn yet at this revision: computed without uploading (and without caching).
  if (g == impl_->meshes.end() || g->second.revision != it->second.revision)
    return automatic_range(m, *field, o.range_rule);
  return impl_->range_of(g->second, m, *field, o);
}

std::optional<GpuMeshBuffers> Renderer::mesh_buffers(const std::string& name) const {
  auto it = impl_->meshes.find(name);
  if (it == impl_->meshes.end() || !it->second.vao) return std::nullopt;
  return GpuMeshBuffers{it->second.vao, it->second.vertex_buffer, it->second.triangle_buffer,
                        it->second.triangle_indices};
}

}  // namespace fires::render
