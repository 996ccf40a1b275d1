#pragma once
// The project's own floor / wall / ceiling network (segment.backend learned),
// shipped as models/segnet_fwc.onnx. Its contract: input 1x3x120x160 RGB,
// x' = (x - 127.5) / 127.5; output 1x4xhxw raw logits, channels 0 other,
// 1 floor, 2 wall, 3 ceiling (segment_classes.h). The softmax probabilities
// are brought back to the image by class_upsampling.h (bilinear by default;
// guided follows image edges at 8 ms more), floor is removed more than
// horizon_margin_deg above the horizon when the pose hint gives one, and by
// default the floor mask is the classical colour model's with the network's
// floor log-odds added to its colour evidence (fusion classical: its boundary
// DP puts the floor edge on image edges). The result carries labels, class
// probabilities and the ceiling mask.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "popslam/core/enum_names.h"
#include "popslam/core/error.h"
#include "popslam/segment/classical_segmenter.h"
#include "popslam/segment/onnx_segmenter.h"

namespace popslam {

enum class ClassUpsampling { kBilinear, kGuided };
constexpr std::array<EnumName<ClassUpsampling>, 2> enum_names(ClassUpsampling) {
  return {{{"bilinear", ClassUpsampling::kBilinear}, {"guided", ClassUpsampling::kGuided}}};
}

/// How the floor mask is made: the network's floor probability alone, or
/// the classical colour model and boundary DP with that probability as a
/// prior (FloorPrior in classical_segmenter.h: network seeds for the colour
/// models, network log-odds added to the colour LLR, boundary on image edges).
enum class LearnedFusion { kNone, kClassical };
constexpr std::array<EnumName<LearnedFusion>, 2> enum_names(LearnedFusion) {
  return {{{"none", LearnedFusion::kNone}, {"classical", LearnedFusion::kClassical}}};
}

struct LearnedSegmenterOptions {
  std::string model;
  int input_width = 160;
  int input_height = 120;
  std::vector<double> mean{127.5, 127.5, 127.5};
  std::vector<double> scale{127.5, 127.5, 127.5};
  ClassUpsampling upsampling = ClassUpsampling::kBilinear;
  // 8 px at 640x480: two network pixels of the 4x upsampling, so each window
  // spans the bilinear blur of an edge on both sides.
  int guided_radius = 8;
  // Grey in [0, 1]: an edge of ~0.03 (8 grey levels) std within a window is
  // followed, fainter variation (noise, texture) is smoothed over.
  double guided_eps = 1e-3;
  double threshold = 0.5;
  double horizon_margin_deg = 2.0;
  LearnedFusion fusion = LearnedFusion::kClassical;
  double fusion_weight = 1.0;
  bool fusion_seeds = false;
  double fusion_seed_probability = 0.8;

  template <class V>
  void visit(V& v) {
    v("model", model, "path of the .onnx file (empty = the shipped models/segnet_fwc.onnx: $POPSLAM_MODEL_DIR, <exe>/../share/popslam/models, the source tree's models/)");
    v("input_width", input_width, "network input width [px]");
    v("input_height", input_height, "network input height [px]");
    v("mean", mean, "per-channel mean subtracted from 0..255 RGB values");
    v("scale", scale, "per-channel divisor applied after the mean");
    v("upsampling", upsampling, "class probabilities to image resolution: bilinear | guided (edge-aware, grey image as guide)");
    v("guided_radius", guided_radius, "guided upsampling: window radius [px, image resolution]");
    v("guided_eps", guided_eps, "guided upsampling: regularisation (grey in [0, 1], squared); larger = smoother, fewer edges followed");
    v("threshold", threshold, "floor mask where the floor probability exceeds this");
    v("horizon_margin_deg", horizon_margin_deg, "with a pose hint, no floor more than this above the horizon [deg] (negative = off)");
    v("fusion", fusion, "floor mask: none (network alone) | classical (colour model + boundary DP of segment.classical with the network as prior)");
    v("fusion_weight", fusion_weight, "fusion classical: weight of the network's floor log-odds in the colour LLR");
    v("fusion_seeds", fusion_seeds, "fusion classical: the colour models seeded by the network (true) or by the image's own bottom-centre seeds (false)");
    v("fusion_seed_probability", fusion_seed_probability, "fusion classical: colour models seeded where the network's floor probability is above this (floor) or below 1 - this (other)");
  }
  void check() const;
  /// The onnx backend's options for this network (class lists of the contract).
  OnnxSegmenterOptions network_options(const std::string& model_path) const;
};

class GroundSegmenter;
/// Throws InputError when the model is missing, corrupt or breaks the
/// contract (not N x 4 x h x w). classical: the colour model of fusion classical.
std::unique_ptr<GroundSegmenter> make_learned_segmenter(const LearnedSegmenterOptions& opt,
                                                        const ClassicalSegmenterOptions& classical = {});

}  // namespace popslam
