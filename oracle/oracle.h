#pragma once

// Ground-truth frontier labels from the world geometry (DESIGN §4), for the
// ideal observer riding a trajectory.
//
//  1. Occupancy: ObstacleFootprints(world, robot_height_m) rasterised
//     conservatively on a floor grid (a cell is occupied when a footprint
//     overlaps its interior, so thin leaves and panels never leak); free =
//     cell centre inside the floor polygon and not occupied; traversable =
//     free cells whose centre is at least robot_radius_m from every
//     footprint (exact polygon distance, the scenario collision check of
//     worlds/footprints.h; a distance transform decides the cells more than
//     a cell away from the radius, the exact distance the rest) and from the
//     floor outline (exact where a wall covers it, else to within a cell).
//  2. Known space: union over observed frames of the free cells that a 2-D
//     ray from the camera centre reaches before any occupied cell, inside
//     the horizontal field of view and within range_m. The field of view is
//     distortion-aware: the bearings of the left and right image borders on
//     the principal row (undistorted by Newton iteration), scaled by
//     cos(pitch) for a pitched camera. The vertical field of view is not
//     used (DESIGN §4: the floor right in front of the robot counts as seen).
//  3. Frontier cells: known traversable cells 8-adjacent to unknown
//     traversable cells of the same traversable component (4-connected) as
//     the robot's cell. A closed door, a window or a door gap narrower than
//     the robot splits the components, so no frontier forms there.
//  4. Candidate edges: CandidateVerticalEdges(world, min_edge_height_m) that
//     start at the floor (z_bottom <= kFloorEdgeTolerance), plus, with
//     include_window_frames, the window-frame edges (they start at the sill;
//     the detector sees them as vertical lines), which are never frontier.
//  5. A candidate edge is visible at a frame when it is within range_m of
//     the camera on the floor, some part of its vertical extent projects
//     inside the image (CameraIntrinsics::Project, distortion included), and
//     the 2-D segment from the camera to its base, stopped kEdgeOcclusionSlack
//     short of the base, crosses no footprint (exact polygon test, so a ray
//     grazing the edge's own wall does not count as occluded).
//  6. Label, version 2 (occlusion frontiers, the default; DESIGN §4.5): a
//     visible edge is frontier iff the edge itself hides unknown traversable
//     space next to known free space: some frontier cell f (of the robot's
//     component) has its centre within frontier_radius_m of the base b, and
//     some unknown traversable 8-neighbour u of f (same component) is hidden
//     by this edge: u's centre lies inside this frame's field of view and
//     range (outside it, nothing hides anything), and the 2-D ray from the
//     camera's floor position at this frame to u's centre is blocked (it enters an occupied cell, the
//     occluders of step 2, the camera's own cell excepted) at a point
//     within frontier_radius_m of b, and passes b within occlusion_radius_m
//     before reaching u (its closest approach to b, not its entry point: a
//     ray grazing a wall at a shallow angle enters the wall's cells a cell
//     width / tan(angle) before the corner it passes, 0.28 m at 10
//     degrees). With silhouette_labels (off by default: measured, not
//     adopted, DESIGN §4.5) the edge must also be a silhouette from the
//     camera at the image's resolution: of the two floor rays from the
//     camera that pass b kSilhouettePixels either side in the image (that
//     many pixels at b's depth, at least kSilhouetteMinOffset), at least one
//     goes on beyond b unblocked (kSilhouetteReach,
//     kSilhouetteReachPerOffset). A corner whose two faces the camera both
//     sees, or a concave one, hides nothing: both rays stop at its faces;
//     e.g. the corridor-side corner of a door jamb whose reveal the camera
//     sees, 0.15 m from the room-side corner that does hide the room. A
//     corner of a thin obstacle (a 5 cm desk leg 2 m away is 13 px wide)
//     hides what the obstacle hides once the rays pass it. Frontier cells
//     that exist only because the
//     cells beside them were never inside the field of view or range (the
//     sides and far arc of the view cone) label nothing.
//     Version 1 (label_version 1, selectable for one round): a visible edge
//     is frontier iff a frontier cell centre lies within frontier_radius_m
//     of its base, whatever made that cell. Both labels are computed every
//     frame (EdgeTruth::frontier_v1, frontier_v2); EdgeTruth::frontier is
//     the selected one.
//
// Frames and units: world frame (z up, floor z = 0), metres, radians, image
// pixels as in core/camera.h.
//
// Grid: cell (col, row) covers x in [origin.x + col * cell, ... + cell) and
// y in [origin.y + row * cell, ... + cell); masks are cv::Mat with rows =
// y index (row 0 = smallest y, i.e. the Mat is upside down compared with a
// plan picture).

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/status.h"
#include "worlds/footprints.h"
#include "worlds/vertical_edges.h"
#include "worlds/world.h"

