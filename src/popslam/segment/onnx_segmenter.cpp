#include "popslam/segment/onnx_segmenter.h"

#include <cmath>
#include <filesystem>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

namespace popslam {

void OnnxSegmenterOptions::check() const {
  if (input_width < 1 || input_height < 1) throw Error("segment.onnx: input size must be >= 1");
  if (mean.size() != 3 || scale.size() != 3) throw Error("segment.onnx: mean and scale need 3 values");
  for (double s : scale)
    if (!(s > 0) || !std::isfinite(s)) throw Error("segment.onnx: scale values must be > 0");
  if (floor_classes.empty()) throw Error("segment.onnx.floor_classes must not be empty");
  for (int c : floor_classes)
    if (c < 0) throw Error("segment.onnx.floor_classes must be >= 0");
  if (!(threshold >= 0 && threshold <= 1)) throw Error("segment.onnx.threshold must be in [0, 1]");
}

struct OnnxGroundNet::Impl {
  cv::dnn::Net net;
};

OnnxGroundNet::OnnxGroundNet(const OnnxSegmenterOptions& opt) : opt_(opt), impl_(std::make_unique<Impl>()) {
  opt_.check();
  if (opt_.model.empty()) throw InputError("segment.onnx.model", 0, "no ONNX model given");
  if (!std::filesystem::exists(opt_.model)) throw InputError(opt_.model, 0, "ONNX model file not found");
  try {
    impl_->net = cv::dnn::readNetFromONNX(opt_.model);
  } catch (const cv::Exception& e) {
    throw InputError(opt_.model, 0, std::string("cannot load ONNX model: ") + e.what());
  }
  if (impl_->net.empty()) throw InputError(opt_.model, 0, "cannot load ONNX model");
  impl_->net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  impl_->net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
}

OnnxGroundNet::~OnnxGroundNet() = default;
OnnxGroundNet::OnnxGroundNet(OnnxGroundNet&&) noexcept = default;

cv::Mat OnnxGroundNet::probability(const cv::Mat& input) {
  if (input.empty()) return {};
  cv::Mat bgr;
  if (input.channels() == 1)
    cv::cvtColor(input, bgr, cv::COLOR_GRAY2BGR);
  else
    bgr = input;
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
  cv::Mat out;
  try {
    out = impl_->net.forward();
  } catch (const cv::Exception& e) {
    throw Error(opt_.model + ": inference failed: " + e.what());
  }
  if (out.dims != 4 || out.size[0] < 1) throw Error(opt_.model + ": expected an N x C x h x w output");
  const int C = out.size[1], h = out.size[2], w = out.size[3];
  for (int c : opt_.floor_classes)
    if (C > 1 && c >= C)
      throw Error(opt_.model + ": floor class " + std::to_string(c) + " >= output channels " + std::to_string(C));
  const auto chan = [&](int c) { return cv::Mat(h, w, CV_32F, out.ptr<float>(0, c)); };
  cv::Mat prob(h, w, CV_32F, cv::Scalar(0));
  if (C == 1) {
    const cv::Mat x = chan(0);
    if (opt_.softmax) {
      cv::Mat e;
      cv::exp(-x, e);
      prob = 1.0 / (1.0 + e);
    } else {
      prob = x.clone();
    }
  } else if (opt_.softmax) {
    cv::Mat mx = chan(0).clone();
    for (int c = 1; c < C; ++c) cv::max(mx, chan(c), mx);
    cv::Mat sum(h, w, CV_32F, cv::Scalar(0)), e;
    for (int c = 0; c < C; ++c) {
      cv::exp(chan(c) - mx, e);
      sum += e;
      if (std::find(opt_.floor_classes.begin(), opt_.floor_classes.end(), c) != opt_.floor_classes.end()) prob += e;
    }
    prob /= sum;
  } else {
    // Raw scores: ground where the argmax is a floor class.
    cv::Mat best = chan(0).clone();
    cv::Mat arg(h, w, CV_32S, cv::Scalar(0));
    for (int c = 1; c < C; ++c) {
      const cv::Mat x = chan(c);
      for (int v = 0; v < h; ++v)
        for (int u = 0; u < w; ++u)
          if (x.at<float>(v, u) > best.at<float>(v, u)) best.at<float>(v, u) = x.at<float>(v, u), arg.at<int>(v, u) = c;
    }
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u)
        prob.at<float>(v, u) = std::find(opt_.floor_classes.begin(), opt_.floor_classes.end(), arg.at<int>(v, u)) !=
                                       opt_.floor_classes.end()
                                   ? 1.f
                                   : 0.f;
  }
  cv::patchNaNs(prob, 0.0);
  cv::Mat full;
  cv::resize(prob, full, bgr.size(), 0, 0, cv::INTER_LINEAR);
  cv::min(cv::max(full, 0.0), 1.0, full);
  return full;
}

}  // namespace popslam
