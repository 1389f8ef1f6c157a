// Several threads, each with its own GL context, rendering at once: the
// pattern of `suite --jobs 2` and `dataset --jobs 2` (core/parallel.h).
// Mesa 22.3's llvmpipe keeps every context of the process on one screen and
// reads the other contexts' scenes without their lock whenever a call maps
// a resource; the renderer therefore lets one GL call run at a time
// (renderer/gl_api.h, DESIGN §8.10). Without that these renders crashed in
// lp_scene_is_resource_referenced within seconds.

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/hash.h"
#include "renderer/gl_api.h"
#include "renderer/gl_context.h"
#include "renderer/scene_renderer.h"
#include "tests/test_util.h"
#include "worlds/scene_mesh.h"
#include "worlds/world_loader.h"

namespace monofrontier::renderer {
namespace {

uint64_t BuffersHash(const RenderBuffers& b) {
  Fnv1a h;
  for (const cv::Mat* m : {&b.rgb, &b.depth, &b.class_mask, &b.instance}) {
    for (int r = 0; r < m->rows; ++r) h.Add(m->ptr(r), m->cols * m->elemSize());
  }
  return h.value();
}

// While one thread holds the GL call lock, a GL call of another thread, on
// its own context, waits for it.
TEST(GlThreads, GlCallsOfTwoThreadsNeverOverlap) {
  for (const GlBackend backend : {GlBackend::kOsMesa, GlBackend::kEgl}) {
    std::atomic<bool> ready{false}, held{false}, released{false};
    std::atomic<bool> called{false}, returned_before_release{false};
    std::string error;
    std::thread caller([&] {
      auto context = TryCreateGlContext(backend);
      if (!context.ok()) error = context.error().message;
      ready = true;
      if (!context.ok()) return;
      while (!held) std::this_thread::yield();
      (void)(*context)->gl().GetError();
      called = true;
      returned_before_release = !released.load();
    });
    while (!ready) std::this_thread::yield();
    {
      std::lock_guard<std::mutex> lock(GlCallMutex());
      held = true;
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      released = true;
    }
    caller.join();
    ASSERT_TRUE(error.empty()) << GlBackendName(backend) << ": " << error;
    EXPECT_TRUE(called.load()) << GlBackendName(backend);
    EXPECT_FALSE(returned_before_release.load())
        << GlBackendName(backend) << ": a GL call ran while another thread held the GL call lock";
  }
}

// Two threads render the stress suite's world (baked lighting) as the
// kinect_v1 sensor does, a whole frame and then rolling-shutter bands, each
// on its own context; every frame has the bytes that one thread renders.
TEST(GlThreads, TwoThreadsRenderTheBytesOfOne) {
  auto world = worlds::LoadWorld(testing::SourcePath("worlds/realistic/corridor_t.yaml"));
  ASSERT_TRUE(world.ok()) << world.error().message;
  auto mesh = worlds::BuildSceneMesh(*world);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  testing::TempDir dir;
  RendererOptions options;
  options.camera.width = 320;
  options.camera.height = 240;
  options.camera.fx = options.camera.fy = 262.5;
  options.camera.cx = 159.5;
  options.camera.cy = 119.5;
  options.lightmap_cache_dir = dir.path();
  constexpr int kFrames = 24, kBands = 7, kThreads = 2;
  // Frame f: the whole image at pose f, then band b at pose f + b / kBands.
  const auto pose = [&](double s) {
    Pose2 p = world->start;
    p.x += 0.05 * s * std::cos(p.yaw);
    p.y += 0.05 * s * std::sin(p.yaw);
    p.yaw += 0.02 * s;
    return WorldFromCamera(p, CameraMount{});
  };
  const auto render = [&](SceneRenderer* r, int f, RenderBuffers* frame,
                          RenderBuffers* band) -> Status {
    MF_RETURN_IF_ERROR(r->Render(pose(f), frame));
    const int rows = options.camera.height / kBands;
    for (int b = 0; b < kBands; ++b) {
      const int end = b + 1 == kBands ? options.camera.height : (b + 1) * rows;
      MF_RETURN_IF_ERROR(r->RenderRows(pose(f + static_cast<double>(b) / kBands), b * rows, end,
                                       band));
    }
    return Status::Ok();
  };
  std::vector<uint64_t> expected(2 * kFrames);
  {
    auto context = TryCreateGlContext(GlBackend::kOsMesa);
    ASSERT_TRUE(context.ok()) << context.error().message;
    auto r = SceneRenderer::Create(context->get(), *world, *mesh, options);  // bakes the cache
    ASSERT_TRUE(r.ok()) << r.error().message;
    RenderBuffers frame, band;
    for (int f = 0; f < kFrames; ++f) {
      const Status s = render(r->get(), f, &frame, &band);
      ASSERT_TRUE(s.ok()) << s.error().message;
      expected[2 * f] = BuffersHash(frame);
      expected[2 * f + 1] = BuffersHash(band);
    }
  }
  std::vector<std::vector<uint64_t>> got(kThreads);
  std::vector<std::string> errors(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      auto context = TryCreateGlContext(GlBackend::kOsMesa);
      if (!context.ok()) {
        errors[t] = context.error().message;
        return;
      }
      auto r = SceneRenderer::Create(context->get(), *world, *mesh, options);
      if (!r.ok()) {
        errors[t] = r.error().message;
        return;
      }
      RenderBuffers frame, band;
      for (int f = 0; f < kFrames; ++f) {
        const Status s = render(r->get(), f, &frame, &band);
        if (!s.ok()) {
          errors[t] = s.error().message;
          return;
        }
        got[t].push_back(BuffersHash(frame));
        got[t].push_back(BuffersHash(band));
      }
    });
  }
  for (std::thread& t : threads) t.join();
  for (int t = 0; t < kThreads; ++t) {
    ASSERT_TRUE(errors[t].empty()) << "thread " << t << ": " << errors[t];
    EXPECT_EQ(got[t], expected) << "thread " << t << " rendered other bytes than one thread";
  }
}

}  // namespace
}  // namespace monofrontier::renderer
