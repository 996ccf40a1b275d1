#pragma once
// Ground segmentation by any network exported to ONNX, run with OpenCV dnn.
// The input is resized to input_width x input_height, converted to RGB when
// swap_rb, scaled by 1/scale after subtracting mean (per channel, 0..255
// units), as cv::dnn::blobFromImage does. The output is either
//  - N x C x h x w class scores (C > 1): ground probability = softmax mass of
//    the floor_classes (or argmax in floor_classes when !softmax), or
//  - N x 1 x h x w: a ground logit (sigmoid) or probability (when !softmax),
//    floor_classes ignored;
// it is resized back to the image (bilinear) and thresholded.
// With wall_classes and/or ceiling_classes (C > 1), the softmax mass of each
// group (everything in no list is "other") gives the four class
// probabilities of segment_classes.h and the labels their argmax; the floor
// probability and mask are computed exactly as without them.
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "popslam/core/error.h"

namespace popslam {

struct OnnxSegmenterOptions {
  std::string model;
  int input_width = 320;
  int input_height = 240;
  std::vector<double> mean{0.0, 0.0, 0.0};
  std::vector<double> scale{255.0, 255.0, 255.0};
  bool swap_rb = true;
  std::vector<int> floor_classes{1};
  std::vector<int> wall_classes;
  std::vector<int> ceiling_classes;
  bool softmax = true;
  double threshold = 0.5;

  template <class V>
  void visit(V& v) {
    v("model", model, "path of the .onnx file");
    v("input_width", input_width, "network input width [px]");
    v("input_height", input_height, "network input height [px]");
    v("mean", mean, "per-channel mean subtracted from 0..255 values (network channel order)");
    v("scale", scale, "per-channel divisor applied after the mean (255 = inputs in [0, 1])");
    v("swap_rb", swap_rb, "feed RGB (true) or BGR (false)");
    v("floor_classes", floor_classes, "output channel indices that count as ground");
    v("wall_classes", wall_classes, "output channel indices that count as wall (empty = floor only, no labels)");
    v("ceiling_classes", ceiling_classes, "output channel indices that count as ceiling (empty = floor only, no labels)");
    v("softmax", softmax, "apply softmax (C > 1) or sigmoid (C = 1) to the raw output");
    v("threshold", threshold, "ground where the ground probability exceeds this");
  }
  void check() const;
  /// Labels are produced (wall or ceiling classes given).
  bool has_classes() const { return !wall_classes.empty() || !ceiling_classes.empty(); }
};

/// Runs the network; one instance per thread (cv::dnn::Net is not shared).
class OnnxGroundNet {
 public:
  /// Throws InputError naming the file when it is missing or cannot be
  /// parsed, or when a first run on a blank input shows an output that is
  /// not N x C x h x w, has fewer channels than the class lists need, or
  /// (exact_channels > 0) not exactly that many channels.
  explicit OnnxGroundNet(const OnnxSegmenterOptions& opt, int exact_channels = 0);
  ~OnnxGroundNet();
  OnnxGroundNet(OnnxGroundNet&&) noexcept;
  /// CV_32F ground probability at the image size (empty for an empty image).
  cv::Mat probability(const cv::Mat& bgr);
  /// The kNumSegmentClasses (segment_classes.h) CV_32F class probabilities at
  /// the network's output resolution (empty for an empty image). A
  /// 1-channel output gives floor and other only.
  std::vector<cv::Mat> class_probabilities(const cv::Mat& bgr);
  const OnnxSegmenterOptions& options() const { return opt_; }

 private:
  struct Impl;
  cv::Mat forward(const cv::Mat& bgr);  // the raw N x C x h x w output
  OnnxSegmenterOptions opt_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace popslam
