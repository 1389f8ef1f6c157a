#pragma once

// The pictures of a run folder (harness/README.md "Output folder") drawn
// while the run is scored: the overlays of detector tracks on true edges and
// the detector's decisions in the sparse map's plan.

#include <vector>

#include <opencv2/core.hpp>

#include "core/status.h"
#include "dataset/dataset.h"
#include "detector/detector.h"
#include "oracle/oracle.h"
#include "scoring/run_score.h"
#include "worlds/world.h"

namespace monofrontier::report {

// Half-size overlay of frame `frame`: true edges thin (green frontier,
// brown not), detector tracks thick with their label colour and P(frontier).
cv::Mat DrawOverlay(const cv::Mat& rgb, const std::vector<dataset::EdgeRecord>& edges,
                    const std::vector<detector::TrackState>& tracks, int frame);

// Fig. 5 of the paper puts the detector's frontiers in the sparse map's
// plan: the first track method's (scoring::MethodKind::kTrack) decision on
// each oracle edge its tracks followed, drawn into `image` (a plan of
// `world` at worlds::PlanImageOptions{}) at the edge's base (filled green:
// called frontier, filled brown: called non-frontier; a red ring when the
// decision is wrong). Nothing is drawn when `record` has no track method.
Status DrawTrackDecisions(const scoring::RunRecord& record, const worlds::World& world,
                          const oracle::Oracle& oracle, cv::Mat* image);

}  // namespace monofrontier::report
