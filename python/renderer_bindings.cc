// monofrontier.World, load_world and monofrontier.Renderer.

#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include <pybind11/stl.h>

#include "python/bindings.h"
#include "renderer/gl_context.h"
#include "renderer/scene_renderer.h"
#include "worlds/scene_mesh.h"
#include "worlds/world_loader.h"

namespace monofrontier::python {
namespace {

using WorldPtr = std::shared_ptr<const worlds::World>;

// The context last made current on this thread by a Renderer, so that a
// thread alternating between renderers switches contexts, and one that
// keeps rendering with one does not pay for it every frame.
thread_local const renderer::GlContext* current_context = nullptr;

// Buffers of frames Python no longer holds, kept for the next frames of
// the same renderer: a stream of frames reuses its memory, as `bench
// render` does, instead of faulting in fresh pages every frame.
struct BufferPool {
  static constexpr size_t kMaxFree = 2;
  std::mutex mutex;
  std::vector<std::unique_ptr<renderer::RenderBuffers>> free;

  std::unique_ptr<renderer::RenderBuffers> Take() {
    std::lock_guard<std::mutex> lock(mutex);
    if (free.empty()) return std::make_unique<renderer::RenderBuffers>();
    std::unique_ptr<renderer::RenderBuffers> b = std::move(free.back());
    free.pop_back();
    return b;
  }
  void Give(std::unique_ptr<renderer::RenderBuffers> b) {
    std::lock_guard<std::mutex> lock(mutex);
    if (free.size() < kMaxFree) free.push_back(std::move(b));
  }
};

// What the arrays of one frame share: its buffers, back to the pool (if the
// renderer still lives) when the last array goes.
struct FrameOwner {
  std::unique_ptr<renderer::RenderBuffers> buffers;
  std::weak_ptr<BufferPool> pool;
};

// The four buffers of one frame as NumPy arrays sharing one owner: the
// buffers the renderer read back into, never copied. `rgb` is the RGB view
// (channel stride -1) of the renderer's BGR pixels.
py::dict FrameArrays(std::unique_ptr<renderer::RenderBuffers> buffers,
                     std::weak_ptr<BufferPool> pool) {
  const renderer::RenderBuffers* raw = buffers.get();
  const py::capsule owner(new FrameOwner{std::move(buffers), std::move(pool)}, [](void* p) {
    std::unique_ptr<FrameOwner> frame(static_cast<FrameOwner*>(p));
    if (std::shared_ptr<BufferPool> pool = frame->pool.lock()) {
      pool->Give(std::move(frame->buffers));
    }
  });
  const py::ssize_t h = raw->rgb.rows, w = raw->rgb.cols;
  py::dict out;
  out["rgb"] = py::array(py::dtype::of<uint8_t>(), {h, w, py::ssize_t{3}},
                         {static_cast<py::ssize_t>(raw->rgb.step[0]), py::ssize_t{3},
                          py::ssize_t{-1}},
                         raw->rgb.data + 2, owner);
  out["depth"] = py::array(py::dtype::of<float>(), {h, w},
                           {static_cast<py::ssize_t>(raw->depth.step[0]),
                            static_cast<py::ssize_t>(sizeof(float))},
                           raw->depth.data, owner);
  out["class"] = py::array(py::dtype::of<uint8_t>(), {h, w},
                           {static_cast<py::ssize_t>(raw->class_mask.step[0]), py::ssize_t{1}},
                           raw->class_mask.data, owner);
  out["instance"] = py::array(py::dtype::of<uint16_t>(), {h, w},
                              {static_cast<py::ssize_t>(raw->instance.step[0]),
                               static_cast<py::ssize_t>(sizeof(uint16_t))},
                              raw->instance.data, owner);
  return out;
}

// One off-screen context and the scene uploaded into it. Used from the
// thread that made it (DESIGN §8.10), like every renderer of the project.
class Renderer {
 public:
  Renderer(WorldPtr world, const CameraIntrinsics& camera, const CameraMount& mount,
           const std::string& backend, uint64_t seed)
      : world_(std::move(world)), mount_(mount), thread_(std::this_thread::get_id()) {
    Unwrap(mount.Check());
    const renderer::GlBackend gl = Unwrap(renderer::ParseGlBackend(backend));
    renderer::RendererOptions options;
    options.camera = camera;
    options.seed = seed;
    Status status;
    {
      py::gil_scoped_release release;
      status = Create(gl, options);
    }
    if (!status.ok()) current_context = nullptr;
    Unwrap(status);
  }
  ~Renderer() {
    // The scene renderer makes its own context current to free the scene:
    // whichever context this thread had current is no longer.
    renderer_.reset();
    current_context = nullptr;
  }

  py::dict Render(const py::handle& pose) {
    if (std::this_thread::get_id() != thread_) {
      Raise(Error{"Renderer.render: called from another thread than the one that created the "
                  "renderer (make one Renderer per thread)"});
    }
    const Eigen::Isometry3d world_from_camera = CameraPoseArg(pose, mount_, "pose");
    std::unique_ptr<renderer::RenderBuffers> buffers = pool_->Take();
    Status status;
    {
      py::gil_scoped_release release;
      if (current_context != context_.get()) {
        status = context_->MakeCurrent();
        if (status.ok()) current_context = context_.get();
      }
      if (status.ok()) status = renderer_->Render(world_from_camera, buffers.get());
    }
    Unwrap(status);
    return FrameArrays(std::move(buffers), pool_);
  }

