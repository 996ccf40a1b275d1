#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "popslam/core/yaml_config.h"
#include "popslam/lines/edge_selection.h"
#include "popslam/lines/line_detector.h"

using namespace popslam;

namespace {
LineSegment H(double u0, double u1, double v = 100) { return {{u0, v}, {u1, v}}; }
}  // namespace

TEST(CoverageAndOverlap, HandMadeIntervals) {
  EXPECT_DOUBLE_EQ(horizontal_overlap(H(0, 100), H(90, 200)), 10);
  EXPECT_DOUBLE_EQ(horizontal_overlap(H(0, 100), H(150, 200)), 0);
  EXPECT_DOUBLE_EQ(horizontal_overlap(H(100, 0), H(20, 30)), 10);  // orientation ignored
  EXPECT_DOUBLE_EQ(horizontal_coverage({}), 0);
  EXPECT_DOUBLE_EQ(horizontal_coverage({H(0, 100), H(90, 200), H(300, 310)}), 210);
  EXPECT_DOUBLE_EQ(marginal_gain(H(50, 250), {H(0, 100), H(200, 220)}), 130);
  // Slanted edges count by their horizontal extent only.
  EXPECT_DOUBLE_EQ(horizontal_coverage({LineSegment{{10, 0}, {40, 40}}}), 30);
}

// Appendix: F is monotone and submodular. Checked on random interval sets
// (seeded) for chains S1 c S2 and every e.
TEST(CoverageAndOverlap, MonotoneAndSubmodular) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 640), len(5, 200);
  for (int trial = 0; trial < 200; ++trial) {
    LineSegments V;
    for (int i = 0; i < 8; ++i) {
      const double a = u(rng);
      V.push_back(H(a, a + len(rng)));
    }
    LineSegments S1(V.begin(), V.begin() + 3), S2(V.begin(), V.begin() + 6);
    EXPECT_LE(horizontal_coverage(S1), horizontal_coverage(S2) + 1e-9);  // monotone
    for (int e = 6; e < 8; ++e) {
      const double g1 = marginal_gain(V[e], S1), g2 = marginal_gain(V[e], S2);
      EXPECT_GE(g1 + 1e-9, g2);  // diminishing returns
      EXPECT_GE(g2, -1e-9);
      LineSegments S1e = S1;
      S1e.push_back(V[e]);
      EXPECT_NEAR(g1, horizontal_coverage(S1e) - horizontal_coverage(S1), 1e-9);
    }
  }
}

TEST(Greedy, PicksLargestGainThenRespectsOverlap) {
  // Gains from {}: A 100, B 110, C 100 -> B first. C then overlaps B by 60
  // (>= 20, infeasible); A overlaps B by 10 (feasible, gain 90) -> A.
  const LineSegments V{H(0, 100), H(90, 200), H(50, 150)};
  const std::vector<int> s = greedy_select(V, 20);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0], 1);
  EXPECT_EQ(s[1], 0);
}

TEST(Greedy, OverlapAtThresholdIsInfeasible) {
  // O = 30 >= 20: only the longer one.
  EXPECT_EQ(greedy_select({H(0, 100), H(70, 170)}, 20), (std::vector<int>{0}));
  EXPECT_EQ(greedy_select({H(0, 100), H(70, 170)}, 31).size(), 2u);
  EXPECT_TRUE(greedy_select({}, 20).empty());
}

TEST(Greedy, ZeroGainEdgeIsNotAdded) {
  // The short edge lies inside the long one with overlap 10 < 20: feasible
  // but adds no coverage, so the greedy stops.
  EXPECT_EQ(greedy_select({H(0, 100), H(40, 50)}, 20), (std::vector<int>{0}));
}

// The appendix bound F(greedy) >= OPT / (k + 1), k = number of conflicting
// pairs, against brute force on random small sets (and feasibility always).
TEST(Greedy, MeetsTheMatroidBoundAgainstBruteForce) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 400), len(10, 150);
  int strictly_optimal = 0;
  for (int trial = 0; trial < 100; ++trial) {
    LineSegments V;
    for (int i = 0; i < 9; ++i) {
      const double a = u(rng);
      V.push_back(H(a, a + len(rng)));
    }
    const double d = 20;
    int k = 0;
    for (size_t i = 0; i < V.size(); ++i)
      for (size_t j = i + 1; j < V.size(); ++j) k += horizontal_overlap(V[i], V[j]) >= d;
    double opt = 0;
    for (int mask = 0; mask < (1 << V.size()); ++mask) {
      LineSegments S;
      bool ok = true;
      for (size_t i = 0; i < V.size() && ok; ++i) {
        if (!(mask >> i & 1)) continue;
        for (const auto& s : S) ok = ok && horizontal_overlap(s, V[i]) < d;
        S.push_back(V[i]);
      }
      if (ok) opt = std::max(opt, horizontal_coverage(S));
    }
    LineSegments G;
    for (int i : greedy_select(V, d)) {
      for (const auto& g : G) EXPECT_LT(horizontal_overlap(g, V[i]), d);
      G.push_back(V[i]);
    }
    const double f = horizontal_coverage(G);
    EXPECT_GE(f, opt / (k + 1) - 1e-9);
    EXPECT_LE(f, opt + 1e-9);
    strictly_optimal += f >= opt - 1e-9;
  }
  // Not a bound, a sanity figure: the greedy is optimal on most small sets.
  EXPECT_GT(strictly_optimal, 50);
}

