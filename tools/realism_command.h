#pragma once

// `monofrontier bench realism`: the renderer's realistic (baked) frame
// against a Blender Cycles reference of the same exported scene, camera and
// lights (README "Checked against a path tracer"; DESIGN §3.6).
//
// Per pose:
//  1. The world's scene mesh is exported as a glb with the renderer's
//     textures embedded (ExportSceneMesh), beside a scene.json holding the
//     camera (the Kinect v1 intrinsics scaled to width x height, the default
//     mount), the lights and each material's emission, gloss and fixture
//     flag. tools/cycles_reference.py (compiled into the binary) renders it
//     in Cycles `renders` times with different seeds at `samples` samples per
//     pixel, niced (nice -n 15), and the mean is the reference.
//  2. The reference is cached in reference_dir/<world>/<pose>.png (16-bit
//     RGB, sqrt of linear radiance / scale) and <pose>.yaml: scene_hash
//     (FNV-1a of the mesh, textures, scene.json and the Cycles script: what
//     it was rendered from), the world file's hash, the pose, samples,
//     renders, size, Blender's version, the residual noise and the figures
//     of the renderer at the time. A cached reference whose scene_hash,
//     pose, samples, renders or size differ is stale: it is rendered again
//     when Blender may run, else it is an error naming what changed.
//  3. Ours: the renderer, baked lighting, ideal sensor, at the same camera.
//     Linear luminance Y = 0.2126 R + 0.7152 G + 0.0722 B of (byte / 255)^2
//     (the renderer's display gamma 2.0).
//  4. One exposure factor s for the reference, the one that minimises
//     luminance_error; the reference is shown as min(s * radiance, 1) per
//     channel (the renderer clips at white too). luminance_error =
//     mean |ours - reference| / mean(reference) over the means of blocks of
//     width / 40 pixels (4 x 4 at 160 x 120): the reference's per-pixel
//     noise at the samples this machine affords would dominate a per-pixel
//     figure, so that one (luminance_error_pixels) is printed beside it.
//  5. Per visible candidate edge (oracle::Oracle::Observe at the pose: within
//     5 m, in the image, not occluded on the plan), the signed contrast
//     across it: (R - L) / (R + L) of the mean luminance of the pixels 2 to
//     6 px (at 320 px of width; 1 to 3 at 160) right (R) and left (L) of the
//     edge's image line, over its visible rows (edges spanning fewer than
//     height / 30 rows are left out, and so is an edge whose base lies
//     within 1 cm of one listed before: one corner listed by two walls);
//     "within" when ours has the reference's sign and lies within
//     [0.8, 1.25] of it.
//  6. Residual noise of the reference: from the difference of the two
//     halves of the renders, half their mean absolute difference relative to
//     the mean luminance, over blocks (reference_noise, comparable with
//     luminance_error) and per pixel (reference_noise_pixels), and per edge
//     half the contrast difference of the halves (its largest over edges:
//     reference_edge_noise).
// Prints per class of pixels (floor, wall, ...) ours' mean luminance over the
// reference's on its pixels, per edge a line, then reference_noise_pixels=,
// luminance_error_pixels=, block=, reference_noise=, reference_edge_noise=,
// exposure=, edges=, edge_contrast_within=, and last luminance_error=. Writes
// out/<world>/<pose>/side_by_side.png: ours | reference | difference
// ((ours - reference) / mean reference, red = ours brighter, blue = darker,
// full at +-0.25; edges marked with their ids).

#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/status.h"
#include "renderer/gl_context.h"
#include "renderer/lightmap_cache.h"
#include "worlds/world.h"

namespace monofrontier::tools {

struct BenchRealismOptions {
  std::string world_path;
  std::string pose = "start";   // RealismPoses name
  int samples = 32;             // Cycles samples per pixel of each render, [1, 65536]
  int renders = 2;              // independent renders averaged, [2, 16]
  // Pixels; the Kinect v1 camera scaled, >= 16 each, width a multiple of
  // width / 40 and height of that block (the luminance error's blocks).
  int width = 160, height = 120;
  std::string reference_dir = "tests/data/realism";
  std::string out = "out/realism";
  // Blender's executable; "" = never run it (a missing or stale reference is
  // an error). With force_render the reference is rendered again even when
  // the cached one matches.
  std::string blender = "blender";
  bool force_render = false;
  // With a matching cached reference: rewrite its yaml's figures of the
  // renderer (ours, edges) from this run, the reference untouched (after a
  // deliberate change of the renderer's pixels).
  bool update_figures = false;
  int blender_threads = 2;
  double blender_timeout_s = 3600.0;
  renderer::GlBackend gl = renderer::GlBackend::kOsMesa;
  uint64_t seed = 0;
  std::string lightmap_cache_dir = renderer::DefaultLightmapCacheDir();

  Status Check() const;
};

struct RealismEdge {
  int id = 0;
  std::string kind, owner;
  double u = 0.0;                  // pixels, the edge's column at its middle row
  double ours = 0.0, reference = 0.0;  // signed contrast (R - L) / (R + L)
  double noise = 0.0;              // half the contrast difference of the halves
  bool within = false;
};

struct RealismClass {
  std::string name;                 // worlds::ClassName
  long pixels = 0;
  double ours_over_reference = 0;   // mean luminance ratio on the class's pixels
};

struct BenchRealismResult {
  std::string pose;
  std::vector<RealismClass> classes;
  std::vector<RealismEdge> edges;
  double edge_contrast_within = 0.0;  // share of edges within; NaN without edges (printed nan)
  double luminance_error = 0.0;         // over block x block means
  double luminance_error_pixels = 0.0;  // the same per pixel (noise included)
  int block = 1;
  double exposure = 0.0;
  double reference_noise = 0.0;         // over block means, as luminance_error
  double reference_noise_pixels = 0.0;  // per pixel
  double reference_edge_noise = 0.0;
  bool rendered = false;              // the reference was rendered now (not cached)
  std::string side_by_side_path;
  cv::Mat ours_bgr, reference_bgr;    // the two images (reference exposed and clipped)
};

// The poses bench realism knows for a world: "start", then the world's named
// poses in name order, up to two, then "start_left35" / "start_right35"
// (start turned 35 degrees left / right) until there are three.
std::vector<std::pair<std::string, Pose2>> RealismPoses(const worlds::World& world);

Result<BenchRealismResult> RunBenchRealism(const BenchRealismOptions& options, std::ostream& log);

// The contact sheet: per canonical world (CanonicalWorlds) at its start pose
// a row of the plain world (vertex lighting, "before"), its realistic
// variant (baked, "after") and the Cycles reference of the realistic
// variant, each at bench.width x bench.height (enlarged to 320 px wide),
// the reference at its fitted exposure. References come from bench's cache
// (or are rendered when stale and Blender may run).
struct RealismSheetOptions {
  std::string worlds_dir = "worlds";  // holds <name>.yaml and realistic/<name>.yaml
  std::string out = "docs/realism_cycles_sheet.png";
  BenchRealismOptions bench;          // world_path and pose are set per world
};
Status RunRealismSheet(const RealismSheetOptions& options, std::ostream& log);

// The Cycles script (tools/cycles_reference.py), as compiled in.
const std::string& CyclesReferenceScript();

}  // namespace monofrontier::tools
