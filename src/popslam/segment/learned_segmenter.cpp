#include "popslam/segment/learned_segmenter.h"

#include <cmath>
#include <string>

#include "popslam/segment/class_upsampling.h"
#include "popslam/segment/classical_segmenter.h"
#include "popslam/segment/ground_segmenter.h"
#include "popslam/segment/segment_classes.h"
#include "popslam/segment/shipped_model.h"

namespace popslam {

void LearnedSegmenterOptions::check() const {
  try {
    network_options("-").check();  // sizes, mean, scale, threshold
  } catch (const Error& e) {
    std::string m = e.what();  // told as this block's keys
    if (m.rfind("segment.onnx", 0) == 0) m.replace(0, 12, "segment.learned");
    throw Error(m);
  }
  // A box filter radius: 256 px already smooths across a 640 px image.
  if (guided_radius < 1 || guided_radius > 256) throw Error("segment.learned.guided_radius must be in [1, 256]");
  if (!(guided_eps > 0) || !std::isfinite(guided_eps)) throw Error("segment.learned.guided_eps must be > 0");
  if (!std::isfinite(horizon_margin_deg) || horizon_margin_deg >= 90)
    throw Error("segment.learned.horizon_margin_deg must be < 90 (negative = off)");
  if (!(fusion_weight >= 0) || !std::isfinite(fusion_weight)) throw Error("segment.learned.fusion_weight must be >= 0");
  if (!(fusion_seed_probability > 0.5 && fusion_seed_probability < 1))
    throw Error("segment.learned.fusion_seed_probability must be in (0.5, 1)");
}

OnnxSegmenterOptions LearnedSegmenterOptions::network_options(const std::string& model_path) const {
  OnnxSegmenterOptions o;
  o.model = model_path;
  o.input_width = input_width;
  o.input_height = input_height;
  o.mean = mean;
  o.scale = scale;
  o.swap_rb = true;
  o.floor_classes = {kClassFloor};
  o.wall_classes = {kClassWall};
  o.ceiling_classes = {kClassCeiling};
  o.softmax = true;
  o.threshold = threshold;
  return o;
}

namespace {

class LearnedSegmenter : public GroundSegmenter {
 public:
  LearnedSegmenter(const LearnedSegmenterOptions& o, const ClassicalSegmenterOptions& classical)
      : opt_(o),
        classical_(classical),
        net_(o.network_options(o.model.empty() ? find_shipped_model(kLearnedModelFile) : o.model),
             kNumSegmentClasses) {}

  SegmentationResult segment(const cv::Mat& img, const SegmentationHints& h) override {
    SegmentationResult r;
    if (!usable_image(img, r, "learned segmenter")) return r;
    std::vector<cv::Mat> probs = net_.class_probabilities(img);
    probs = opt_.upsampling == ClassUpsampling::kGuided
                ? upsample_guided(probs, img, opt_.guided_radius, opt_.guided_eps)
                : upsample_bilinear(probs, img.size());
    if (opt_.horizon_margin_deg >= 0 && h.camera && h.T_world_cam)
      remove_floor(probs, floor_possible_mask(*h.camera, *h.T_world_cam, img.size(), opt_.horizon_margin_deg));
    const cv::Mat fused = opt_.fusion == LearnedFusion::kClassical ? fused_floor(img, h, probs[kClassFloor]) : cv::Mat();
    segmentation_from_classes(probs, opt_.threshold, r, fused);
    return r;
  }
  std::string name() const override { return "learned"; }

 private:
  // The floor mask of the colour model with the network as prior (empty
  // when the colour model gives none: the network's threshold then decides).
  cv::Mat fused_floor(const cv::Mat& img, const SegmentationHints& h, const cv::Mat& floor_probability) const {
    FloorPrior prior{floor_probability, opt_.fusion_weight, opt_.fusion_seeds, opt_.fusion_seed_probability};
    return segment_floor_classical(img, classical_, h.camera, h.T_world_cam, {}, &prior).mask;
  }

  LearnedSegmenterOptions opt_;
  ClassicalSegmenterOptions classical_;
  OnnxGroundNet net_;
};

}  // namespace

std::unique_ptr<GroundSegmenter> make_learned_segmenter(const LearnedSegmenterOptions& opt,
                                                        const ClassicalSegmenterOptions& classical) {
  opt.check();
  classical.check();
  return std::make_unique<LearnedSegmenter>(opt, classical);
}

}  // namespace popslam
