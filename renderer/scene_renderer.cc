#include "renderer/scene_renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>
#include <sstream>
#include <vector>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include <opencv2/imgproc.hpp>

#include "renderer/light_baking.h"
#include "renderer/material_textures.h"

namespace monofrontier::renderer {
namespace {

const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in vec3 a_light_front;
layout(location = 4) in vec3 a_light_back;
uniform mat4 u_cam_from_world;
// x_ndc = p.x * x/z + p.z, y_ndc = p.y * y/z + p.w (OpenCV optical frame;
// y_ndc grows downwards so that framebuffer row 0 is the image's top row).
uniform vec4 u_projection;
uniform vec2 u_depth_coeffs;  // z_clip = a * z + b, w_clip = z
uniform vec3 u_camera_position;
out vec2 v_uv;
out vec3 v_light;
void main() {
  vec4 p = u_cam_from_world * vec4(a_position, 1.0);
  v_uv = a_uv;
  // Baked light of the side the camera sees (constant over a flat face).
  v_light = dot(a_normal, u_camera_position - a_position) >= 0.0 ? a_light_front : a_light_back;
  gl_Position = vec4(u_projection.x * p.x + u_projection.z * p.z,
                     u_projection.y * p.y + u_projection.w * p.z,
                     u_depth_coeffs.x * p.z + u_depth_coeffs.y, p.z);
}
)";

const char* kFragmentShader = R"(#version 330 core
in vec2 v_uv;
in vec3 v_light;
// One packed integer target (llvmpipe's cost grows with every colour
// attachment): x = b | g << 8 | r << 16 | class << 24 (bytes B, G, R, class
// in memory), y = instance id. Depth comes from the depth buffer.
layout(location = 0) out uvec2 o_packed;
uniform sampler2D u_texture;
uniform float u_uv_scale;
uniform vec3 u_base_color;
uniform uint u_class;
uniform uint u_instance;
void main() {
  vec3 albedo = texture(u_texture, v_uv * u_uv_scale).rgb * u_base_color;
  // Display gamma 2.0 (sqrt is one instruction; pow() doubled the shader).
  uvec3 q = uvec3(sqrt(clamp(albedo * v_light, 0.0, 1.0)) * 255.0 + 0.5);
  o_packed = uvec2(q.b | (q.g << 8) | (q.r << 16) | (u_class << 24), u_instance);
}
)";

// Baked lighting (DESIGN §3.6): the lightmap gives the diffuse light; glossy
// materials add a Blinn-Phong highlight of each point light (GLOSSY). The
// glossy program is compiled for the world's number of point lights
// (NUM_LIGHTS): the loop unrolls, so each light's uniforms are loaded once
// per block of fragments instead of gathered per fragment at a loop index
// (about a third of the highlight's cost on llvmpipe; the arithmetic is the
// same operations in the same order, so the frames are the same bytes).
const char* kBakedVertexShader = R"(
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in vec2 a_luv;
uniform mat4 u_cam_from_world;
uniform vec4 u_projection;
uniform vec2 u_depth_coeffs;
out vec2 v_uv;
out vec2 v_luv;
#ifdef GLOSSY
out vec3 v_position;
out vec3 v_normal;
#endif
void main() {
  vec4 p = u_cam_from_world * vec4(a_position, 1.0);
  v_uv = a_uv;
  v_luv = a_luv;
#ifdef GLOSSY
  v_position = a_position;
  v_normal = a_normal;
#endif
  gl_Position = vec4(u_projection.x * p.x + u_projection.z * p.z,
                     u_projection.y * p.y + u_projection.w * p.z,
                     u_depth_coeffs.x * p.z + u_depth_coeffs.y, p.z);
}
)";

const char* kBakedFragmentShader = R"(
in vec2 v_uv;
in vec2 v_luv;
#ifdef GLOSSY
in vec3 v_position;
in vec3 v_normal;
uniform vec3 u_camera_position;
#if NUM_LIGHTS > 0
uniform vec4 u_light_position[NUM_LIGHTS];  // xyz, range
uniform vec3 u_light_radiance[NUM_LIGHTS];
#endif
uniform float u_specular;
uniform float u_shininess;
#endif
layout(location = 0) out uvec2 o_packed;
uniform sampler2D u_texture;
uniform sampler2D u_lightmap;
uniform float u_uv_scale;
uniform vec3 u_base_color;
uniform vec3 u_emission;
uniform uint u_class;
uniform uint u_instance;
void main() {
  vec3 albedo = texture(u_texture, v_uv * u_uv_scale).rgb * u_base_color;
  vec3 colour = albedo * (texture(u_lightmap, v_luv).rgb + u_emission);
#ifdef GLOSSY
  vec3 n = normalize(v_normal);
  vec3 view = normalize(u_camera_position - v_position);
  if (dot(n, view) < 0.0) n = -n;
  vec3 highlight = vec3(0.0);
#if NUM_LIGHTS > 0
  for (int i = 0; i < NUM_LIGHTS; ++i) {
    vec3 to_light = u_light_position[i].xyz - v_position;
    float d2 = max(dot(to_light, to_light), 1e-12);
    float r2 = d2 / (u_light_position[i].w * u_light_position[i].w);
    float window = clamp(1.0 - r2 * r2, 0.0, 1.0);
    vec3 l = to_light * inversesqrt(d2);
    float facing = step(0.0, dot(n, l));
    vec3 h = normalize(l + view);
    highlight += u_light_radiance[i] *
                 (facing * window * window / max(d2, 1.0) * pow(max(dot(n, h), 0.0), u_shininess));
  }
#endif
  // Normalised Blinn-Phong: the highlight's energy does not grow with shininess.
  colour += u_specular * (u_shininess + 8.0) / 8.0 * highlight;
#endif
  uvec3 q = uvec3(sqrt(clamp(colour, 0.0, 1.0)) * 255.0 + 0.5);
  o_packed = uvec2(q.b | (q.g << 8) | (q.r << 16) | (u_class << 24), u_instance);
}
)";
constexpr int kMaxSpecularLights = 16;

