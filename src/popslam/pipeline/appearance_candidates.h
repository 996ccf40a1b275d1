#pragma once
// Loop candidates by appearance (loop_closure.appearance): each keyframe's
// ORB descriptors become a bag-of-words vector (place/vocabulary.h), queried
// against the older keyframes' (place/keyframe_database.h) before it is
// added. A candidate is returned for verification when its score, normalised
// by the query's score against the keyframe before it, reaches min_score and
// the keyframes before the query had candidates near the same old keyframe
// for `consistency` keyframes in a row (a single look-alike is often a
// repeated texture; a revisit lasts several keyframes).
#include <opencv2/core.hpp>
#include <optional>
#include <utility>
#include <vector>

#include "popslam/pipeline/slam_options.h"
#include "popslam/pipeline/slam_stats.h"
#include "popslam/place/keyframe_database.h"
#include "popslam/place/vocabulary.h"

namespace popslam {

class AppearanceCandidates {
 public:
  /// Loads lo.vocabulary (the shipped one when empty): InputError naming the
  /// file when it is missing or corrupt.
  explicit AppearanceCandidates(const LoopClosureOptions& lo);

  /// Queries keyframe id (ids increase) and adds it; the consistent
  /// candidate with the best normalised score, if any.
  std::optional<PlaceMatch> next(int id, const cv::Mat& descriptors, SlamStats::AppearanceLoops& stats);

 private:
  const LoopClosureOptions& lo_;
  Vocabulary vocabulary_;
  KeyframeDatabase db_;
  std::vector<std::pair<int, int>> streak_;  // the previous query's candidates: (old id, keyframes in a row)
};

}  // namespace popslam
