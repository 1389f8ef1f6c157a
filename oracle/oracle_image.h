#pragma once

// Top-down picture of one oracle frame (`monofrontier oracle`, DESIGN §4): the
// world's plan (worlds/plan_image.h) with the oracle drawn on top.
//
// Drawn: occupied cells (obstacles up to the robot's height, red tint),
// known free space (blue tint), free cells the robot cannot reach with its
// radius (grey tint), frontier cells of the robot's component (magenta),
// the trajectory so far (blue line), the robot and its camera's field-of-view
// wedge out to range_m at the current pose (orange), and every candidate
// edge as a dot: green = visible frontier, brown = visible non-frontier,
// grey = not visible at this frame. With options.draw_legend the plan's
// legend gets the oracle's entries below it (the image grows downwards if
// needed). Image frame as in plan_image.h (CV_8UC3 BGR, world y up).

#include <vector>

#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/status.h"
#include "oracle/oracle.h"
#include "worlds/plan_image.h"
#include "worlds/world.h"

namespace monofrontier::oracle {

// `oracle` must have been created from `world` and hold the known space of
// `frame` (i.e. call it right after the Observe() that returned `frame`).
// The last pose of `trajectory_so_far` is the frame's pose (robot and field
// of view are drawn there; nothing is drawn for an empty trajectory).
// Errors: those of worlds::RenderPlanImage (options, empty world, prop meshes).
Result<cv::Mat> RenderOracleImage(const worlds::World& world, const Oracle& oracle,
                                  const std::vector<Pose2>& trajectory_so_far,
                                  const FrameTruth& frame,
                                  const worlds::PlanImageOptions& options = {});

}  // namespace monofrontier::oracle