namespace {
// Ground below a two-edge boundary (a corner): (0,300)-(320,250)-(639,320).
cv::Mat corner_mask() {
  cv::Mat m(480, 640, CV_8UC1, cv::Scalar(0));
  std::vector<cv::Point> poly{{0, 300}, {320, 250}, {639, 320}, {639, 479}, {0, 479}};
  cv::fillPoly(m, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255));
  return m;
}
double dist_to_line(const Eigen::Vector2d& p, Eigen::Vector2d a, Eigen::Vector2d b) {
  const Eigen::Vector2d d = (b - a).normalized();
  return std::abs(d.x() * (p.y() - a.y()) - d.y() * (p.x() - a.x()));
}
}  // namespace

TEST(SelectGroundEdges, RecoversACornerFromBrokenPiecesAndClutter) {
  const Eigen::Vector2d L(0, 300), C(320, 250), R(639, 320);
  auto on = [](Eigen::Vector2d a, Eigen::Vector2d b, double t0, double t1) {
    return LineSegment{a + t0 * (b - a), a + t1 * (b - a)};
  };
  LineSegments lines{
      on(L, C, 0.05, 0.45), on(L, C, 0.48, 0.98),  // left wall edge, broken
      on(C, R, 0.02, 0.60), on(C, R, 0.62, 0.97),  // right wall edge, broken
      {{200, 100}, {400, 110}},                    // far above: not in I_close
      {{300, 200}, {302, 270}},                    // vertical door edge
      {{250, 265}, {330, 262}},                    // near the boundary but overlaps both
      {{20, 400}, {25, 380}},                      // short, steep
  };
  const EdgeSelection sel = select_ground_edges(lines, corner_mask());
  EXPECT_TRUE(sel.diag.warnings.empty());
  ASSERT_EQ(sel.edges.size(), 2u);
  EXPECT_LT(sel.edges[0].p0.x(), sel.edges[1].p0.x());  // left to right
  // Each edge lies on its true boundary line within 2 px (rasterised mask).
  for (const auto& p : {sel.edges[0].p0, sel.edges[0].p1}) EXPECT_LT(dist_to_line(p, L, C), 2.0);
  for (const auto& p : {sel.edges[1].p0, sel.edges[1].p1}) EXPECT_LT(dist_to_line(p, C, R), 2.0);
  // Bound at the corner (gap 0.02 |LC| + 0.02 |CR| = 13 px < bind 15 px) and
  // extended to both borders: full width coverage.
  EXPECT_LT((sel.edges[0].p1 - sel.edges[1].p0).norm(), 1e-9);
  EXPECT_NEAR(sel.edges[0].p0.x(), 0.0, 1e-6);
  EXPECT_NEAR(sel.edges[1].p1.x(), 639.0, 1e-6);
  EXPECT_NEAR(sel.diag.coverage_px, 639.0, 1e-6);
  EXPECT_FALSE(sel.boundary.empty());
}

TEST(SelectGroundEdges, AngleToAVanishingPoint) {
  const LineSegment s{{100, 100}, {200, 200}};  // midpoint (150, 150), direction (1, 1)
  EXPECT_NEAR(angle_to_vanishing_point(s, Eigen::Vector3d(400, 400, 1)), 0.0, 1e-6);   // on its line
  EXPECT_NEAR(angle_to_vanishing_point(s, Eigen::Vector3d(-800, -800, -2)), 0.0, 1e-6);  // same point, scaled
  EXPECT_NEAR(angle_to_vanishing_point(s, Eigen::Vector3d(1, 1, 0)), 0.0, 1e-6);       // at infinity along it
  EXPECT_NEAR(angle_to_vanishing_point(s, Eigen::Vector3d(300, 0, 1)), 90.0, 1e-6);    // (150, -150): perpendicular
  EXPECT_NEAR(angle_to_vanishing_point(s, Eigen::Vector3d(1, 0, 0)), 45.0, 1e-6);
}

