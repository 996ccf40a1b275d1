#pragma once
// Object tops of the single-image pop-up against exact ground truth
// (`popslam eval-tops`): random rendered indoor scenes with furniture, doors,
// baseboards and posters (synth/segmentation_samples.h, a seed apart from
// the segmenter's training and validation sets), each popped up at its true
// pose. Every popped wall is matched to the scene face its foot stands on:
// a box face (an object: desk, cabinet, shelf) or a room wall (doors and
// baseboards belong to it). A wall the pop-up cut below its full height is a
// top; it is right when it lies within match_tol of the face's true top (a
// room wall cut at its own top, a wall-ceiling line, is right too; recall
// counts the objects' tops).
#include <functional>
#include <string>
#include <vector>

#include "popslam/eval/popup_eval.h"
#include "popslam/lines/edge_selection.h"
#include "popslam/lines/line_detector.h"
#include "popslam/popup/popup_options.h"
#include "popslam/segment/ground_segmenter.h"
#include "popslam/synth/segmentation_samples.h"

namespace popslam {

struct TopsEvalOptions {
  int count = 300;  // images
  // 4242: neither the shipped segmenter's training seed (7) nor its
  // validation seed (1001); rule design uses another (--seed).
  int seed = 4242;
  int width = 640, height = 480;  // the pop-up's pixel thresholds are set at 640x480
  PopupEvalGround ground = PopupEvalGround::kGt;  // gt: the rendered floor
  SegmentOptions segment;                         // backend when ground != gt
  // A cut within this of the true top is the object's top; further off it is
  // another line (a drawer, the top's far edge, a baseboard).
  double match_tol = 0.10;
  // A face's top counts as visible when at least this share of its top edge
  // above the popped wall's columns is in the image and unoccluded.
  double top_visible_fraction = 0.25;
  std::string overlay_dir;  // overlay_<id>.png and rgb_<id>.png of images with a wrong or missed top
  PopupOptions popup;
  LineDetectorOptions lines;
  EdgeSelectionOptions edges;
  VanishingPointOptions vp;
  synth::RandomSceneOptions scene;
};

/// One popped wall matched to the scene.
struct TopsEvalWall {
  int image = 0;
  bool object = false;        // on a box face (else a room wall, door or baseboard)
  bool top_visible = false;   // the face's top edge is seen above the wall's columns
  double true_top = 0;        // the face's top height [m]
  double cut = 0;             // the pop-up's top; 0 = not cut (full height)
  bool right = false;         // cut within match_tol of the face's top
};

struct TopsEvalReport {
  int images = 0;
  int walls = 0;            // popped walls matched to a scene face
  int unmatched = 0;        // popped walls on no vertical face (floor, a top)
  int object_faces = 0;     // ... on box faces
  int object_tops_visible = 0;
  int cuts = 0;             // walls cut below full height
  int right_cuts = 0;         // within match_tol of the face's top (objects and room walls)
  int right_object_cuts = 0;  // ... of them on object faces
  int room_walls = 0;
  int room_walls_cut_low = 0;  // room walls cut below their true height - match_tol
  std::vector<double> height_errors;  // |cut - true top| of the right object cuts [m]
  double labelled_sum = 0;            // sum over images of the labelled share
  double precision() const { return cuts ? double(right_cuts) / cuts : 0.0; }
  double recall() const { return object_tops_visible ? double(right_object_cuts) / object_tops_visible : 0.0; }
  std::vector<TopsEvalWall> rows;
};

TopsEvalReport evaluate_tops(const TopsEvalOptions& opt, const std::function<void(int, int)>& progress = {});

/// The report as text lines (what the command prints).
std::string format_tops_report(const TopsEvalReport& r);

}  // namespace popslam
