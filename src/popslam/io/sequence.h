#pragma once
// A monocular image sequence with optional ground truth, read from a TUM
// RGB-D folder, an ICL-NUIM folder or a plain image folder.
//
// Readers return the dataset's poses as stated (T_world_cam, camera to world).
// A dataset whose calibration has fy < 0 (ICL-NUIM) states poses for a camera
// with y up; to_standard_convention() converts camera and poses together to
// the x right / y down / z forward camera every later stage assumes.
#include <optional>
#include <string>
#include <vector>

#include "popslam/geometry/camera.h"
#include "popslam/geometry/se3.h"

namespace popslam {

struct SequenceFrame {
  double timestamp = 0;           // seconds (frame index for index-based sets)
  std::string rgb_path;           // absolute or relative to the working dir
  std::string depth_path;         // empty when there is no depth
  std::optional<SE3> T_world_cam_gt;  // ground truth when known
  std::string stem() const;       // rgb file name without extension
};

struct Sequence {
  std::string name;
  std::string root;
  std::vector<SequenceFrame> frames;
  double depth_scale = 5000.0;  // raw 16-bit value / depth_scale = metres
};

enum class DatasetFormat { kAuto, kTum, kIcl, kFolder };
DatasetFormat parse_dataset_format(const std::string& name);  // auto|tum|icl|folder

/// Reads a sequence folder; format kAuto detects rgb.txt (TUM),
/// associations.txt (ICL) or else a plain image folder.
Sequence read_sequence(const std::string& dir, DatasetFormat fmt = DatasetFormat::kAuto);

/// If cam.fy() < 0: cam becomes cam.flip_y_convention() and every pose
/// T becomes F T F with F = diag(1, -1, 1) (a right-handed world again).
/// No-op for fy > 0.
void to_standard_convention(Camera& cam, Sequence& seq);

}  // namespace popslam