namespace monofrontier::oracle {

// An edge "starts at the floor" when its lower end is at most this high
// (metres); the same tolerance CandidateVerticalEdges uses for props.
constexpr double kFloorEdgeTolerance = 0.05;
// The camera-to-base segment of an edge is tested for occlusion up to this
// many metres short of the base (the base lies on its own obstacle).
constexpr double kEdgeOcclusionSlack = 0.01;
// The silhouette test of step 6: the two rays pass the base this many
// pixels either side in the image (16 px at 2 m: 6.1 cm), at least this
// many metres, and an open one goes on beyond the base unblocked for
// kSilhouetteReach metres or four times that offset, the longer (a face
// the ray meets at 14 degrees or more stops it within four offsets).
// Structure narrower than that beside an edge counts as part of the edge:
// 16 px is about what the detector's cues read beside a line (the parallax
// strips end 17 px from it, DESIGN §2.5); with 6 px the front corners of
// the desk legs closer than 3 m became non-frontier while their strips see
// past the leg (`train` cross-validation: desk FP 25 -> 76 of 181).
constexpr double kSilhouettePixels = 16.0;
constexpr double kSilhouetteMinOffset = 0.01;
constexpr double kSilhouetteReach = 0.10;
constexpr double kSilhouetteReachPerOffset = 4.0;

struct OracleOptions {
  double cell_m = 0.05;             // metres, grid cell side, > 0; default 0.05
  double range_m = 5.0;             // metres, visibility range R on the floor, > 0;
                                    // default 5
  double frontier_radius_m = 0.5;   // metres, r_f: an edge is frontier when a
                                    // frontier cell lies this close, >= 0;
                                    // default 0.5
  double robot_radius_m = 0.18;     // metres, erosion of free space, >= 0;
                                    // default 0.18 (TurtleBot 1)
  double robot_height_m = 0.45;     // metres, obstacles up to this height block,
                                    // > 0; default 0.45
  double min_edge_height_m = -1.0;  // metres, candidate edges must reach this
                                    // high; < 0: the camera height (mount.height);
                                    // default -1
  bool include_window_frames = true;  // list window-frame edges as candidates
                                      // (always non-frontier); default true
  int label_version = 2;            // 2: occlusion frontiers; 1: any frontier
                                    // cell within r_f (step 6); default 2
  double occlusion_radius_m = 0.15; // metres, r_occ: the ray to the hidden
                                    // cell must be blocked this close to the
                                    // base (version 2), >= 0; default 0.15
  bool silhouette_labels = false;   // version 2 also requires the edge to be
                                    // a silhouette (step 6); default false

  // Errors name the field: "cell_m: must be > 0 metres, got 0".
  Status Check() const;
};

// One candidate edge as seen at one frame (only visible edges are listed).
struct EdgeTruth {
  int id = 0;                 // VerticalEdge::id (CandidateVerticalEdges order)
  EdgeKind kind = EdgeKind::kConvexCorner;  // VerticalEdge::kind
  std::string owner;          // VerticalEdge::owner, e.g. "walls[0]"
  Eigen::Vector2d base{0, 0}; // metres, world (x, y) of the edge on the floor
  bool frontier = false;      // the label of options().label_version (DESIGN §4 step 5)
  bool frontier_v1 = false;   // version 1: a frontier cell within r_f of the base
  bool frontier_v2 = false;   // version 2: this edge hides unknown space beside a frontier cell
  bool silhouette = false;    // the edge is a silhouette from the camera (step 6), always computed
  double distance_m = 0.0;    // metres, camera centre to base on the floor plan
  // Pixels: projections of the lower and upper end of the part of the edge
  // that lies inside the image (distortion included).
  Eigen::Vector2d image_bottom{0, 0};
  Eigen::Vector2d image_top{0, 0};
};

struct FrameTruth {
  int frame = 0;                        // 0 for the first Observe()
  std::vector<EdgeTruth> visible_edges; // in candidate order
  int frontier_cells = 0;               // frontier cells of the robot's component
  int known_cells = 0;                  // known free cells (all components)
};

class Oracle {
 public:
  // Errors: options.Check(), intrinsics.Check(), mount.Check(),
  // "oracle: the world has no floor polygon", "oracle: grid of W x H cells is
  // too large: raise cell_m".
  static Result<Oracle> Create(const worlds::World& world, const CameraIntrinsics& intrinsics,
                               const CameraMount& mount, const OracleOptions& options = {});

  // Move-only: the known space is state; copying it by accident (cv::Mat
  // copies share pixels) would be a bug.
  Oracle(Oracle&&) = default;
  Oracle& operator=(Oracle&&) = default;
  Oracle(const Oracle&) = delete;
  Oracle& operator=(const Oracle&) = delete;

