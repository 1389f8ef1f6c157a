#include "renderer/scene_renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "renderer/material_textures.h"

namespace monofrontier::renderer {
namespace {

constexpr int kMaxLights = 8;

const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
uniform mat4 u_cam_from_world;
// x_ndc = p.x * x/z + p.z, y_ndc = p.y * y/z + p.w (OpenCV optical frame;
// y_ndc grows downwards so that framebuffer row 0 is the image's top row).
uniform vec4 u_projection;
uniform vec2 u_depth_coeffs;  // z_clip = a * z + b, w_clip = z
out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;
void main() {
  vec4 p = u_cam_from_world * vec4(a_position, 1.0);
  v_world = a_position;
  v_normal = a_normal;
  v_uv = a_uv;
  gl_Position = vec4(u_projection.x * p.x + u_projection.z * p.z,
                     u_projection.y * p.y + u_projection.w * p.z,
                     u_depth_coeffs.x * p.z + u_depth_coeffs.y, p.z);
}
)";

const char* kFragmentShader = R"(#version 330 core
in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;
// One packed integer target (llvmpipe's cost grows with every colour
// attachment): x = b | g << 8 | r << 16 | class << 24 (bytes B, G, R, class
// in memory), y = instance id. Depth comes from the depth buffer.
layout(location = 0) out uvec2 o_packed;
uniform sampler2D u_texture;
uniform float u_uv_scale;
uniform vec3 u_base_color;
uniform uint u_class;
uniform uint u_instance;
uniform vec3 u_camera_position;
uniform float u_ambient;
uniform int u_num_lights;
uniform vec4 u_light_position[8];  // w = 1 point light, w = 0 directional (xyz = -direction)
uniform vec3 u_light_color[8];     // colour * intensity
uniform float u_light_range[8];    // 1 / range^2
void main() {
  vec3 albedo = texture(u_texture, v_uv * u_uv_scale).rgb * u_base_color;
  vec3 n = normalize(v_normal);
  if (dot(n, u_camera_position - v_world) < 0.0) n = -n;  // two-sided
  vec3 light = vec3(u_ambient);
  for (int i = 0; i < u_num_lights; ++i) {
    vec4 lp = u_light_position[i];
    // Point light (w = 1): direction to the light, inverse-square falloff
    // with a smooth window reaching 0 at the range. Directional (w = 0):
    // xyz is the direction towards the light, no falloff.
    vec3 l = lp.xyz - v_world * lp.w;
    float d2 = max(dot(l, l), 1e-6);
    float inv_d = inversesqrt(d2);
    float r2 = d2 * u_light_range[i];  // (d / range)^2; u_light_range = 1 / range^2
    float window = clamp(1.0 - r2 * r2, 0.0, 1.0);
    float attenuation = mix(1.0, window * window / max(d2, 0.25), lp.w);
    light += u_light_color[i] * (attenuation * max(dot(n, l) * inv_d, 0.0));
  }
  // Display gamma 2.0 (sqrt is one instruction; pow() doubled the shader).
  uvec3 q = uvec3(sqrt(clamp(albedo * light, 0.0, 1.0)) * 255.0 + 0.5);
  o_packed = uvec2(q.b | (q.g << 8) | (q.r << 16) | (u_class << 24), u_instance);
}
)";

struct GpuBatch {
  GLuint vao = 0, vbo = 0, ibo = 0;
  GLsizei index_count = 0;
  GLuint texture = 0;
  float uv_scale = 1.0f;
  Eigen::Vector3f base_color{1, 1, 1};
  GLuint class_id = 0;
  GLuint instance_id = 0;
  Eigen::AlignedBox3f bounds;  // world frame
  bool background = false;     // floor / ceiling: drawn after everything else
};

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

Status RendererOptions::Check() const {
  MF_RETURN_IF_ERROR(camera.Check());
  std::ostringstream err;
  if (texture_size < 4 || texture_size > 4096) {
    err << "renderer texture_size: must be within 4..4096, got " << texture_size;
  } else if (!(near_m > 0.0) || !(far_m > near_m)) {
    err << "renderer clip planes: need 0 < near < far, got near " << near_m << ", far " << far_m;
  } else if (distortion_supersample < 1 || distortion_supersample > 4) {
    err << "renderer distortion_supersample: must be within 1..4, got " << distortion_supersample;
  } else if (!(max_virtual_scale >= 1.0)) {
    err << "renderer max_virtual_scale: must be >= 1, got " << max_virtual_scale;
  }
  if (err.tellp() > 0) return Error{err.str()};
  return Status::Ok();
}