// A segment on the ground boundary that points at the vertical vanishing
// point (a box corner seen from above leans ~20 deg off image-vertical, so
// vertical_deg keeps it) is dropped when the attitude is known.
TEST(SelectGroundEdges, DropsSegmentsThroughTheVerticalVanishingPoint) {
  cv::Mat m(480, 640, CV_8UC1, cv::Scalar(255));
  // Non-ground wedge right of the line (480, 410) - (590, 110), above the
  // line (200, 290) - (480, 410): the floor boundary of a box's two sides.
  std::vector<cv::Point> poly{{200, 290}, {480, 410}, {590, 110}, {590, 0}, {200, 0}};
  cv::fillPoly(m, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(0));
  const LineSegments lines{{{200, 290}, {480, 410}}, {{480, 410}, {590, 110}}};
  // The second line extended downwards: the vertical VP below the image.
  const Eigen::Vector2d a(480, 410), b(590, 110);
  const Eigen::Vector2d vp2 = a + 2.0 * (a - b);
  const Eigen::Vector3d vp(vp2.x(), vp2.y(), 1.0);
  EdgeSelectionOptions opt;
  opt.extend_px = 0;  // keep the edges as given
  const EdgeSelection without = select_ground_edges(lines, m, opt);
  const EdgeSelection with = select_ground_edges(lines, m, opt, &vp);
  EXPECT_EQ(without.diag.n_non_vertical, 2);
  EXPECT_EQ(without.edges.size(), 2u);
  EXPECT_EQ(with.diag.n_non_vertical, 1);
  ASSERT_EQ(with.edges.size(), 1u);
  EXPECT_LT((with.edges[0].p1 - Eigen::Vector2d(480, 410)).norm(), 2.0);
}

TEST(SelectGroundEdges, BadInputGivesEmptyResultWithWarning) {
  const LineSegments lines{{{0, 300}, {300, 252}}};
  for (const cv::Mat& m : {cv::Mat(), cv::Mat(480, 640, CV_8UC1, cv::Scalar(0)),
                           cv::Mat(480, 640, CV_8UC1, cv::Scalar(255)),
                           cv::Mat(480, 640, CV_32F, cv::Scalar(1))}) {
    const EdgeSelection s = select_ground_edges(lines, m);
    EXPECT_TRUE(s.empty());
    EXPECT_FALSE(s.diag.warnings.empty());
  }
  const EdgeSelection none = select_ground_edges({}, corner_mask());
  EXPECT_TRUE(none.empty());
  EXPECT_FALSE(none.diag.warnings.empty());
  const double nan = std::nan("");
  const EdgeSelection bad = select_ground_edges({{{nan, 1}, {2, 3}}, {{5000, 300}, {6000, 300}}}, corner_mask());
  EXPECT_TRUE(bad.empty());
  EXPECT_FALSE(bad.diag.warnings.empty());
}

