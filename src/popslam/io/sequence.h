#pragma once
// A monocular image sequence with optional ground truth, read from a TUM
// RGB-D folder, an ICL-NUIM folder, a EuRoC MAV folder, a plain image folder
// or a video file. Depth, where a dataset has it, is for evaluation only.
//
// Readers return the dataset's poses as stated (T_world_cam, camera to world).
// A dataset whose calibration has fy < 0 (ICL-NUIM) states poses for a camera
// with y up; to_standard_convention() converts camera and poses together to
// the x right / y down / z forward camera every later stage assumes.
//
// Formats:
//  - TUM RGB-D: rgb.txt, depth.txt, groundtruth.txt ("#" comments; spaces,
//    tabs or commas). Every rgb image is a frame; its depth image is the one
//    TUM's associate.py pairs with it (max difference 0.02 s, greedy by
//    smallest difference), or none (one info line counts those: depth is
//    only read for evaluation). depth.txt may be absent or list no image
//    (monocular sequences in TUM format).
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
//    Frame times otherwise: frame i at i / fps with read_sequence's fps; else
//    from the names when every name is a number (an integer of 18+ digits:
//    nanoseconds, as EuRoC's 1403636579763555584.png; another number as it
//    stands: seconds as TUM's 1305031102.175304.png, or a frame number), the
//    images then sorted by it; else the frame index.
//  - EuRoC MAV: mav0/cam0/data.csv "#timestamp [ns],filename" with the images
//    in mav0/cam0/data/; the folder given may be mav0's parent, mav0 or cam0.
//    Ground truth (the body frame's, state_groundtruth_estimate0) is not read.
//  - Video: any file OpenCV's FFmpeg backend opens (io/video.h); frame i is
//    the i-th frame that decodes, its time the container's (or i / fps), its
//    stem the 6-digit index. Frames are decoded when read (io/frame_reader.h);
//    read_sequence decodes each once for its time (about 1 ms a 640x480
//    frame). Frames that fail to decode are skipped with one warning; a
//    container that lists more frames than decode (a truncated file) gets one.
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
#include <array>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "popslam/core/enum_names.h"
#include "popslam/geometry/camera.h"
#include "popslam/geometry/se3.h"

namespace popslam {

struct SequenceFrame {
  double timestamp = 0;           // seconds (frame index for index-based sets)
  std::string rgb_path;           // absolute or relative to the working dir
  std::string depth_path;         // empty when there is no depth
  std::string mask_path;          // ground mask (255 = ground), folder format only; else empty
  std::optional<SE3> T_world_cam_gt;  // ground truth when known
  int video_frame = -1;           // video sequences: the frame's index in Sequence::video (rgb_path = the video)
  std::string stem() const;       // rgb file name without extension; videos: the 6-digit frame index
};

struct Sequence {
  std::string name;
  std::string root;
  std::vector<SequenceFrame> frames;
  double depth_scale = 5000.0;  // raw 16-bit value / depth_scale = metres
  std::string video;            // the video file the frames come from; empty for image sequences
};

enum class DatasetFormat { kAuto, kTum, kIcl, kFolder, kEuroc, kVideo };
constexpr std::array<EnumName<DatasetFormat>, 6> enum_names(DatasetFormat) {
  return {{{"auto", DatasetFormat::kAuto}, {"tum", DatasetFormat::kTum}, {"icl", DatasetFormat::kIcl},
           {"folder", DatasetFormat::kFolder}, {"euroc", DatasetFormat::kEuroc}, {"video", DatasetFormat::kVideo}}};
}

/// Reads a sequence folder or video file; format kAuto takes a file for a
/// video and detects rgb.txt (TUM), associations.txt (ICL), cam0/data.csv
/// (EuRoC) or else a plain image folder. fps > 0 gives frame i the time
/// i / fps (image folders and videos; InputError for a sequence whose own
/// list or pose file states its times).
Sequence read_sequence(const std::string& dir, DatasetFormat fmt = DatasetFormat::kAuto, double fps = 0);

/// Throws InputError naming the first image of frames[first..] whose size,
/// read from its PNG / JPEG header (other formats are checked as they are
/// read), is not size: a size other than the camera's, or mixed sizes.
void require_image_size(const Sequence& seq, std::size_t first, cv::Size size);

/// If cam.fy() < 0: cam becomes cam.flip_y_convention() and every pose
/// T becomes F T F with F = diag(1, -1, 1) (a right-handed world again).
/// No-op for fy > 0.
void to_standard_convention(Camera& cam, Sequence& seq);
/// The pose change of to_standard_convention: F T F, F = diag(1, -1, 1).
SE3 flip_y_pose(const SE3& T);

}  // namespace popslam