  // Adds the view from `base_pose` to the known space, then labels the
  // candidate edges visible from it. Frames are numbered from 0 in call order.
  // A pose with a non-finite field sees nothing (the frame still counts).
  FrameTruth Observe(const Pose2& base_pose);
  // Forgets all known space; the next Observe() is frame 0 again.
  void Reset();

  // --- Grid (see the file comment for the layout) ---
  int cols() const { return cols_; }
  int rows() const { return rows_; }
  double cell_m() const { return options_.cell_m; }
  const Eigen::Vector2d& grid_origin() const { return origin_; }  // metres, corner of cell (0,0)
  // Cell (col, row) holding a world point; may lie outside the grid.
  Eigen::Vector2i CellOf(const Eigen::Vector2d& point_in_world) const;
  Eigen::Vector2d CellCenter(int col, int row) const;
  bool InGrid(int col, int row) const { return col >= 0 && row >= 0 && col < cols_ && row < rows_; }

  // --- Masks, CV_8UC1, rows x cols ---
  // 0 free, 255 occupied, 128 outside the building (centre outside the floor).
  const cv::Mat& occupancy() const { return occupancy_; }
  const cv::Mat& traversable() const { return traversable_; }  // 255 traversable
  const cv::Mat& known() const { return known_; }              // 255 known free
  // 255 at the frontier cells of the robot's component at the last Observe()
  // (all zero before the first one).
  cv::Mat FrontierMask() const;

  // --- Geometry ---
  const std::vector<worlds::VerticalEdge>& candidate_edges() const { return edges_; }
  const std::vector<worlds::Footprint>& footprints() const { return footprints_; }
  const OracleOptions& options() const { return options_; }
  const CameraIntrinsics& intrinsics() const { return intrinsics_; }
  const CameraMount& mount() const { return mount_; }
  // Bearings of the field of view relative to the camera heading, radians:
  // left border (> 0, counter-clockwise) and right border (> 0, clockwise).
  double fov_left() const { return fov_left_; }
  double fov_right() const { return fov_right_; }
  int frames_observed() const { return frame_; }

  // Exact 2-D visibility test used for edges: true when the open segment
  // from `from` to `to` crosses no footprint.
  bool SegmentClear(const Eigen::Vector2d& from, const Eigen::Vector2d& to) const;

 private:
  Oracle() = default;
  void BuildGrid();
  void ComputeTraversable();
  void MarkVisible(const Eigen::Vector2d& camera, double yaw, std::vector<int>* newly_known);
  void UpdateFrontier(const std::vector<int>& newly_known);
  bool IsFrontierCandidate(int index) const;
  int RobotComponent(const Eigen::Vector2d& base) const;
  bool ProjectEdge(const Eigen::Isometry3d& cam_from_world, const worlds::VerticalEdge& edge,
                   Eigen::Vector2d* bottom, Eigen::Vector2d* top) const;
  bool InsideImage(const Eigen::Vector3d& point_in_cam, Eigen::Vector2d* pixel) const;
  // Step 6's silhouette test of the edge at `base` from `camera`.
  bool Silhouette(const Eigen::Vector2d& camera, double yaw, const Eigen::Vector2d& base) const;
  // Version 2 test for the cell `unknown_index` behind frontier cells near `base`.
  bool HiddenBy(const Eigen::Vector2d& camera, double yaw, int unknown_index,
                const Eigen::Vector2d& base) const;

  std::vector<Eigen::Vector2d> floor_;  // the floor polygon
  CameraIntrinsics intrinsics_;
  CameraMount mount_;
  OracleOptions options_;
  double fov_left_ = 0.0, fov_right_ = 0.0;
  Eigen::Vector2d norm_lo_{0, 0}, norm_hi_{0, 0};  // undistorted image bounds

  std::vector<worlds::Footprint> footprints_;
  std::vector<Eigen::Vector4d> footprint_bounds_;  // min x, min y, max x, max y
  std::vector<worlds::VerticalEdge> edges_;

  Eigen::Vector2d origin_{0, 0};
  int cols_ = 0, rows_ = 0;
  cv::Mat occupancy_, traversable_, known_, frontier_candidate_;
  cv::Mat components_;  // CV_32S, traversable components (4-connected), 0 = none
  std::vector<int> cell_poly_start_, cell_polys_;  // CSR: footprints overlapping a cell
  std::vector<int> frontier_per_component_;
  std::vector<uint32_t> stamp_;
  uint32_t stamp_now_ = 0;
  int known_count_ = 0;
  int frame_ = 0;
  int robot_component_ = 0;
};

}  // namespace monofrontier::oracle
