// eval/tops_eval.h: object tops of the single-image pop-up on random
// rendered rooms with exact ground truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "popslam/core/error.h"
#include "popslam/eval/tops_eval.h"

namespace popslam {
namespace {

TopsEvalOptions small(int count) {
  TopsEvalOptions o;
  o.count = count;
  o.seed = 4242;
  return o;
}

TEST(TopsEval, SameSeedSameReport) {
  const TopsEvalReport a = evaluate_tops(small(12)), b = evaluate_tops(small(12));
  EXPECT_EQ(format_tops_report(a), format_tops_report(b));
  ASSERT_EQ(a.rows.size(), b.rows.size());
  for (std::size_t i = 0; i < a.rows.size(); ++i) EXPECT_EQ(a.rows[i].cut, b.rows[i].cut);
}

TEST(TopsEval, RightTopsLieOnObjectFacesAtTheirHeight) {
  const TopsEvalReport r = evaluate_tops(small(60));
  EXPECT_EQ(r.images, 60);
  // The first 60 views of seed 4242 see object faces and their tops (26
  // faces, 20 tops visible when measured): the set tests what it claims to.
  EXPECT_GT(r.object_faces, 5);
  EXPECT_GT(r.object_tops_visible, 3);
  int right = 0, right_objects = 0, cuts = 0;
  for (const TopsEvalWall& w : r.rows) {
    cuts += w.cut > 0;
    right += w.right;
    right_objects += w.right && w.object;
    if (w.right) {
      EXPECT_LE(std::abs(w.cut - w.true_top), 0.10);
    }
    EXPECT_GT(w.true_top, 0.0);
  }
  EXPECT_EQ(cuts, r.cuts);
  EXPECT_EQ(right, r.right_cuts);
  EXPECT_EQ(right_objects, r.right_object_cuts);
  ASSERT_FALSE(r.height_errors.empty());
  // Rendered straight edges are found to a pixel: 1 px at 3 m with a
  // ~400 px focal length is under 1 cm, so the median right top is within
  // 2 cm of the truth (measured 1-2 mm).
  std::vector<double> e = r.height_errors;
  std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
  EXPECT_LT(e[e.size() / 2], 0.02);
}

TEST(TopsEval, NoRuleNoTop) {
  // With every rule that lowers a wall off, nothing is cut: the counts come
  // from the pop-up, not from the evaluator.
  TopsEvalOptions o = small(20);
  o.popup.bound_walls_by_floor = false;
  o.popup.bound_walls_by_lines = false;
  o.popup.share_tops_at_corners = false;
  const TopsEvalReport r = evaluate_tops(o);
  EXPECT_GT(r.walls, 0);
  EXPECT_EQ(r.cuts, 0);
  EXPECT_EQ(r.recall(), 0.0);
}

TEST(TopsEval, BadOptionsAreRefused) {
  TopsEvalOptions o = small(0);
  EXPECT_THROW(evaluate_tops(o), Error);
  o = small(1);
  o.match_tol = 0;
  EXPECT_THROW(evaluate_tops(o), Error);
}

}  // namespace
}  // namespace popslam
