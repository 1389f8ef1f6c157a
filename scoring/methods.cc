#include "scoring/methods.h"

namespace monofrontier::scoring {

const std::vector<MethodInfo>& Methods() {
  static const std::vector<MethodInfo> kMethods = {
      {"crf", MethodKind::kTrack, "the detector as shipped: DIS flow, the shipped model"},
      {"crf_deepflow", MethodKind::kTrack, "the shipped detector with DeepFlow"},
      {"crf_farneback", MethodKind::kTrack, "the shipped detector with Farneback flow"},
      {"crf_dualtvl1", MethodKind::kTrack, "the shipped detector with Dual TV-L1 flow"},
      {"crf_floor_only", MethodKind::kTrack,
       "the shipped model with lambda_z2 = 0 (floor cue only)"},
      {"crf_flow_only", MethodKind::kTrack,
       "the shipped model with lambda_z1 = 0 (flow cue only)"},
      {"crf_oracle_floor", MethodKind::kTrack,
       "floor segmentation replaced by the renderer's true floor mask (ablation only)"},
      {"crf_oracle_lines", MethodKind::kTrack,
       "oracle ladder: stages 1-2 replaced by the oracle's visible edges, tracked by edge id"},
      {"crf_oracle_flow", MethodKind::kTrack,
       "oracle ladder: the exact flow from the rendered depth and the true poses"},
      {"crf_oracle_odometry", MethodKind::kTrack,
       "oracle ladder: the true camera poses instead of the noisy odometry"},
      {"crf_oracle_all", MethodKind::kTrack,
       "oracle ladder: lines, flow, floor and odometry all from ground truth (the ceiling)"},
      {"sparse_map", MethodKind::kMap,
       "the PTAM-like sparse-map baseline (baseline/), scored on the oracle's edges"},
      {"always_frontier", MethodKind::kSanity,
       "sanity check of the scoring: the crf tracks, every label \"frontier\""},
      {"random_labels", MethodKind::kSanity,
       "sanity check: the crf tracks with P(frontier) uniformly random per frame (seeded)"},
  };
  return kMethods;
}

const MethodInfo* FindMethod(std::string_view name) {
  for (const MethodInfo& m : Methods()) {
    if (name == m.name) return &m;
  }
  return nullptr;
}

bool IsMapMethod(std::string_view name) {
  const MethodInfo* m = FindMethod(name);
  return m != nullptr && m->kind == MethodKind::kMap;
}

std::string MethodNameList() {
  std::string list;
  for (const MethodInfo& m : Methods()) list += (list.empty() ? "" : ", ") + std::string(m.name);
  return list;
}

}  // namespace monofrontier::scoring