struct SceneRenderer::Impl {
  GlContext* context = nullptr;
  const GlApi* gl = nullptr;
  GLuint program = 0;
  GLuint fbo = 0;
  GLuint renderbuffers[2] = {0, 0};  // packed colour/class/instance, depth
  cv::Mat packed;                    // CV_32SC2 read-back of the packed target
  cv::Mat window_depth;              // CV_32FC1 read-back of the depth buffer
  std::vector<GpuBatch> batches;
  std::vector<std::pair<float, int>> draw_order;  // (distance, batch), per frame
  std::vector<GLuint> textures;

  // Virtual pinhole camera actually rendered (== the real one without
  // distortion).
  CameraIntrinsics render_camera;
  bool resample = false;
  cv::Mat map_nearest;             // CV_16SC2, rounded virtual pixel per pixel
  cv::Mat map_fixed, map_interp;   // fixed-point maps for bilinear rgb
  RenderBuffers virtual_buffers;

  double ambient = 0.35;
  int num_lights = 0;
  float light_position[kMaxLights * 4] = {0};
  float light_color[kMaxLights * 3] = {0};
  float light_range[kMaxLights] = {0};

  struct {
    GLint cam_from_world, projection, depth_coeffs, texture, uv_scale, base_color, class_id,
        instance_id, camera_position, ambient, num_lights, light_position, light_color,
        light_range;
  } loc{};

  ~Impl() {
    if (gl == nullptr) return;
    for (const GpuBatch& b : batches) {
      gl->DeleteBuffers(1, &b.vbo);
      gl->DeleteBuffers(1, &b.ibo);
      gl->DeleteVertexArrays(1, &b.vao);
    }
    if (!textures.empty()) gl->DeleteTextures(static_cast<GLsizei>(textures.size()), textures.data());
    gl->DeleteRenderbuffers(2, renderbuffers);
    gl->DeleteFramebuffers(1, &fbo);
    gl->DeleteProgram(program);
  }

