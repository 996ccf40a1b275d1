#pragma once
// Ground segmentation (Pop-up SLAM Sec. III-A input: a binary ground mask).
// One interface, several backends chosen by SegmentOptions::backend:
//  - "masks":     precomputed 8-bit masks from a folder (255 = ground), the
//                 format of the original release, matched to frames by file
//                 stem, trailing frame number or timestamp;
//  - "classical": training-free column-wise floor boundary (see
//                 classical_segmenter.h), the default;
//  - "onnx":      any segmentation network exported to ONNX, run by OpenCV's
//                 dnn module (see onnx_segmenter.h).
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
enum class SegmentBackend { kClassical, kMasks, kOnnx };
constexpr std::array<EnumName<SegmentBackend>, 3> enum_names(SegmentBackend) {
  return {{{"classical", SegmentBackend::kClassical}, {"masks", SegmentBackend::kMasks}, {"onnx", SegmentBackend::kOnnx}}};
}

struct SegmentOptions {
  SegmentBackend backend = SegmentBackend::kClassical;
  MaskFolderOptions masks;
  ClassicalSegmenterOptions classical;
  OnnxSegmenterOptions onnx;

  template <class V>
  void visit(V& v) {
    v("backend", backend, "ground segmentation backend: classical | masks | onnx");
    v("masks", masks, "backend 'masks': precomputed masks");
    v("classical", classical, "backend 'classical': training-free floor boundary");
    v("onnx", onnx, "backend 'onnx': segmentation network via OpenCV dnn");
  }
  void check() const;
};

/// The backend named by opt.backend. Throws popslam::Error on bad options,
/// InputError when the masks folder or ONNX file cannot be read.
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