// One corner of a triangle in the baked model (non-indexed).
struct BakedVertex {
  float position[3];
  float normal[3];
  float uv[2];
  float luv[2];  // lightmap atlas coordinates
};

// A spatial chunk of a batch's triangles: a contiguous vertex range with its
// bounds, culled against the view frustum and depth-sorted on its own.
struct Chunk {
  GLint first = 0;
  GLsizei count = 0;
  Eigen::AlignedBox3f bounds;
};

struct GpuBatch {
  GLuint vao = 0, vbo = 0;
  std::vector<Chunk> chunks;
  GLuint texture = 0;
  float uv_scale = 1.0f;
  Eigen::Vector3f base_color{1, 1, 1};
  GLuint class_id = 0;
  GLuint instance_id = 0;
  bool background = false;     // floor / ceiling: drawn after everything else
  // Baked model only.
  Eigen::Vector3f emission{0, 0, 0};
  bool glossy = false;
  float specular = 0.0f, shininess = 1.0f;
};

// Groups triangles by the kChunkMetres square (in x, y) holding their
// centroid; returns the reordered vertices and fills `chunks`.
constexpr double kChunkMetres = 6.0;
template <typename Vertex>
std::vector<Vertex> ChunkTriangles(const std::vector<Vertex>& lit, std::vector<Chunk>* chunks) {
  std::map<std::pair<long, long>, std::vector<size_t>> cells;  // ordered: deterministic
  for (size_t t = 0; t + 2 < lit.size(); t += 3) {
    double cx = 0, cy = 0;
    for (size_t k = 0; k < 3; ++k) {
      cx += lit[t + k].position[0] / 3.0;
      cy += lit[t + k].position[1] / 3.0;
    }
    cells[{std::lround(std::floor(cx / kChunkMetres)), std::lround(std::floor(cy / kChunkMetres))}]
        .push_back(t);
  }
  std::vector<Vertex> out;
  out.reserve(lit.size());
  for (const auto& [cell, triangles] : cells) {
    Chunk chunk;
    chunk.first = static_cast<GLint>(out.size());
    for (size_t t : triangles) {
      for (size_t k = 0; k < 3; ++k) {
        const Vertex& v = lit[t + k];
        chunk.bounds.extend(Eigen::Vector3f(v.position[0], v.position[1], v.position[2]));
        out.push_back(v);
      }
    }
    chunk.count = static_cast<GLsizei>(out.size()) - chunk.first;
    chunks->push_back(chunk);
  }
  return out;
}

Result<GLuint> CompileShader(const GlApi& gl, GLenum type, const char* source) {
  const GLuint shader = gl.CreateShader(type);
  gl.ShaderSource(shader, 1, &source, nullptr);
  gl.CompileShader(shader);
  GLint ok = 0;
  gl.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096] = {0};
    gl.GetShaderInfoLog(shader, sizeof(log) - 1, nullptr, log);
    gl.DeleteShader(shader);
    return Error{std::string("renderer: shader compilation failed: ") + log};
  }
  return shader;
}

}  // namespace

const char* LightingChoiceName(LightingChoice choice) {
  switch (choice) {
    case LightingChoice::kWorld: return "world";
    case LightingChoice::kVertex: return "vertex";
    case LightingChoice::kBaked: return "baked";
  }
  return "?";
}

Result<LightingChoice> ParseLightingChoice(const std::string& text) {
  for (const LightingChoice c :
       {LightingChoice::kWorld, LightingChoice::kVertex, LightingChoice::kBaked}) {
    if (text == LightingChoiceName(c)) return c;
  }
  return Error{"lighting: must be one of world, vertex, baked, got '" + text + "'"};
}

Status RendererOptions::Check() const {
  MF_RETURN_IF_ERROR(camera.Check());
  MF_RETURN_IF_ERROR(bake.Check());
  return OptionCheck("renderer")
      .InRange("texture_size", texture_size, 4, 4096)
      .That(near_m > 0.0 && far_m > near_m, "near_m, far_m", "0 < near_m < far_m",
            FormatOptionValue(near_m) + ", " + FormatOptionValue(far_m))
      .Ge("light_cell_m", light_cell_m, 0.05, "m")
      .InRange("distortion_supersample", distortion_supersample, 1, 4)
      .Ge("max_virtual_scale", max_virtual_scale, 1)
      .AtLeast("max_triangles", max_triangles, 1);
}

struct SceneRenderer::Impl {
  GlContext* context = nullptr;
  const GlApi* gl = nullptr;
  GLuint program = 0;
  GLuint fbo = 0;
  GLuint renderbuffers[2] = {0, 0};  // packed colour/class/instance, depth
  // Pixel-pack buffers the two targets are read into; mapping them lets the
  // unpacking loop read llvmpipe's copy directly (one copy fewer, and no
  // per-frame allocation inside glReadPixels).
  GLuint pack_buffers[2] = {0, 0};
  std::vector<GpuBatch> batches;
  struct Draw {
    float distance;
    int batch;
    int chunk;
    bool operator<(const Draw& o) const {
      return std::tie(distance, batch, chunk) < std::tie(o.distance, o.batch, o.chunk);
    }
  };
  std::vector<Draw> draw_order;  // per frame
  std::vector<float> light_position, light_radiance;  // baked: point lights for highlights
  std::vector<GLuint> textures;
  // Baked model: its two programs (plain, glossy) and the lightmap.
  bool baked = false;
  LightmapLoad lightmap;
  GLuint baked_programs[2] = {0, 0};
  GLuint lightmap_texture = 0;
  struct BakedLocations {
    GLint cam_from_world, projection, depth_coeffs, texture, lightmap, uv_scale, base_color,
        emission, class_id, instance_id, camera_position, specular, shininess;
  } baked_loc[2]{};

