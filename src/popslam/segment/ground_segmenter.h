#pragma once
// Ground segmentation (Pop-up SLAM Sec. III-A input: a binary ground mask).
// One interface, several backends chosen by SegmentOptions::backend:
//  - "masks":     precomputed 8-bit masks from a folder (255 = ground), the
//                 format of the original release, matched to frames by file
//                 stem, trailing frame number or timestamp;
//  - "classical": training-free column-wise floor boundary (see
//                 classical_segmenter.h), the default;
//  - "onnx":      any segmentation network exported to ONNX, run by OpenCV's
//                 dnn module (see onnx_segmenter.h); with wall and ceiling
//                 class lists it also labels walls and ceiling;
//  - "learned":   the project's own floor / wall / ceiling network with
//                 edge-aware upsampling (see learned_segmenter.h).
#include <array>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "popslam/core/enum_names.h"
#include "popslam/core/error.h"
#include "popslam/geometry/camera.h"
#include "popslam/geometry/se3.h"
#include "popslam/segment/classical_segmenter.h"
#include "popslam/segment/learned_segmenter.h"
#include "popslam/segment/onnx_segmenter.h"

namespace popslam {

/// What a backend may use besides the image. All optional.
struct SegmentationHints {
  std::optional<Camera> camera;       // intrinsics of the image (standard, fy > 0)
  std::optional<SE3> T_world_cam;     // z-up world, floor at z = 0: roll/pitch -> horizon
  std::string stem;                   // frame file stem ("rgb_0050", "1341841278.8427")
  std::optional<double> timestamp;    // seconds
};

struct SegmentationResult {
  cv::Mat mask;         // CV_8U, image size, 255 = ground; empty when !ok
  cv::Mat probability;  // CV_32F ground probability in [0, 1] when the backend has one
  // Multi-class backends only (empty otherwise, e.g. classical, masks, onnx
  // without wall / ceiling classes):
  cv::Mat labels;             // CV_8U, image size: SegmentClass (0 other, 1 floor, 2 wall, 3 ceiling)
  cv::Mat ceiling_mask;       // CV_8U, 255 = ceiling
  cv::Mat class_probability;  // CV_32FC4, per pixel the probabilities of the 4 classes (sum 1)
  bool ok = false;
  std::vector<std::string> warnings;
};

class GroundSegmenter {
 public:
  virtual ~GroundSegmenter() = default;
  /// Ground mask of a BGR (or grey) 8-bit image. Bad input (empty image,
  /// missing or mis-sized precomputed mask) gives ok = false with a warning,
  /// never an exception for image content.
  virtual SegmentationResult segment(const cv::Mat& bgr, const SegmentationHints& hints = {}) = 0;
  virtual std::string name() const = 0;
};

struct MaskFolderOptions {
  std::string dir;
  std::string prefix;
  double max_dt = 0.02;

  template <class V>
  void visit(V& v) {
    v("dir", dir, "folder of 8-bit masks (255 = ground); matched by stem, trailing frame number, or timestamp");
    v("prefix", prefix, "only files whose name starts with this are masks (e.g. label_; empty = all)");
    v("max_dt", max_dt, "timestamp matching: max |t_frame - t_mask| [s]");
  }
  void check() const {
    if (!(max_dt >= 0)) throw Error("segment.masks.max_dt must be >= 0");
  }
};

/// Which segmenter make_ground_segmenter builds.
enum class SegmentBackend { kClassical, kMasks, kOnnx, kLearned };
constexpr std::array<EnumName<SegmentBackend>, 4> enum_names(SegmentBackend) {
  return {{{"classical", SegmentBackend::kClassical},
           {"masks", SegmentBackend::kMasks},
           {"onnx", SegmentBackend::kOnnx},
           {"learned", SegmentBackend::kLearned}}};
}

struct SegmentOptions {
  SegmentBackend backend = SegmentBackend::kClassical;
  MaskFolderOptions masks;
  ClassicalSegmenterOptions classical;
  OnnxSegmenterOptions onnx;
  LearnedSegmenterOptions learned;

  template <class V>
  void visit(V& v) {
    v("backend", backend, "ground segmentation backend: classical | masks | onnx | learned");
    v("masks", masks, "backend 'masks': precomputed masks");
    v("classical", classical, "backend 'classical': training-free floor boundary");
    v("onnx", onnx, "backend 'onnx': segmentation network via OpenCV dnn");
    v("learned", learned, "backend 'learned': the project's floor / wall / ceiling network");
  }
  void check() const;
};

/// False (with a warning in r, also logged) unless img is a non-empty 8-bit
/// grey or BGR image; `who` names the backend in the warning.
bool usable_image(const cv::Mat& img, SegmentationResult& r, const std::string& who);

/// The backend named by opt.backend. Throws popslam::Error on bad options,
/// InputError when the masks folder or ONNX file cannot be read
/// or the network's output does not fit.
std::unique_ptr<GroundSegmenter> make_ground_segmenter(const SegmentOptions& opt);

/// Masks backend (also usable directly).
class MaskFolderSegmenter : public GroundSegmenter {
 public:
  explicit MaskFolderSegmenter(const MaskFolderOptions& opt);
  SegmentationResult segment(const cv::Mat& bgr, const SegmentationHints& hints = {}) override;
  std::string name() const override { return "masks"; }
  /// Path of the mask matched to the hints, or "" when none matches.
  std::string find_mask(const SegmentationHints& hints) const;

 private:
  struct Entry {
    std::string path, stem, number;
    std::optional<double> time;
  };
  MaskFolderOptions opt_;
  std::vector<Entry> entries_;
};

}  // namespace popslam