  Status BuildProgram() {
    auto vs = CompileShader(*gl, GL_VERTEX_SHADER, kVertexShader);
    if (!vs.ok()) return vs.error();
    auto fs = CompileShader(*gl, GL_FRAGMENT_SHADER, kFragmentShader);
    if (!fs.ok()) return fs.error();
    program = gl->CreateProgram();
    gl->AttachShader(program, *vs);
    gl->AttachShader(program, *fs);
    gl->LinkProgram(program);
    gl->DeleteShader(*vs);
    gl->DeleteShader(*fs);
    GLint ok = 0;
    gl->GetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) {
      char log[4096] = {0};
      gl->GetProgramInfoLog(program, sizeof(log) - 1, nullptr, log);
      return Error{std::string("renderer: shader link failed: ") + log};
    }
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
    loc.ambient = u("u_ambient");
    loc.num_lights = u("u_num_lights");
    loc.light_position = u("u_light_position");
    loc.light_color = u("u_light_color");
    loc.light_range = u("u_light_range");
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
    const GLenum status = gl->CheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      std::ostringstream s;
      s << "renderer: framebuffer incomplete (status 0x" << std::hex << status << ")";
      return Error{s.str()};
    }
    return Status::Ok();
  }

  Result<GLuint> UploadTexture(const worlds::Material& material, uint64_t seed, int size) {
    auto image = MakeMaterialTexture(material, seed, size);
    if (!image.ok()) return image.error();
    GLuint tex = 0;
    gl->GenTextures(1, &tex);
    textures.push_back(tex);
    gl->BindTexture(GL_TEXTURE_2D, tex);
    gl->PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl->TexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, image->cols, image->rows, 0, GL_RGB,
                   GL_UNSIGNED_BYTE, image->data);
    gl->GenerateMipmap(GL_TEXTURE_2D);
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_NEAREST);
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    const bool outdoor = material.kind == worlds::Material::Kind::kOutdoor;
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, outdoor ? GL_CLAMP_TO_EDGE : GL_REPEAT);
    return tex;
  }

  Status UploadMesh(const worlds::World& world, const worlds::SceneMesh& mesh,
                    const RendererOptions& options) {
    std::map<std::string, GLuint> texture_of;
    for (const worlds::MeshBatch& b : mesh.batches) {
      if (b.indices.empty()) continue;
      GpuBatch g;
      const worlds::Material& material = world.MaterialOrDefault(b.material);
      auto it = texture_of.find(b.material);
      if (it == texture_of.end()) {
        auto tex = UploadTexture(material, options.seed, options.texture_size);
        if (!tex.ok()) return tex.error();
        it = texture_of.emplace(b.material, *tex).first;
      }
      g.texture = it->second;
      g.uv_scale = b.uv_in_metres ? static_cast<float>(1.0 / TextureRepeatMetres(material)) : 1.0f;
      g.base_color = b.base_color;
      g.class_id = static_cast<GLuint>(b.class_id);
      g.instance_id = b.instance_id;
      g.index_count = static_cast<GLsizei>(b.indices.size());
      for (const worlds::MeshVertex& v : b.vertices) {
        g.bounds.extend(Eigen::Vector3f(v.position[0], v.position[1], v.position[2]));
      }
      g.background = b.class_id == worlds::ClassId::kFloor || b.class_id == worlds::ClassId::kCeiling;
      gl->GenVertexArrays(1, &g.vao);
      gl->BindVertexArray(g.vao);
      gl->GenBuffers(1, &g.vbo);
      gl->BindBuffer(GL_ARRAY_BUFFER, g.vbo);
      gl->BufferData(GL_ARRAY_BUFFER,
                     static_cast<GLsizeiptr>(b.vertices.size() * sizeof(worlds::MeshVertex)),
                     b.vertices.data(), GL_STATIC_DRAW);
      gl->GenBuffers(1, &g.ibo);
      gl->BindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.ibo);
      gl->BufferData(GL_ELEMENT_ARRAY_BUFFER,
                     static_cast<GLsizeiptr>(b.indices.size() * sizeof(uint32_t)),
                     b.indices.data(), GL_STATIC_DRAW);
      const GLsizei stride = sizeof(worlds::MeshVertex);
      gl->EnableVertexAttribArray(0);
      gl->VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride,
                              reinterpret_cast<void*>(offsetof(worlds::MeshVertex, position)));
      gl->EnableVertexAttribArray(1);
      gl->VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride,
                              reinterpret_cast<void*>(offsetof(worlds::MeshVertex, normal)));
      gl->EnableVertexAttribArray(2);
      gl->VertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride,
                              reinterpret_cast<void*>(offsetof(worlds::MeshVertex, uv)));
      batches.push_back(g);
    }
    gl->BindVertexArray(0);
    draw_order.resize(batches.size());
    return Status::Ok();
  }

  void SetLighting(const worlds::Lighting& lighting) {
    ambient = lighting.ambient;
    num_lights = std::min<int>(kMaxLights, static_cast<int>(lighting.lights.size()));
    for (int i = 0; i < num_lights; ++i) {
      const worlds::Light& l = lighting.lights[i];
      const bool point = l.type == worlds::Light::Type::kPoint;
      const Eigen::Vector3d p = point ? l.position : Eigen::Vector3d(-l.direction.normalized());
      for (int k = 0; k < 3; ++k) {
        light_position[4 * i + k] = static_cast<float>(p[k]);
        light_color[3 * i + k] = static_cast<float>(l.color[k] * l.intensity);
      }
      light_position[4 * i + 3] = point ? 1.0f : 0.0f;
      light_range[i] = static_cast<float>(1.0 / (l.range * l.range));
    }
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

  void ReadBack(double near_m, double far_m, RenderBuffers* out) {
    const int w = render_camera.width, h = render_camera.height;
    out->rgb.create(h, w, CV_8UC3);
    out->depth.create(h, w, CV_32FC1);
    out->class_mask.create(h, w, CV_8UC1);
    out->instance.create(h, w, CV_16UC1);
    packed.create(h, w, CV_32SC2);
    window_depth.create(h, w, CV_32FC1);
    gl->PixelStorei(GL_PACK_ALIGNMENT, 4);
    gl->ReadPixels(0, 0, w, h, GL_RG_INTEGER, GL_UNSIGNED_INT, packed.data);
    gl->ReadPixels(0, 0, w, h, GL_DEPTH_COMPONENT, GL_FLOAT, window_depth.data);
    // Window depth d in [0, 1] back to camera z: z = 2fn / ((f + n) - (2d - 1)(f - n)).
    const float two_fn = static_cast<float>(2.0 * far_m * near_m);
    const float f_plus_n = static_cast<float>(far_m + near_m);
    const float f_minus_n = static_cast<float>(far_m - near_m);
    for (int r = 0; r < h; ++r) {
      const uint32_t* p = packed.ptr<uint32_t>(r);
      const float* d = window_depth.ptr<float>(r);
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
        depth[c] = d[c] >= 1.0f ? 0.0f : two_fn / (f_plus_n - (2.0f * d[c] - 1.0f) * f_minus_n);
      }
    }
  }
};