  // Virtual pinhole camera actually rendered (== the real one without
  // distortion).
  CameraIntrinsics render_camera;
  bool resample = false;
  cv::Mat map_nearest;             // CV_16SC2, rounded virtual pixel per pixel
  cv::Mat map_fixed, map_interp;   // fixed-point maps for bilinear rgb
  RenderBuffers virtual_buffers;

  struct {
    GLint cam_from_world, projection, depth_coeffs, texture, uv_scale, base_color, class_id,
        instance_id, camera_position;
  } loc{};

  ~Impl() {
    if (gl == nullptr) return;
    for (const GpuBatch& b : batches) {
      gl->DeleteBuffers(1, &b.vbo);
      gl->DeleteVertexArrays(1, &b.vao);
    }
    if (!textures.empty()) gl->DeleteTextures(static_cast<GLsizei>(textures.size()), textures.data());
    gl->DeleteRenderbuffers(2, renderbuffers);
    gl->DeleteBuffers(2, pack_buffers);
    gl->DeleteFramebuffers(1, &fbo);
    gl->DeleteProgram(program);
    for (const GLuint p : baked_programs) {
      if (p != 0) gl->DeleteProgram(p);
    }
    if (lightmap_texture != 0) gl->DeleteTextures(1, &lightmap_texture);
  }

