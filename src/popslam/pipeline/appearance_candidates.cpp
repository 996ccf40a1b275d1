#include "popslam/pipeline/appearance_candidates.h"

#include <spdlog/spdlog.h>

#include <cstdlib>

#include "popslam/segment/shipped_model.h"

namespace popslam {

namespace {
// Consecutive keyframes of a revisit match old keyframes a few apart (the
// camera retraces its path at about the old speed): "near the same old
// keyframe" is within this many of the previous query's candidate.
constexpr int kGroupWindow = 3;

KeyframeDatabaseOptions database_options(const LoopClosureOptions& lo) {
  KeyframeDatabaseOptions o;
  o.min_id_gap = lo.min_gap_keyframes;
  return o;
}
}  // namespace

AppearanceCandidates::AppearanceCandidates(const LoopClosureOptions& lo)
    : lo_(lo),
      vocabulary_(Vocabulary::load(lo.vocabulary.empty() ? find_shipped_model(kShippedVocabularyFile) : lo.vocabulary)),
      db_(database_options(lo)) {}

std::optional<PlaceMatch> AppearanceCandidates::next(int id, const cv::Mat& descriptors,
                                                     SlamStats::AppearanceLoops& stats) {
  std::vector<std::pair<int, int>> streak;
  std::optional<PlaceMatch> best;
  int best_run = 0;
  if (!descriptors.empty()) {
    const BowVector bow = vocabulary_.transform(descriptors);
    ++stats.queries;
    bool scored = false;
    for (const PlaceMatch& m : db_.query_normalized(bow, id)) {
      if (m.score < lo_.min_score) continue;
      scored = true;
      int run = 1;
      for (const auto& [old, n] : streak_)
        if (std::abs(m.id - old) <= kGroupWindow) run = std::max(run, n + 1);
      streak.emplace_back(m.id, run);
      if (run >= lo_.consistency && (!best || m.score > best->score)) {
        best = m;
        best_run = run;
      }
    }
    if (scored) ++stats.scored;
    db_.add(id, bow);
  }
  if (spdlog::should_log(spdlog::level::debug) && !streak.empty())
    spdlog::debug("kf {} appearance: {} candidate(s) at min_score, best consistent {}", id, streak.size(),
                  best ? fmt::format("kf {} (score {:.2f}, {} keyframes in a row)", best->id, best->score, best_run)
                       : std::string("none yet"));
  streak_ = std::move(streak);  // a keyframe without candidates ends every streak
  return best;
}

}  // namespace popslam