// Real corridor images with their ground masks: every selected edge satisfies
// I_ovlp, lies near the mask boundary, and the edges cover most of the
// boundary's horizontal extent.
TEST(SelectGroundEdges, RealCorridorSamples) {
  for (const char* id : {"0050", "0115", "0185", "0700"}) {
    const std::string dir = POPSLAM_SHARED_DIR "/data/popup_corridor_samples/";
    const cv::Mat img = cv::imread(dir + "rgb_" + id + ".png");
    const cv::Mat mask = cv::imread(dir + "label_" + id + ".png", cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(img.empty() || mask.empty()) << id;
    const EdgeSelectionOptions opt;
    const EdgeSelection sel = select_ground_edges(detect_lines(img), mask, opt);
    ASSERT_FALSE(sel.empty()) << id;
    for (size_t i = 0; i < sel.edges.size(); ++i) {
      EXPECT_LE(sel.edges[i].p0.x(), sel.edges[i].p1.x());
      if (i > 0) {
        EXPECT_LE(sel.edges[i - 1].u_min(), sel.edges[i].u_min());
        EXPECT_LT(horizontal_overlap(sel.edges[i - 1], sel.edges[i]), opt.overlap_px);
      }
    }
    double lo = 1e9, hi = -1e9;
    for (const auto& p : sel.boundary) lo = std::min(lo, p.x()), hi = std::max(hi, p.x());
    // Measured 0.79-1.05 on the four samples (LSD and FLD; > 1 where edges
    // are extended past xi to the border); a missed wall drops it below 0.6.
    EXPECT_GT(sel.diag.coverage_px, 0.75 * (hi - lo)) << id;
  }
}

TEST(ExampleConfig, LinesAndEdgesReadBackAsDefaults) {
  const std::string path = POPSLAM_SOURCE_DIR "/configs/segment_lines.yaml";
  const YAML::Node root = YAML::LoadFile(path);
  LineDetectorOptions l;
  l.method = LineMethod::kLsd;  // must be overwritten by the file
  YamlReader rl(root["lines"], path);
  l.visit(rl);
  rl.finish();
  EXPECT_EQ(l.method, LineDetectorOptions{}.method);
  EdgeSelectionOptions e;
  e.overlap_px = -1;
  YamlReader re(root["edges"], path);
  e.visit(re);
  re.finish();
  EXPECT_DOUBLE_EQ(e.overlap_px, 20.0);  // the original release's interval_overlap_thre
  EXPECT_DOUBLE_EQ(e.close_px, 50.0);
  EXPECT_NO_THROW(e.check());
}

// Searching only the band around xi finds about the same selection on the
// real corridor images (coverage within 10 % of the width: FLD's Canny
// hysteresis changes slightly at the ROI edge).
TEST(SelectGroundEdges, RoiDetectionMatchesFullImage) {
  for (const char* id : {"0050", "0115", "0185", "0700"}) {
    const std::string dir = POPSLAM_SHARED_DIR "/data/popup_corridor_samples/";
    const cv::Mat img = cv::imread(dir + "rgb_" + id + ".png", cv::IMREAD_GRAYSCALE);
    const cv::Mat mask = cv::imread(dir + "label_" + id + ".png", cv::IMREAD_GRAYSCALE);
    const EdgeSelectionOptions opt;
    const cv::Rect roi = boundary_roi(ground_boundary_curve(mask), img.size(), opt.close_px);
    ASSERT_GT(roi.area(), 0);
    const EdgeSelection full = select_ground_edges(detect_lines(img), mask, opt);
    const EdgeSelection part = select_ground_edges(detect_lines(img, {}, roi), mask, opt);
    EXPECT_NEAR(part.diag.coverage_px, full.diag.coverage_px, 0.1 * img.cols) << id;
  }
  EXPECT_TRUE(boundary_roi({}, {640, 480}, 50).empty());
}

// An object with floor visible all around it (a cabinet seen from above, TUM
// fr3/cabinet): the ground region is the whole image minus a hole. Its outer
// contour is the image border (dropped), so xi must come from the hole, and
// the object's foot is selected.
TEST(SelectGroundEdges, ObjectSurroundedByFloorGivesItsFoot) {
  cv::Mat mask(480, 640, CV_8U, cv::Scalar(255));
  cv::rectangle(mask, cv::Point(200, 150), cv::Point(450, 330), cv::Scalar(0), cv::FILLED);
  const std::vector<Eigen::Vector2d> xi = ground_boundary_curve(mask);
  ASSERT_FALSE(xi.empty());
  for (const auto& p : xi) {  // every point on the hole's outline (within the closing / raster: 2 px)
    const double dx = std::min(std::abs(p.x() - 200), std::abs(p.x() - 450));
    const double dy = std::min(std::abs(p.y() - 150), std::abs(p.y() - 330));
    EXPECT_LT(std::min(dx, dy), 2.0) << p.transpose();
  }
  const LineSegments lines{{{205, 331}, {445, 331}}, {{210, 149}, {440, 149}}};  // foot and top
  const EdgeSelection sel = select_ground_edges(lines, mask);
  ASSERT_FALSE(sel.edges.empty());
  EXPECT_NEAR(sel.edges[0].p0.y(), 331, 2.0);
  // Holes below the area threshold are ignored (a speck is not an object).
  EdgeSelectionOptions opt;
  opt.min_hole_fraction = 1.0;
  EXPECT_TRUE(ground_boundary_curve(mask, opt.closing_kernel, opt.curve_border_px, opt.min_hole_fraction).empty());
}

// The ceiling version: the corner mask turned upside down is a ceiling
// above a two-edge boundary (0,179)-(320,229)-(639,159).
TEST(SelectCeilingEdges, MirrorOfTheGroundSelectionAndNoLampEdges) {
  cv::Mat ceiling;
  cv::flip(corner_mask(), ceiling, 0);
  const Eigen::Vector2d L(0, 179), C(320, 229), R(639, 159);
  const auto on = [](Eigen::Vector2d a, Eigen::Vector2d b, double t0, double t1) {
    return LineSegment{a + t0 * (b - a), a + t1 * (b - a)};
  };
  const LineSegments walls{on(L, C, 0.05, 0.95), on(C, R, 0.05, 0.95)};
  // A lamp's or tile's edge parallel to the left boundary 20 px above it and
  // longer: in I_close, ceiling "behind" it, but ceiling on both sides too.
  const LineSegment lamp{Eigen::Vector2d(0, 159), Eigen::Vector2d(330, 211)};
  CeilingEdgeOptions no_pieces;
  no_pieces.boundary_tol_px = 0;
  const EdgeSelection sel = select_ceiling_edges({walls[0], walls[1], lamp}, ceiling, {}, nullptr, no_pieces);
  ASSERT_EQ(sel.edges.size(), 2u);
  for (const auto& p : {sel.edges[0].p0, sel.edges[0].p1}) EXPECT_LT(dist_to_line(p, L, C), 2.0);
  for (const auto& p : {sel.edges[1].p0, sel.edges[1].p1}) EXPECT_LT(dist_to_line(p, C, R), 2.0);
  // Without the wall-below test the longer lamp line wins the left side.
  CeilingEdgeOptions no_test = no_pieces;
  no_test.wall_below_px = 0;
  const EdgeSelection lax = select_ceiling_edges({walls[0], walls[1], lamp}, ceiling, {}, nullptr, no_test);
  bool lamp_taken = false;
  for (const auto& e : lax.edges) lamp_taken |= dist_to_line(e.p0, lamp.p0, lamp.p1) < 2.0 && e.u_max() > 100;
  EXPECT_TRUE(lamp_taken);
  // The mirror property: the same as the ground selection of the flipped
  // input, flipped back.
  const auto flip = [](const Eigen::Vector2d& p) { return Eigen::Vector2d(p.x(), 479.0 - p.y()); };
  EdgeSelectionOptions mirror;
  mirror.min_hole_fraction = 1.0;
  mirror.non_ground_above_px = no_pieces.wall_below_px;
  const EdgeSelection g = select_ground_edges({{flip(walls[0].p0), flip(walls[0].p1)}, {flip(walls[1].p0), flip(walls[1].p1)},
                                               {flip(lamp.p0), flip(lamp.p1)}},
                                              corner_mask(), mirror);
  ASSERT_EQ(g.edges.size(), sel.edges.size());
  for (std::size_t k = 0; k < g.edges.size(); ++k) {
    EXPECT_LT((flip(g.edges[k].p0) - sel.edges[k].p0).norm(), 1e-9);
    EXPECT_LT((flip(g.edges[k].p1) - sel.edges[k].p1).norm(), 1e-9);
  }
  // No lines at all: the boundary's straight pieces are the candidates.
  const EdgeSelection pieces = select_ceiling_edges({}, ceiling);
  ASSERT_EQ(pieces.edges.size(), 2u);
  for (const auto& p : {pieces.edges[0].p0, pieces.edges[0].p1}) EXPECT_LT(dist_to_line(p, L, C), 2.0);
  for (const auto& p : {pieces.edges[1].p0, pieces.edges[1].p1}) EXPECT_LT(dist_to_line(p, C, R), 2.0);
  EXPECT_THROW(select_ceiling_edges({}, ceiling, {}, nullptr, CeilingEdgeOptions{.boundary_tol_px = -1}), Error);
}

// Post-processing merges collinear neighbours until none is left: a short
// piece of another slant between two halves of one floor line merges with
// one half first, and the result with the other (TUM cabinet keyframe 7,
// the FLD pieces of the cabinet's foot after the greedy step; the left
// half and the short piece differ by 13 deg, more than merge_angle_deg).
TEST(SelectGroundEdges, MergesCollinearNeighboursToTheEnd) {
  cv::Mat mask(480, 640, CV_8UC1, cv::Scalar(0));
  const std::vector<cv::Point> poly{{0, 314}, {164, 335}, {368, 362}, {479, 372}, {639, 380}, {639, 479}, {0, 479}};
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255));
  const LineSegments lines{{{164, 335}, {368, 359.3}}, {{368, 366.4}, {393, 363.7}}, {{393, 369.3}, {478.8, 372.1}}};
  EdgeSelectionOptions opt;
  opt.pre_merge = false;  // the pieces as the greedy step left them
  opt.extend_px = 0;
  const EdgeSelection sel = select_ground_edges(lines, mask, opt);
  ASSERT_EQ(sel.edges.size(), 1u);
  EXPECT_NEAR(sel.edges[0].p0.x(), 164, 1e-9);
  EXPECT_NEAR(sel.edges[0].p1.x(), 478.8, 1e-9);
}