  Result<GLuint> LinkProgram(const char* vertex, const char* fragment) {
    MF_ASSIGN_OR_RETURN(auto vs, CompileShader(*gl, GL_VERTEX_SHADER, vertex));
    MF_ASSIGN_OR_RETURN(auto fs, CompileShader(*gl, GL_FRAGMENT_SHADER, fragment));
    const GLuint p = gl->CreateProgram();
    gl->AttachShader(p, vs);
    gl->AttachShader(p, fs);
    gl->LinkProgram(p);
    gl->DeleteShader(vs);
    gl->DeleteShader(fs);
    GLint ok = 0;
    gl->GetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
      char log[4096] = {0};
      gl->GetProgramInfoLog(p, sizeof(log) - 1, nullptr, log);
      gl->DeleteProgram(p);
      return Error{std::string("renderer: shader link failed: ") + log};
    }
    return p;
  }

  // The plain and the glossy program; the glossy one for the point lights
  // in light_position / light_radiance, which it keeps as uniforms set here.
  Status BuildBakedPrograms() {
    const GLsizei lights = static_cast<GLsizei>(light_position.size() / 4);
    for (int glossy = 0; glossy < 2; ++glossy) {
      const std::string header = std::string("#version 330 core\n") +
                                 (glossy ? "#define GLOSSY 1\n" : "") + "#define NUM_LIGHTS " +
                                 std::to_string(lights) + "\n";
      const std::string vs = header + kBakedVertexShader, fs = header + kBakedFragmentShader;
      MF_ASSIGN_OR_RETURN(baked_programs[glossy], LinkProgram(vs.c_str(), fs.c_str()));
      const GLuint p = baked_programs[glossy];
      auto u = [&](const char* name) { return gl->GetUniformLocation(p, name); };
      BakedLocations& l = baked_loc[glossy];
      l.cam_from_world = u("u_cam_from_world");
      l.projection = u("u_projection");
      l.depth_coeffs = u("u_depth_coeffs");
      l.texture = u("u_texture");
      l.lightmap = u("u_lightmap");
      l.uv_scale = u("u_uv_scale");
      l.base_color = u("u_base_color");
      l.emission = u("u_emission");
      l.class_id = u("u_class");
      l.instance_id = u("u_instance");
      l.camera_position = u("u_camera_position");
      l.specular = u("u_specular");
      l.shininess = u("u_shininess");
      // Never change: texture units and the lights.
      gl->UseProgram(p);
      gl->Uniform1i(l.texture, 0);
      gl->Uniform1i(l.lightmap, 1);
      if (glossy && lights > 0) {
        gl->Uniform4fv(u("u_light_position"), lights, light_position.data());
        gl->Uniform3fv(u("u_light_radiance"), lights, light_radiance.data());
      }
    }
    gl->UseProgram(0);
    return Status::Ok();
  }

  Status BuildProgram() {
    MF_ASSIGN_OR_RETURN(program, LinkProgram(kVertexShader, kFragmentShader));
    auto u = [&](const char* name) { return gl->GetUniformLocation(program, name); };
    loc.cam_from_world = u("u_cam_from_world");
    loc.projection = u("u_projection");
    loc.depth_coeffs = u("u_depth_coeffs");
    loc.texture = u("u_texture");
    loc.uv_scale = u("u_uv_scale");
    loc.base_color = u("u_base_color");
    loc.class_id = u("u_class");
    loc.instance_id = u("u_instance");
    loc.camera_position = u("u_camera_position");
    gl->UseProgram(program);
    gl->Uniform1i(loc.texture, 0);  // never changes
    gl->UseProgram(0);
    return Status::Ok();
  }

  Status BuildFramebuffer() {
    const int w = render_camera.width, h = render_camera.height;
    gl->GenFramebuffers(1, &fbo);
    gl->BindFramebuffer(GL_FRAMEBUFFER, fbo);
    gl->GenRenderbuffers(2, renderbuffers);
    gl->BindRenderbuffer(GL_RENDERBUFFER, renderbuffers[0]);
    gl->RenderbufferStorage(GL_RENDERBUFFER, GL_RG32UI, w, h);
    gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                                renderbuffers[0]);
    gl->BindRenderbuffer(GL_RENDERBUFFER, renderbuffers[1]);
    gl->RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, w, h);
    gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER,
                                renderbuffers[1]);
    const GLenum draw[1] = {GL_COLOR_ATTACHMENT0};
    gl->DrawBuffers(1, draw);
    gl->ReadBuffer(GL_COLOR_ATTACHMENT0);
    gl->GenBuffers(2, pack_buffers);
    gl->BindBuffer(GL_PIXEL_PACK_BUFFER, pack_buffers[0]);
    gl->BufferData(GL_PIXEL_PACK_BUFFER, static_cast<GLsizeiptr>(w) * h * 8, nullptr,
                   GL_STREAM_READ);
    gl->BindBuffer(GL_PIXEL_PACK_BUFFER, pack_buffers[1]);
    gl->BufferData(GL_PIXEL_PACK_BUFFER, static_cast<GLsizeiptr>(w) * h * 4, nullptr,
                   GL_STREAM_READ);
    gl->BindBuffer(GL_PIXEL_PACK_BUFFER, 0);
    const GLenum status = gl->CheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      std::ostringstream s;
      s << "renderer: framebuffer incomplete (status 0x" << std::hex << status << ")";
      return Error{s.str()};
    }
    return Status::Ok();
  }

  Result<GLuint> UploadTexture(const worlds::Material& material, uint64_t seed, int size) {
    MF_ASSIGN_OR_RETURN(auto image, MakeMaterialTexture(material, seed, size));
    GLuint tex = 0;
    gl->GenTextures(1, &tex);
    textures.push_back(tex);
    gl->BindTexture(GL_TEXTURE_2D, tex);
    // glTexImage2D reads rows * cols * 3 bytes, rows packed (alignment 1).
    MF_CHECK(image.type() == CV_8UC3 && image.isContinuous());
    gl->PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl->TexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, image.cols, image.rows, 0, GL_RGB, GL_UNSIGNED_BYTE,
                   image.data);
    gl->GenerateMipmap(GL_TEXTURE_2D);
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_NEAREST);
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    const bool outdoor = material.kind == worlds::Material::Kind::kOutdoor;
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, outdoor ? GL_CLAMP_TO_EDGE : GL_REPEAT);
    return tex;
  }

  // The material, texture and ids of batch `b`: what both lighting models
  // draw it with.
  Result<GpuBatch> BatchBase(const worlds::World& world, const worlds::MeshBatch& b,
                             const RendererOptions& options,
                             std::map<std::string, GLuint>* texture_of) {
    GpuBatch g;
    const worlds::Material& material = world.MaterialOrDefault(b.material);
    auto it = texture_of->find(b.material);
    if (it == texture_of->end()) {
      MF_ASSIGN_OR_RETURN(auto tex, UploadTexture(material, options.seed, options.texture_size));
      it = texture_of->emplace(b.material, tex).first;
    }
    g.texture = it->second;
    g.uv_scale = b.uv_in_metres ? static_cast<float>(1.0 / TextureRepeatMetres(material)) : 1.0f;
    g.base_color = b.base_color;
    g.class_id = static_cast<GLuint>(b.class_id);
    g.instance_id = b.instance_id;
    g.background = b.class_id == worlds::ClassId::kFloor || b.class_id == worlds::ClassId::kCeiling;
    return g;
  }

  struct Attribute {
    GLuint location;
    GLint size;  // floats
    size_t offset;
  };
  // `vertices` into a new VAO/VBO of `g`, one float attribute per entry.
  template <typename Vertex>
  void UploadVertices(const std::vector<Vertex>& vertices,
                      std::initializer_list<Attribute> attributes, GpuBatch* g) {
    gl->GenVertexArrays(1, &g->vao);
    gl->BindVertexArray(g->vao);
    gl->GenBuffers(1, &g->vbo);
    gl->BindBuffer(GL_ARRAY_BUFFER, g->vbo);
    gl->BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(Vertex)),
                   vertices.data(), GL_STATIC_DRAW);
    for (const Attribute& a : attributes) {
      gl->EnableVertexAttribArray(a.location);
      gl->VertexAttribPointer(a.location, a.size, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                              reinterpret_cast<void*>(a.offset));
    }
  }

  Status UploadLightmap(const Lightmap& lightmap) {
    gl->GenTextures(1, &lightmap_texture);
    gl->BindTexture(GL_TEXTURE_2D, lightmap_texture);
    // glTexImage2D reads width * height RGB floats; a row (12 * width
    // bytes) needs no padding at alignment 4.
    MF_CHECK(lightmap.texels.size() ==
             static_cast<size_t>(lightmap.layout.width) * lightmap.layout.height * 3);
    gl->PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    gl->TexImage2D(GL_TEXTURE_2D, 0, GL_RGB16F, lightmap.layout.width, lightmap.layout.height, 0,
                   GL_RGB, GL_FLOAT, lightmap.texels.data());
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    return Status::Ok();
  }

  // The baked model: original triangles (no light tessellation), each corner
  // with its lightmap coordinates.
  Status UploadBakedMesh(const worlds::World& world, const worlds::SceneMesh& mesh,
                         const RendererOptions& options) {
    MF_ASSIGN_OR_RETURN(lightmap, LoadOrBakeLightmap(world, mesh, options.bake,
                                                     options.lightmap_cache_dir));
    MF_RETURN_IF_ERROR(UploadLightmap(lightmap.lightmap));
    std::map<std::string, GLuint> texture_of;
    for (size_t bi = 0; bi < mesh.batches.size(); ++bi) {
      const worlds::MeshBatch& b = mesh.batches[bi];
      if (b.indices.empty()) continue;
      MF_ASSIGN_OR_RETURN(GpuBatch g, BatchBase(world, b, options, &texture_of));
      const worlds::Material& material = world.MaterialOrDefault(b.material);
      g.emission = material.emission.cast<float>() + b.emission;
      g.glossy = material.specular > 0;
      g.specular = static_cast<float>(material.specular);
      g.shininess = static_cast<float>(material.shininess);
      const std::vector<float>& luv = lightmap.lightmap.layout.corner_uv[bi];
      std::vector<BakedVertex> corners;
      corners.reserve(b.indices.size());
      for (size_t k = 0; k + 2 < b.indices.size(); k += 3) {
        for (size_t c = 0; c < 3; ++c) {
          const worlds::MeshVertex& m = b.vertices[b.indices[k + c]];
          BakedVertex v{};
          std::copy(m.position, m.position + 3, v.position);
          std::copy(m.normal, m.normal + 3, v.normal);
          std::copy(m.uv, m.uv + 2, v.uv);
          v.luv[0] = luv[2 * (k + c)];
          v.luv[1] = luv[2 * (k + c) + 1];
          corners.push_back(v);
        }
      }
      const std::vector<BakedVertex> chunked = ChunkTriangles(corners, &g.chunks);
      if (chunked.empty()) continue;
      UploadVertices(chunked,
                     {{0, 3, offsetof(BakedVertex, position)},
                      {1, 3, offsetof(BakedVertex, normal)},
                      {2, 2, offsetof(BakedVertex, uv)},
                      {3, 2, offsetof(BakedVertex, luv)}},
                     &g);
      batches.push_back(g);
    }
    gl->BindVertexArray(0);
    return Status::Ok();
  }

  Status UploadMesh(const worlds::World& world, const worlds::SceneMesh& mesh,
                    const RendererOptions& options) {
    double estimate = 0.0;
    for (const worlds::MeshBatch& b : mesh.batches) {
      estimate += TessellatedTrianglesEstimate(b, options.light_cell_m);
    }
    if (!(estimate <= static_cast<double>(options.max_triangles))) {
      return Error{"world '" + world.name + "': about " + FormatOptionValue(estimate) +
                   " triangles after light tessellation, more than renderer.max_triangles (" +
                   std::to_string(options.max_triangles) +
                   "): make the world smaller or raise renderer.light_cell_m"};
    }
    std::map<std::string, GLuint> texture_of;
    for (const worlds::MeshBatch& b : mesh.batches) {
      if (b.indices.empty()) continue;
      MF_ASSIGN_OR_RETURN(GpuBatch g, BatchBase(world, b, options, &texture_of));
      const std::vector<LitVertex> lit =
          ChunkTriangles(TessellateAndLight(b, world.lighting, options.light_cell_m), &g.chunks);
      if (lit.empty()) continue;
      UploadVertices(lit,
                     {{0, 3, offsetof(LitVertex, position)},
                      {1, 3, offsetof(LitVertex, normal)},
                      {2, 2, offsetof(LitVertex, uv)},
                      {3, 3, offsetof(LitVertex, light_front)},
                      {4, 3, offsetof(LitVertex, light_back)}},
                     &g);
      batches.push_back(g);
    }
    gl->BindVertexArray(0);
    return Status::Ok();
  }

  // Chooses the virtual pinhole camera covering every distorted pixel's ray
  // and builds the per-pixel resampling maps.
  Status PrepareDistortion(const RendererOptions& options) {
    const CameraIntrinsics& cam = options.camera;
    render_camera = cam;
    render_camera.distortion = Distortion{};
    resample = !cam.distortion.IsZero();
    if (!resample) return Status::Ok();
    cv::Mat ux(cam.height, cam.width, CV_64FC1), uy(cam.height, cam.width, CV_64FC1);
    double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9;
    for (int v = 0; v < cam.height; ++v) {
      for (int u = 0; u < cam.width; ++u) {
        const Eigen::Vector2d distorted((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy);
        Eigen::Vector2d undistorted;
        if (!cam.distortion.Undistort(distorted, &undistorted)) {
          std::ostringstream s;
          s << "camera distortion: the Brown model cannot be inverted at pixel (" << u << ", " << v
            << "); the coefficients are too extreme for this image size";
          return Error{s.str()};
        }
        ux.at<double>(v, u) = undistorted.x();
        uy.at<double>(v, u) = undistorted.y();
        min_x = std::min(min_x, undistorted.x());
        max_x = std::max(max_x, undistorted.x());
        min_y = std::min(min_y, undistorted.y());
        max_y = std::max(max_y, undistorted.y());
      }
    }
    // `distortion_supersample` virtual pixels per real pixel at the centre,
    // one pixel of margin for bilinear sampling.
    const double ss = options.distortion_supersample;
    render_camera.fx = cam.fx * ss;
    render_camera.fy = cam.fy * ss;
    const double left = render_camera.fx * -min_x + 1.0, right = render_camera.fx * max_x + 1.0;
    const double top = render_camera.fy * -min_y + 1.0, bottom = render_camera.fy * max_y + 1.0;
    const int w = static_cast<int>(std::ceil(std::max(left, 0.0) + std::max(right, 0.0))) + 1;
    const int h = static_cast<int>(std::ceil(std::max(top, 0.0) + std::max(bottom, 0.0))) + 1;
    if (w > cam.width * ss * options.max_virtual_scale ||
        h > cam.height * ss * options.max_virtual_scale) {
      std::ostringstream s;
      s << "camera distortion: covering the distorted field of view needs a " << w << "x" << h
        << " virtual image, more than max_virtual_scale " << options.max_virtual_scale
        << " times the (supersampled) image size";
      return Error{s.str()};
    }
    render_camera.width = w;
    render_camera.height = h;
    render_camera.cx = std::ceil(std::max(left, 0.0));
    render_camera.cy = std::ceil(std::max(top, 0.0));
    cv::Mat map_x(cam.height, cam.width, CV_32FC1), map_y(cam.height, cam.width, CV_32FC1);
    for (int v = 0; v < cam.height; ++v) {
      for (int u = 0; u < cam.width; ++u) {
        map_x.at<float>(v, u) =
            static_cast<float>(render_camera.fx * ux.at<double>(v, u) + render_camera.cx);
        map_y.at<float>(v, u) =
            static_cast<float>(render_camera.fy * uy.at<double>(v, u) + render_camera.cy);
      }
    }
    cv::convertMaps(map_x, map_y, map_fixed, map_interp, CV_16SC2);
    // Nearest neighbour with explicit rounding (remap's own float-map
    // nearest mode is biased by up to half a pixel).
    map_nearest.create(cam.height, cam.width, CV_16SC2);
    for (int v = 0; v < cam.height; ++v) {
      for (int u = 0; u < cam.width; ++u) {
        map_nearest.at<cv::Vec2s>(v, u) =
            cv::Vec2s(static_cast<short>(std::lround(map_x.at<float>(v, u))),
                      static_cast<short>(std::lround(map_y.at<float>(v, u))));
      }
    }
    return Status::Ok();
  }

  // Reads rows [row_begin, row_end) of the targets into `out` (allocated
  // full size; other rows are left as they were).
  void ReadBack(double near_m, double far_m, int row_begin, int row_end, RenderBuffers* out) {
    const int w = render_camera.width, h = render_camera.height;
    const int rows = row_end - row_begin;
    out->rgb.create(h, w, CV_8UC3);
    out->depth.create(h, w, CV_32FC1);
    out->class_mask.create(h, w, CV_8UC1);
    out->instance.create(h, w, CV_16UC1);
    gl->PixelStorei(GL_PACK_ALIGNMENT, 4);
    gl->BindBuffer(GL_PIXEL_PACK_BUFFER, pack_buffers[0]);
    gl->ReadPixels(0, row_begin, w, rows, GL_RG_INTEGER, GL_UNSIGNED_INT, nullptr);
    gl->BindBuffer(GL_PIXEL_PACK_BUFFER, pack_buffers[1]);
    gl->ReadPixels(0, row_begin, w, rows, GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
    const auto* depth_data = static_cast<const float*>(
        gl->MapBufferRange(GL_PIXEL_PACK_BUFFER, 0, static_cast<GLsizeiptr>(w) * rows * 4,
                           GL_MAP_READ_BIT));
    gl->BindBuffer(GL_PIXEL_PACK_BUFFER, pack_buffers[0]);
    const auto* packed_data = static_cast<const uint32_t*>(
        gl->MapBufferRange(GL_PIXEL_PACK_BUFFER, 0, static_cast<GLsizeiptr>(w) * rows * 8,
                           GL_MAP_READ_BIT));
    MF_CHECK(depth_data != nullptr && packed_data != nullptr);
    // Window depth d in [0, 1] back to camera z: z = 2fn / ((f + n) - (2d - 1)(f - n)).
    const float two_fn = static_cast<float>(2.0 * far_m * near_m);
    const float f_plus_n = static_cast<float>(far_m + near_m);
    const float f_minus_n = static_cast<float>(far_m - near_m);
    for (int r = row_begin; r < row_end; ++r) {
      const uint32_t* p = packed_data + static_cast<size_t>(r - row_begin) * w * 2;
      const float* d = depth_data + static_cast<size_t>(r - row_begin) * w;
      uint8_t* rgb = out->rgb.ptr<uint8_t>(r);
      uint8_t* cls = out->class_mask.ptr<uint8_t>(r);
      uint16_t* inst = out->instance.ptr<uint16_t>(r);
      float* depth = out->depth.ptr<float>(r);
      for (int c = 0; c < w; ++c) {
        const uint32_t colour = p[2 * c];
        rgb[3 * c + 0] = static_cast<uint8_t>(colour);
        rgb[3 * c + 1] = static_cast<uint8_t>(colour >> 8);
        rgb[3 * c + 2] = static_cast<uint8_t>(colour >> 16);
        cls[c] = static_cast<uint8_t>(colour >> 24);
        inst[c] = static_cast<uint16_t>(p[2 * c + 1]);
      }
      // Four pixels at a time: the same IEEE operations per pixel (so the
      // same bits) as the scalar tail; the scalar division was a third of
      // this loop's time.
      int c = 0;
#ifdef __SSE2__
      const __m128 v_two_fn = _mm_set1_ps(two_fn), v_f_plus_n = _mm_set1_ps(f_plus_n);
      const __m128 v_f_minus_n = _mm_set1_ps(f_minus_n), v_one = _mm_set1_ps(1.0f);
      const __m128 v_two = _mm_set1_ps(2.0f);
      for (; c + 4 <= w; c += 4) {
        const __m128 dv = _mm_loadu_ps(d + c);
        const __m128 t = _mm_mul_ps(_mm_sub_ps(_mm_mul_ps(v_two, dv), v_one), v_f_minus_n);
        const __m128 z = _mm_div_ps(v_two_fn, _mm_sub_ps(v_f_plus_n, t));
        _mm_storeu_ps(depth + c, _mm_andnot_ps(_mm_cmpge_ps(dv, v_one), z));
      }
#endif
      for (; c < w; ++c) {
        depth[c] = d[c] >= 1.0f ? 0.0f : two_fn / (f_plus_n - (2.0f * d[c] - 1.0f) * f_minus_n);
      }
    }
    gl->UnmapBuffer(GL_PIXEL_PACK_BUFFER);
    gl->BindBuffer(GL_PIXEL_PACK_BUFFER, pack_buffers[1]);
    gl->UnmapBuffer(GL_PIXEL_PACK_BUFFER);
    gl->BindBuffer(GL_PIXEL_PACK_BUFFER, 0);
  }
};

SceneRenderer::SceneRenderer(std::unique_ptr<Impl> impl, const RendererOptions& options)
    : impl_(std::move(impl)), options_(options) {}

bool SceneRenderer::baked() const { return impl_->baked; }
const LightmapLoad& SceneRenderer::lightmap() const { return impl_->lightmap; }

SceneRenderer::~SceneRenderer() {
  if (impl_ && impl_->context) (void)impl_->context->MakeCurrent();
}

Result<std::unique_ptr<SceneRenderer>> SceneRenderer::Create(GlContext* context,
                                                             const worlds::World& world,
                                                             const worlds::SceneMesh& mesh,
                                                             const RendererOptions& options) {
  MF_RETURN_IF_ERROR(options.Check());
  MF_CHECK(context != nullptr);
  MF_RETURN_IF_ERROR(context->MakeCurrent());
  auto impl = std::make_unique<Impl>();
  impl->context = context;
  impl->gl = &context->gl();
  MF_RETURN_IF_ERROR(impl->PrepareDistortion(options));
  MF_RETURN_IF_ERROR(impl->BuildFramebuffer());
  impl->baked = options.lighting == LightingChoice::kBaked ||
                (options.lighting == LightingChoice::kWorld &&
                 world.lighting.model == worlds::Lighting::Model::kBaked);
  if (impl->baked) {
    for (const worlds::Light& l : world.lighting.lights) {
      if (l.type != worlds::Light::Type::kPoint ||
          static_cast<int>(impl->light_position.size()) == 4 * kMaxSpecularLights) {
        continue;
      }
      for (int k = 0; k < 3; ++k) impl->light_position.push_back(static_cast<float>(l.position[k]));
      impl->light_position.push_back(static_cast<float>(l.range));
      for (int k = 0; k < 3; ++k) {
        impl->light_radiance.push_back(static_cast<float>(l.color[k] * l.intensity));
      }
    }
    MF_RETURN_IF_ERROR(impl->BuildBakedPrograms());
    MF_RETURN_IF_ERROR(impl->UploadBakedMesh(world, mesh, options));
  } else {
    MF_RETURN_IF_ERROR(impl->BuildProgram());
    MF_RETURN_IF_ERROR(impl->UploadMesh(world, mesh, options));
  }
  if (const GLenum e = impl->gl->GetError(); e != GL_NO_ERROR) {
    return Error{"renderer: OpenGL error " + std::to_string(e) + " while uploading the scene"};
  }
  return std::unique_ptr<SceneRenderer>(new SceneRenderer(std::move(impl), options));
}

Status SceneRenderer::Render(const Eigen::Isometry3d& world_from_camera, RenderBuffers* out) {
  return RenderRows(world_from_camera, 0, options_.camera.height, out);
}

Status SceneRenderer::RenderRows(const Eigen::Isometry3d& world_from_camera, int row_begin,
                                 int row_end, RenderBuffers* out) {
  MF_CHECK(out != nullptr);
  MF_CHECK(0 <= row_begin && row_begin < row_end && row_end <= options_.camera.height);
  Impl& s = *impl_;
  // Through distortion an image row maps to a curve of virtual rows: draw
  // everything.
  if (s.resample) {
    row_begin = 0;
    row_end = options_.camera.height;
  }
  const bool band = row_begin > 0 || row_end < options_.camera.height;
  const GlApi& gl = *s.gl;
  const CameraIntrinsics& cam = s.render_camera;

  gl.BindFramebuffer(GL_FRAMEBUFFER, s.fbo);
  gl.Viewport(0, 0, cam.width, cam.height);
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_LESS);
  gl.Disable(GL_CULL_FACE);
  const GLuint background[4] = {0, 0, 0, 0};  // black, class none, instance 0
  const GLfloat far_depth = 1.0f;
  // Framebuffer row y is image row y (the projection flips y).
  if (band) {
    gl.Enable(GL_SCISSOR_TEST);
    gl.Scissor(0, row_begin, cam.width, row_end - row_begin);
  } else {
    gl.Disable(GL_SCISSOR_TEST);
  }
  gl.ClearBufferuiv(GL_COLOR, 0, background);
  gl.ClearBufferfv(GL_DEPTH, 0, &far_depth);

  const Eigen::Matrix4f cam_from_world = world_from_camera.inverse().matrix().cast<float>();
  const double n = options_.near_m, f = options_.far_m;
  const Eigen::Vector3f eye = world_from_camera.translation().cast<float>();
  // The per-frame uniforms of a program (its locations in `l`).
  const auto frame_uniforms = [&](GLint l_cam, GLint l_projection, GLint l_depth, GLint l_eye) {
    gl.UniformMatrix4fv(l_cam, 1, GL_FALSE, cam_from_world.data());
    gl.Uniform4f(l_projection, static_cast<float>(2.0 * cam.fx / cam.width),
                 static_cast<float>(2.0 * cam.fy / cam.height),
                 static_cast<float>(2.0 * (cam.cx + 0.5) / cam.width - 1.0),
                 static_cast<float>(2.0 * (cam.cy + 0.5) / cam.height - 1.0));
    gl.Uniform2f(l_depth, static_cast<float>((f + n) / (f - n)),
                 static_cast<float>(-2.0 * f * n / (f - n)));
    gl.Uniform3f(l_eye, eye.x(), eye.y(), eye.z());
  };
  if (!s.baked) {
    gl.UseProgram(s.program);
    frame_uniforms(s.loc.cam_from_world, s.loc.projection, s.loc.depth_coeffs,
                   s.loc.camera_position);
  } else {
    for (int glossy = 1; glossy >= 0; --glossy) {  // ends with the plain program in use
      const Impl::BakedLocations& l = s.baked_loc[glossy];
      gl.UseProgram(s.baked_programs[glossy]);
      frame_uniforms(l.cam_from_world, l.projection, l.depth_coeffs, l.camera_position);
    }
    gl.ActiveTexture(GL_TEXTURE1);
    gl.BindTexture(GL_TEXTURE_2D, s.lightmap_texture);
  }
  gl.ActiveTexture(GL_TEXTURE0);
  // Chunks outside the view frustum are skipped; the rest are drawn front
  // to back, floor and ceiling last: llvmpipe tests depth before shading,
  // so occluded fragments of far rooms are never shaded.
  const Eigen::Isometry3f cam_from_world_f = world_from_camera.inverse().cast<float>();
  const float left = static_cast<float>(-(cam.cx + 0.5) / cam.fx);
  const float right = static_cast<float>((cam.width - cam.cx - 0.5) / cam.fx);
  // Rows [row_begin, row_end) only (the whole image unless a band).
  const int frustum_end = s.resample ? cam.height : row_end;
  const float top = static_cast<float>((row_begin - 0.5 - cam.cy) / cam.fy);
  const float bottom = static_cast<float>((frustum_end - 0.5 - cam.cy) / cam.fy);
  auto visible = [&](const Eigen::AlignedBox3f& box) {
    // Outside if all 8 corners lie beyond one frustum plane.
    int out_near = 0, out_left = 0, out_right = 0, out_top = 0, out_bottom = 0;
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3f p =
          cam_from_world_f * box.corner(static_cast<Eigen::AlignedBox3f::CornerType>(i));
      out_near += p.z() < static_cast<float>(options_.near_m);
      out_left += p.x() < left * p.z();
      out_right += p.x() > right * p.z();
      out_top += p.y() < top * p.z();
      out_bottom += p.y() > bottom * p.z();
    }
    return out_near < 8 && out_left < 8 && out_right < 8 && out_top < 8 && out_bottom < 8;
  };
  s.draw_order.clear();
  for (size_t i = 0; i < s.batches.size(); ++i) {
    const GpuBatch& b = s.batches[i];
    for (size_t c = 0; c < b.chunks.size(); ++c) {
      const Eigen::AlignedBox3f& box = b.chunks[c].bounds;
      if (!visible(box)) continue;
      const float d = b.background ? std::numeric_limits<float>::max() : box.exteriorDistance(eye);
      s.draw_order.push_back({d, static_cast<int>(i), static_cast<int>(c)});
    }
  }
  std::sort(s.draw_order.begin(), s.draw_order.end());
  GLuint bound = 0;
  int last_batch = -1;
  int program_glossy = 0;
  for (const Impl::Draw& draw : s.draw_order) {
    const GpuBatch& b = s.batches[draw.batch];
    const Chunk& chunk = b.chunks[draw.chunk];
    if (draw.batch == last_batch) {
      gl.DrawArrays(GL_TRIANGLES, chunk.first, chunk.count);
      continue;
    }
    last_batch = draw.batch;
    if (b.texture != bound) {
      gl.BindTexture(GL_TEXTURE_2D, b.texture);
      bound = b.texture;
    }
    if (s.baked) {
      if (static_cast<int>(b.glossy) != program_glossy) {
        program_glossy = b.glossy;
        gl.UseProgram(s.baked_programs[program_glossy]);
      }
      const Impl::BakedLocations& l = s.baked_loc[program_glossy];
      gl.Uniform1f(l.uv_scale, b.uv_scale);
      gl.Uniform3f(l.base_color, b.base_color.x(), b.base_color.y(), b.base_color.z());
      gl.Uniform3f(l.emission, b.emission.x(), b.emission.y(), b.emission.z());
      gl.Uniform1ui(l.class_id, b.class_id);
      gl.Uniform1ui(l.instance_id, b.instance_id);
      if (b.glossy) {
        gl.Uniform1f(l.specular, b.specular);
        gl.Uniform1f(l.shininess, b.shininess);
      }
      gl.BindVertexArray(b.vao);
      gl.DrawArrays(GL_TRIANGLES, chunk.first, chunk.count);
      continue;
    }
    gl.Uniform1f(s.loc.uv_scale, b.uv_scale);
    gl.Uniform3f(s.loc.base_color, b.base_color.x(), b.base_color.y(), b.base_color.z());
    gl.Uniform1ui(s.loc.class_id, b.class_id);
    gl.Uniform1ui(s.loc.instance_id, b.instance_id);
    gl.BindVertexArray(b.vao);
    gl.DrawArrays(GL_TRIANGLES, chunk.first, chunk.count);
  }
  gl.BindVertexArray(0);

  if (!s.resample) {
    s.ReadBack(options_.near_m, options_.far_m, row_begin, row_end, out);
  } else {
    s.ReadBack(options_.near_m, options_.far_m, 0, cam.height, &s.virtual_buffers);
    const RenderBuffers& v = s.virtual_buffers;
    cv::remap(v.rgb, out->rgb, s.map_fixed, s.map_interp, cv::INTER_LINEAR,
              cv::BORDER_CONSTANT);
    cv::remap(v.depth, out->depth, s.map_nearest, cv::noArray(), cv::INTER_NEAREST, cv::BORDER_CONSTANT);
    cv::remap(v.class_mask, out->class_mask, s.map_nearest, cv::noArray(), cv::INTER_NEAREST,
              cv::BORDER_CONSTANT);
    cv::remap(v.instance, out->instance, s.map_nearest, cv::noArray(), cv::INTER_NEAREST,
              cv::BORDER_CONSTANT);
  }
  if (const GLenum e = gl.GetError(); e != GL_NO_ERROR) {
    return Error{"renderer: OpenGL error " + std::to_string(e) + " while rendering"};
  }
  return Status::Ok();
}

}  // namespace monofrontier::renderer
