#pragma once
// The selected ground-wall edges of the keyframes the report has images of
// (the run's edges/<stem>.json, io/keyframe_edges.h), for the strip's
// overlay: per keyframe index, {"size": [w, h], "lines": [[u0, v0, u1, v1,
// plane], ...]} in the input image's pixels (0.1 px: the thumbnails are
// 160 px wide).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace popslam {

/// keyframes: the indices into stems to read. A missing edges/ folder or a
/// missing file adds a note (the rest is shown); a file that is there but
/// malformed throws InputError naming it.
nlohmann::json edge_overlays(const std::string& run_dir, const std::vector<std::string>& stems,
                             const std::vector<int>& keyframes, std::vector<std::string>& notes);

}  // namespace popslam
