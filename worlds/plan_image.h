#pragma once

// Top-down floor plan picture of a world (for humans and for overlays such
// as oracle pictures drawn later on the same plan).
//
// Image frame: CV_8UC3 BGR, world x to the right, world y up (row 0 is the
// largest y). Pixel (c, r) = (0, 0) is the centre of the top-left pixel.

#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/status.h"
#include "worlds/world.h"

namespace monofrontier::worlds {

struct PlanImageOptions {
  double pixels_per_metre = 50.0;  // pixels per metre of floor, > 0; default 50
  int margin_px = 40;              // pixels of white border around the plan's
                                   // bounding box, >= 0; default 40
  bool draw_grid = true;           // 1 m grid with metre labels; default true
  bool draw_legend = true;         // legend panel of kPlanLegendWidthPx on the
                                   // right (and at least kPlanLegendMinRows
                                   // rows); default true
  // What errors call pixels_per_metre: the name the caller's user gave the
  // value by, e.g. a command's flag "--pixels-per-metre"; default
  // "pixels_per_metre".
  std::string pixels_per_metre_name = "pixels_per_metre";

  // Errors: "pixels_per_metre: must be > 0, got 0",
  //         "margin_px: must be >= 0, got -1".
  Status Check() const;
};

constexpr int kPlanLegendWidthPx = 200;
constexpr int kPlanLegendMinRows = 300;
constexpr int kPlanMaxSidePx = 16384;  // larger images are refused

// World (x, y) <-> plan image pixel mapping.
struct PlanTransform {
  double pixels_per_metre = 50.0;
  double min_x = 0.0;  // metres: world x drawn at column margin_px
  double max_y = 0.0;  // metres: world y drawn at row margin_px
  int margin_px = 40;

  // Continuous pixel coordinates (column, row) of a world point.
  Eigen::Vector2d PixelFromWorld(const Eigen::Vector2d& point_in_world) const {
    return {margin_px + (point_in_world.x() - min_x) * pixels_per_metre,
            margin_px + (max_y - point_in_world.y()) * pixels_per_metre};
  }
  Eigen::Vector2d WorldFromPixel(const Eigen::Vector2d& pixel) const {
    return {min_x + (pixel.x() - margin_px) / pixels_per_metre,
            max_y - (pixel.y() - margin_px) / pixels_per_metre};
  }
};

// The plan's layout: the bounding box of the floor polygon and of the walls'
// mitered outlines; the image is
//   cols = ceil((max_x - min_x) * ppm) + 2 * margin [+ kPlanLegendWidthPx]
//   rows = ceil((max_y - min_y) * ppm) + 2 * margin [at least kPlanLegendMinRows]
// ([...] with draw_legend).
struct PlanLayout {
  PlanTransform transform;
  Eigen::Vector2d min{0, 0}, max{0, 0};  // metres, world bounding box
  int cols = 0, rows = 0;
};
// Errors: options.Check(), an empty world ("plan image: the world has no floor
// polygon and no walls"), a too large image.
Result<PlanLayout> ComputePlanLayout(const World& world, const PlanImageOptions& options);

// Draws the plan: floor polygon, grid, walls (with the door and window
// openings as gaps), door frames, door leaves at their open angle with the
// swing arc, windows, desks (outlined: legs; filled: panels), props'
// footprints (their yawed bounding box; prop meshes are read, so a missing
// file is an error as in BuildSceneMesh), point lights, the start pose with
// the robot footprint (radius 0.18 m), other named poses, the world name, a
// scale bar and a legend. Anti-aliased and deterministic.
Result<cv::Mat> RenderPlanImage(const World& world, const PlanImageOptions& options = {});

}  // namespace monofrontier::worlds
