#pragma once
// Small JPEG images of keyframes for the report (its strip and the 3D map's
// keyframe panel): the input image, the run's labels over it, the run's
// depth in colour. Capped in number so a long run's report stays small.
#include <map>
#include <string>
#include <vector>

namespace popslam {

struct ThumbnailOptions {
  int width = 160;           // pixels; height keeps the aspect
  int max_keyframes = 300;   // at most this many keyframes get images, evenly spread
  int jpeg_quality = 75;
  double depth_max_m = 8.0;  // depth colour scale: 0 .. depth_max_m (one scale for every keyframe)
};

struct KeyframeThumbnail {
  std::string rgb, labels, depth;  // base64 JPEG; empty where the file is missing
};

/// The keyframes to show of n (all when n <= max): 0, ..., n - 1 evenly spaced.
std::vector<int> thumbnail_keyframes(int n, int max_keyframes);

/// For keyframe k of stems: rgb_paths[k] (empty = none), run_dir/labels/<stem>.png
/// and run_dir/depth/<stem>.png. A file that does not decode is left out
/// (the report notes what is missing as a whole).
std::map<int, KeyframeThumbnail> keyframe_thumbnails(const std::string& run_dir, const std::vector<std::string>& stems,
                                                     const std::vector<std::string>& rgb_paths,
                                                     const ThumbnailOptions& opt);

}  // namespace popslam