  const CameraIntrinsics& camera() const { return renderer_->options().camera; }
  const CameraMount& mount() const { return mount_; }
  const char* backend() const { return renderer::GlBackendName(context_->backend()); }
  const std::vector<worlds::InstanceInfo>& instances() const { return instances_; }
  const WorldPtr& world() const { return world_; }

 private:
  Status Create(renderer::GlBackend gl, const renderer::RendererOptions& options) {
    MF_ASSIGN_OR_RETURN(const worlds::SceneMesh mesh, worlds::BuildSceneMesh(*world_));
    MF_ASSIGN_OR_RETURN(context_, renderer::TryCreateGlContext(gl));
    current_context = context_.get();
    MF_ASSIGN_OR_RETURN(renderer_,
                        renderer::SceneRenderer::Create(context_.get(), *world_, mesh, options));
    instances_ = mesh.instances;
    return Status::Ok();
  }

  WorldPtr world_;
  CameraMount mount_;
  std::thread::id thread_;
  std::unique_ptr<renderer::GlContext> context_;  // outlives renderer_
  std::unique_ptr<renderer::SceneRenderer> renderer_;
  std::vector<worlds::InstanceInfo> instances_;
  std::shared_ptr<BufferPool> pool_ = std::make_shared<BufferPool>();
};

}  // namespace

void BindWorlds(py::module_& m) {
  py::class_<worlds::World, std::shared_ptr<worlds::World>>(
      m, "World", "A loaded world (worlds/README.md); immutable")
      .def_property_readonly("name", [](const worlds::World& w) { return w.name; })
      .def_property_readonly("start", [](const worlds::World& w) { return PoseTuple(w.start); },
                             "The start pose (x, y, yaw_deg)")
      .def_property_readonly("poses",
                             [](const worlds::World& w) {
                               py::dict out;
                               for (const auto& [name, pose] : w.poses) {
                                 out[py::str(name)] = PoseTuple(pose);
                               }
                               return out;
                             })
      .def_property_readonly("parameters",
                             [](const worlds::World& w) {
                               py::dict out;
                               for (const worlds::Parameter& p : w.parameters) {
                                 out[py::str(p.name)] = p.value;
                               }
                               return out;
                             },
                             "Every parameter's value, overrides applied")
      .def("__repr__", [](const worlds::World& w) { return "World('" + w.name + "')"; });

  m.def(
      "load_world",
      [](const std::string& path, const std::map<std::string, double>& set) {
        worlds::WorldLoadOptions options;
        options.parameter_overrides = set;
        return std::make_shared<worlds::World>(Unwrap(worlds::LoadWorld(path, options)));
      },
      py::arg("path"), py::arg("set") = std::map<std::string, double>{},
      "Loads a world YAML file; `set` overrides parameters (render --set NAME=VALUE)");

  py::list names;
  for (int i = 0; i < worlds::kNumClasses; ++i) {
    names.append(worlds::ClassName(static_cast<worlds::ClassId>(i)));
  }
  m.attr("CLASS_NAMES") = names;
}

void BindRenderer(py::module_& m) {
  py::class_<Renderer>(m, "Renderer",
                       "The off-screen renderer on one world; use it from the thread that "
                       "made it")
      .def(py::init([](std::shared_ptr<worlds::World> world, const CameraIntrinsics& camera,
                       const std::string& backend, const CameraMount& mount, uint64_t seed) {
             return std::make_unique<Renderer>(std::move(world), camera, mount, backend, seed);
           }),
           py::arg("world"), py::arg("camera") = CameraIntrinsics(),
           py::arg("backend") = "osmesa", py::arg("mount") = CameraMount(),
           py::arg("seed") = 0)
      .def("render", &Renderer::Render, py::arg("pose"),
           "Renders from (x, y, yaw_deg) on the mount, or a 4x4 world_from_camera; returns "
           "{'rgb': uint8 HxWx3, 'depth': float32 HxW metres (0 = no hit), 'class': uint8 "
           "HxW, 'instance': uint16 HxW}")
      .def_property_readonly("camera", &Renderer::camera)
      .def_property_readonly("mount", &Renderer::mount)
      .def_property_readonly("backend", &Renderer::backend)
      .def_property_readonly("world", [](const Renderer& r) {
        return std::const_pointer_cast<worlds::World>(r.world());
      })
      .def_property_readonly(
          "instances",
          [](const Renderer& r) {
            py::list out;
            for (const worlds::InstanceInfo& i : r.instances()) {
              py::dict d;
              d["id"] = i.id;
              d["class"] = worlds::ClassName(i.class_id);
              d["class_id"] = static_cast<int>(i.class_id);
              d["name"] = i.name;
              out.append(d);
            }
            return out;
          },
          "The instance ids of the 'instance' image (instances.yaml)");
}

}  // namespace monofrontier::python
