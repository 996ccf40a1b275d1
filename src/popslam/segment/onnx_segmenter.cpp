#include "popslam/segment/onnx_segmenter.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <functional>
#include <sstream>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

#include "popslam/segment/segment_classes.h"

namespace popslam {

namespace {
bool contains(const std::vector<int>& v, int c) { return std::find(v.begin(), v.end(), c) != v.end(); }

// OpenCV's own description without its trailing newline: one error, one line.
std::string cv_message(const cv::Exception& e) {
  std::string m = e.err.empty() ? e.what() : e.err;
  while (!m.empty() && std::isspace(static_cast<unsigned char>(m.back()))) m.pop_back();
  return m;
}
}  // namespace

void OnnxSegmenterOptions::check() const {
  if (input_width < 1 || input_height < 1) throw Error("segment.onnx: input size must be >= 1");
  // The network's input blob; 4096 is above any segmentation network's input (and 4096^2 floats x 3 = 200 MB).
  if (input_width > 4096 || input_height > 4096) throw Error("segment.onnx: input size must be at most 4096");
  if (mean.size() != 3 || scale.size() != 3) throw Error("segment.onnx: mean and scale need 3 values");
  for (double s : scale)
    if (!(s > 0) || !std::isfinite(s)) throw Error("segment.onnx: scale values must be > 0");
  if (floor_classes.empty()) throw Error("segment.onnx.floor_classes must not be empty");
  for (int c : floor_classes)
    if (c < 0) throw Error("segment.onnx.floor_classes must be >= 0");
  for (int c : wall_classes)
    if (c < 0 || contains(floor_classes, c))
      throw Error("segment.onnx.wall_classes must be >= 0 and not in floor_classes (got " + std::to_string(c) + ")");
  for (int c : ceiling_classes)
    if (c < 0 || contains(floor_classes, c) || contains(wall_classes, c))
      throw Error("segment.onnx.ceiling_classes must be >= 0 and in neither floor_classes nor wall_classes (got " +
                  std::to_string(c) + ")");
  if (!(threshold >= 0 && threshold <= 1)) throw Error("segment.onnx.threshold must be in [0, 1]");
}

struct OnnxGroundNet::Impl {
  cv::dnn::Net net;
};

OnnxGroundNet::OnnxGroundNet(const OnnxSegmenterOptions& opt, int exact_channels)
    : opt_(opt), impl_(std::make_unique<Impl>()) {
  opt_.check();
  if (opt_.model.empty()) throw InputError("segment.onnx.model", 0, "no ONNX model given");
  if (!std::filesystem::exists(opt_.model)) throw InputError(opt_.model, 0, "ONNX model file not found");
  if (std::filesystem::is_directory(opt_.model)) throw InputError(opt_.model, 0, "is a directory, not an ONNX model");
  try {
    impl_->net = cv::dnn::readNetFromONNX(opt_.model);
  } catch (const cv::Exception& e) {
    throw InputError(opt_.model, 0, "cannot load ONNX model: " + cv_message(e));
  }
  if (impl_->net.empty()) throw InputError(opt_.model, 0, "cannot load ONNX model");
  impl_->net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  impl_->net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  // One run on a blank input: a wrong output shape is a bad model file, told
  // now rather than at the first frame.
  const cv::Mat out = forward(cv::Mat(opt_.input_height, opt_.input_width, CV_8UC3, cv::Scalar::all(0)));
  // One stream: GCC 12 warns falsely (-Wrestrict) on "x" + std::to_string(...).
  std::ostringstream shape_text;
  for (int d = 0; d < out.dims; ++d) shape_text << (d ? "x" : "") << out.size[d];
  const std::string shape = shape_text.str();
  if (out.dims != 4 || out.size[0] < 1)
    throw InputError(opt_.model, 0, "expected an N x C x h x w output, got " + shape);
  const int C = out.size[1];
  if (exact_channels > 0 && C != exact_channels)
    throw InputError(opt_.model, 0,
                     "output has " + std::to_string(C) + " channels, expected " + std::to_string(exact_channels));
  for (const auto* list : {&opt_.floor_classes, &opt_.wall_classes, &opt_.ceiling_classes})
    for (int c : *list)
      if ((C > 1 || list != &opt_.floor_classes) && c >= C)
        throw InputError(opt_.model, 0,
                         "class " + std::to_string(c) + " >= output channels " + std::to_string(C) + " (output " +
                             shape + ")");
}

OnnxGroundNet::~OnnxGroundNet() = default;
OnnxGroundNet::OnnxGroundNet(OnnxGroundNet&&) noexcept = default;

cv::Mat OnnxGroundNet::forward(const cv::Mat& bgr) {
  // blobFromImage applies one scalar factor; per-channel scale is done here.
  cv::Mat resized, f;
  cv::resize(bgr, resized, {opt_.input_width, opt_.input_height}, 0, 0, cv::INTER_LINEAR);
  if (opt_.swap_rb) cv::cvtColor(resized, resized, cv::COLOR_BGR2RGB);
  resized.convertTo(f, CV_32FC3);
  const cv::Scalar mean(opt_.mean[0], opt_.mean[1], opt_.mean[2]);
  const cv::Scalar inv(1.0 / opt_.scale[0], 1.0 / opt_.scale[1], 1.0 / opt_.scale[2]);
  cv::subtract(f, mean, f);
  cv::multiply(f, inv, f);
  const cv::Mat blob = cv::dnn::blobFromImage(f, 1.0, {}, {}, false, false, CV_32F);
  impl_->net.setInput(blob);
  try {
    return impl_->net.forward().clone();
  } catch (const cv::Exception& e) {
    throw Error(opt_.model + ": inference failed: " + cv_message(e));
  }
}

namespace {

cv::Mat as_bgr(const cv::Mat& input) {
  if (input.channels() != 1) return input;
  cv::Mat bgr;
  cv::cvtColor(input, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

// The kNumSegmentClasses group probabilities of an N x C x h x w output:
// group g receives the channels c with group_of(c) == g (softmax mass, or the
// argmax's one-hot without softmax; -1 = none); C == 1 is a floor logit (or
// probability) against other.
std::vector<cv::Mat> group_probabilities(const cv::Mat& out, bool softmax, const std::function<int(int)>& group_of) {
  const int C = out.size[1], h = out.size[2], w = out.size[3];
  const auto chan = [&](int c) { return cv::Mat(h, w, CV_32F, const_cast<float*>(out.ptr<float>(0, c))); };
  std::vector<cv::Mat> g(kNumSegmentClasses);
  for (auto& m : g) m = cv::Mat(h, w, CV_32F, cv::Scalar(0));
  if (C == 1) {
    const cv::Mat x = chan(0);
    if (softmax) {
      cv::Mat e;
      cv::exp(-x, e);
      g[kClassFloor] = 1.0 / (1.0 + e);
    } else {
      g[kClassFloor] = x.clone();
    }
    g[kClassOther] = 1.0 - g[kClassFloor];
  } else if (softmax) {
    cv::Mat mx = chan(0).clone();
    for (int c = 1; c < C; ++c) cv::max(mx, chan(c), mx);
    cv::Mat sum(h, w, CV_32F, cv::Scalar(0)), e;
    for (int c = 0; c < C; ++c) {
      cv::exp(chan(c) - mx, e);
      sum += e;
      const int k = group_of(c);
      if (k >= 0) g[k] += e;
    }
    for (auto& m : g) m /= sum;
  } else {
    // Raw scores: each pixel wholly in the group of its argmax.
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        int best = 0;
        for (int c = 1; c < C; ++c)
          if (out.ptr<float>(0, c)[v * w + u] > out.ptr<float>(0, best)[v * w + u]) best = c;
        const int k = group_of(best);
        if (k >= 0) g[k].at<float>(v, u) = 1.f;
      }
  }
  for (auto& m : g) cv::patchNaNs(m, 0.0);
  return g;
}

}  // namespace

cv::Mat OnnxGroundNet::probability(const cv::Mat& input) {
  if (input.empty()) return {};
  const cv::Mat bgr = as_bgr(input);
  const cv::Mat out = forward(bgr);
  // Only the floor classes are summed (the other groups stay 0).
  const cv::Mat prob = group_probabilities(out, opt_.softmax, [this](int c) {
    return contains(opt_.floor_classes, c) ? static_cast<int>(kClassFloor) : -1;
  })[kClassFloor];
  cv::Mat full;
  cv::resize(prob, full, bgr.size(), 0, 0, cv::INTER_LINEAR);
  cv::min(cv::max(full, 0.0), 1.0, full);
  return full;
}

std::vector<cv::Mat> OnnxGroundNet::class_probabilities(const cv::Mat& input) {
  if (input.empty()) return {};
  const cv::Mat out = forward(as_bgr(input));
  return group_probabilities(out, opt_.softmax, [this](int c) {
    if (contains(opt_.floor_classes, c)) return static_cast<int>(kClassFloor);
    if (contains(opt_.wall_classes, c)) return static_cast<int>(kClassWall);
    if (contains(opt_.ceiling_classes, c)) return static_cast<int>(kClassCeiling);
    return static_cast<int>(kClassOther);
  });
}

}  // namespace popslam