SceneRenderer::SceneRenderer(std::unique_ptr<Impl> impl, const RendererOptions& options)
    : impl_(std::move(impl)), options_(options) {}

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
  MF_RETURN_IF_ERROR(impl->BuildProgram());
  MF_RETURN_IF_ERROR(impl->BuildFramebuffer());
  MF_RETURN_IF_ERROR(impl->UploadMesh(world, mesh, options));
  impl->SetLighting(world.lighting);
  if (const GLenum e = impl->gl->GetError(); e != GL_NO_ERROR) {
    return Error{"renderer: OpenGL error " + std::to_string(e) + " while uploading the scene"};
  }
  return std::unique_ptr<SceneRenderer>(new SceneRenderer(std::move(impl), options));
}

Status SceneRenderer::Render(const Eigen::Isometry3d& world_from_camera, RenderBuffers* out) {
  MF_CHECK(out != nullptr);
  Impl& s = *impl_;
  const GlApi& gl = *s.gl;
  const CameraIntrinsics& cam = s.render_camera;

  gl.BindFramebuffer(GL_FRAMEBUFFER, s.fbo);
  gl.Viewport(0, 0, cam.width, cam.height);
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_LESS);
  gl.Disable(GL_CULL_FACE);
  const GLuint background[4] = {0, 0, 0, 0};  // black, class none, instance 0
  const GLfloat far_depth = 1.0f;
  gl.ClearBufferuiv(GL_COLOR, 0, background);
  gl.ClearBufferfv(GL_DEPTH, 0, &far_depth);

  gl.UseProgram(s.program);
  const Eigen::Matrix4f cam_from_world = world_from_camera.inverse().matrix().cast<float>();
  gl.UniformMatrix4fv(s.loc.cam_from_world, 1, GL_FALSE, cam_from_world.data());
  gl.Uniform4f(s.loc.projection, static_cast<float>(2.0 * cam.fx / cam.width),
               static_cast<float>(2.0 * cam.fy / cam.height),
               static_cast<float>(2.0 * (cam.cx + 0.5) / cam.width - 1.0),
               static_cast<float>(2.0 * (cam.cy + 0.5) / cam.height - 1.0));
  const double n = options_.near_m, f = options_.far_m;
  gl.Uniform2f(s.loc.depth_coeffs, static_cast<float>((f + n) / (f - n)),
               static_cast<float>(-2.0 * f * n / (f - n)));
  const Eigen::Vector3f eye = world_from_camera.translation().cast<float>();
  gl.Uniform3f(s.loc.camera_position, eye.x(), eye.y(), eye.z());
  gl.Uniform1f(s.loc.ambient, static_cast<float>(s.ambient));
  gl.Uniform1i(s.loc.num_lights, s.num_lights);
  if (s.num_lights > 0) {
    gl.Uniform4fv(s.loc.light_position, s.num_lights, s.light_position);
    gl.Uniform3fv(s.loc.light_color, s.num_lights, s.light_color);
    gl.Uniform1fv(s.loc.light_range, s.num_lights, s.light_range);
  }
  gl.Uniform1i(s.loc.texture, 0);
  gl.ActiveTexture(GL_TEXTURE0);
  // Front to back, floor and ceiling last: llvmpipe tests depth before
  // shading, so occluded fragments of far rooms are never shaded.
  for (size_t i = 0; i < s.batches.size(); ++i) {
    const GpuBatch& b = s.batches[i];
    const float d = b.background ? std::numeric_limits<float>::max() : b.bounds.exteriorDistance(eye);
    s.draw_order[i] = {d, static_cast<int>(i)};
  }
  std::sort(s.draw_order.begin(), s.draw_order.end());
  GLuint bound = 0;
  for (const auto& [distance, index] : s.draw_order) {
    const GpuBatch& b = s.batches[index];
    if (b.texture != bound) {
      gl.BindTexture(GL_TEXTURE_2D, b.texture);
      bound = b.texture;
    }
    gl.Uniform1f(s.loc.uv_scale, b.uv_scale);
    gl.Uniform3f(s.loc.base_color, b.base_color.x(), b.base_color.y(), b.base_color.z());
    gl.Uniform1ui(s.loc.class_id, b.class_id);
    gl.Uniform1ui(s.loc.instance_id, b.instance_id);
    gl.BindVertexArray(b.vao);
    gl.DrawElements(GL_TRIANGLES, b.index_count, GL_UNSIGNED_INT, nullptr);
  }
  gl.BindVertexArray(0);

  if (!s.resample) {
    s.ReadBack(options_.near_m, options_.far_m, out);
  } else {
    s.ReadBack(options_.near_m, options_.far_m, &s.virtual_buffers);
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
