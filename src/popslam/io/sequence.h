#pragma once
// A monocular image sequence with optional ground truth, read from a TUM
// RGB-D folder, an ICL-NUIM folder or a plain image folder.
//
// Readers return the dataset's poses as stated (T_world_cam, camera to world).
// A dataset whose calibration has fy < 0 (ICL-NUIM) states poses for a camera
// with y up; to_standard_convention() converts camera and poses together to
// the x right / y down / z forward camera every later stage assumes.
//
// Formats:
//  - TUM RGB-D: rgb.txt, depth.txt, groundtruth.txt ("#" comments; spaces,
//    tabs or commas). Frames = rgb/depth pairs associated exactly like TUM's
//    associate.py (max difference 0.02 s, greedy by smallest difference,
//    sorted by rgb stamp); without depth.txt every rgb image is a frame.
//    Ground truth of a frame: the groundtruth pose whose stamp is nearest to
//    the rgb stamp, if closer than 0.02 s (no interpolation; TUM ground truth
//    is 100 Hz, so the nearest pose is at most 5 ms away).
//  - ICL-NUIM: associations.txt "idx depth/idx.png idx rgb/idx.png" and an
//    index-based groundtruth.txt "idx tx ty tz qx qy qz qw"; the pose with
//    index k belongs to the frame with index k (checked on kt3 with the
//    reprojection below: median error 0.47-0.50 % for offset 0, 0.50-0.62 %
//    for -1, 0.52-0.79 % for +1). Our kt3 copy lists 1..1240 and holds
//    0..100.png: 0.png is unlisted and not read, 101..1240 are warned about.
//  - Folder: images (natural sort by name: 2.png < 10.png) in the folder or
//    in rgb/, raw_imgs/, images/, image/ or color/ (when some names start
//    with "rgb", only those are frames); depth from depth/ or depth_imgs/ or
//    depth* files, ground masks (io/image_io.h load_mask) from label*/mask*
//    files or labels/ masks/, both matched by the first number in the file
//    name (or by position when numbers are missing/repeated); optional pose
//    file truth_cam_poses.txt, poses.txt or groundtruth.txt with exactly one
//    "t tx ty tz qx qy qz qw" line per image (t becomes the frame stamp).
// Images a list names but that are absent are skipped with ONE warning
// (count and first names). Malformed lines, non-unit quaternions and
// non-increasing timestamps throw InputError(file, line).
//
// ICL-NUIM convention, verified on icl_office_kt3 (tests/io/test_convention):
// the GT depth of frame i, back-projected with fx 481.2, fy -480, mapped by
// the stated T_world_cam(i) and then T_world_cam(j)^-1 and projected, matches
// frame j's depth with a median relative error of 0.47-0.50 % (frames 60-90
// apart, 7-15 cm and several degrees of motion; the noise floor of the noisy
// depth). With fy = +480 and the same poses: 1.3-4.3 %; with inverted poses
// 22-81 %; assuming no motion 11-21 %. So the stated camera has y UP (x right,
// z forward: a left-handed frame) and the stated poses are camera-to-world
// rotations into a mirrored (left-handed) world. to_standard_convention()
// maps p_cam' = F p_cam and p_world' = F p_world with F = diag(1, -1, 1):
// camera fy -> +480 (x right, y down, z forward) and T' = F T F, a proper
// rotation (det +1) in a right-handed world; reprojection is algebraically
// unchanged (same 0.47-0.50 % after conversion). The stated ICL world is
// y-up (floor at y = -1.494 m, normal within 0.04 deg of +y); in the
// converted world the floor normal is -y' and the floor is at y' = +1.494 m
// (io/floor_alignment.h estimate_floor() gives the map to a z-up world).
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
  std::string mask_path;          // ground mask (255 = ground), folder format only; else empty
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
/// The pose change of to_standard_convention: F T F, F = diag(1, -1, 1).
SE3 flip_y_pose(const SE3& T);

}  // namespace popslam
