#include "popslam/io/sequence.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>

#include "popslam/core/error.h"
#include "popslam/io/associate.h"
#include "popslam/io/image_io.h"
#include "popslam/io/text_table.h"
#include "popslam/io/video.h"

namespace fs = std::filesystem;

namespace popslam {

namespace {

constexpr double kMaxStampDiff = 0.02;  // s, TUM associate.py default

struct ListEntry {
  double stamp;
  std::string path;  // joined with the sequence root
  int line;
};

std::string join(const std::string& root, const std::string& rel) {
  const fs::path p(rel);
  if (p.is_absolute()) return p.lexically_normal().string();
  return (fs::path(root) / p).lexically_normal().string();
}

void require_increasing(double prev, double cur, bool first, const std::string& file, int line) {
  if (!first && !(cur > prev))
    throw InputError(file, line, "timestamps must increase (got " + std::to_string(cur) + " after " +
                                     std::to_string(prev) + ")");
}

// "stamp path" lists (TUM rgb.txt / depth.txt).
std::vector<ListEntry> read_stamp_list(const std::string& file, const std::string& root) {
  std::vector<ListEntry> out;
  for (const TextRow& r : read_text_table(file)) {
    require_columns(r, 2, file);
    const double t = parse_number(r.tokens[0], file, r.line);
    require_increasing(out.empty() ? 0 : out.back().stamp, t, out.empty(), file, r.line);
    out.push_back({t, join(root, r.tokens[1]), r.line});
  }
  return out;
}

SE3 pose_from_tokens(const TextRow& r, std::size_t first, const std::string& file) {
  double v[7];
  for (int k = 0; k < 7; ++k) v[k] = parse_number(r.tokens[first + k], file, r.line);
  const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);  // file order qx qy qz qw
  // Files carry 4+ decimals; a norm far from 1 means a wrong column layout.
  if (std::abs(q.norm() - 1.0) > 0.01) throw InputError(file, r.line, "quaternion is not unit length");
  // A sequence's poses are the SLAM's world; its float maps and images keep ~1 cm at 100 km
  // (24-bit mantissa), and a camera farther from the origin is a wrong column or unit.
  constexpr double kMaxDistance = 1e5;
  if (!(Eigen::Vector3d(v[0], v[1], v[2]).lpNorm<Eigen::Infinity>() <= kMaxDistance))
    throw InputError(file, r.line, "camera position more than 100 km from the origin (a wrong column or unit?)");
  return SE3(q.normalized(), Eigen::Vector3d(v[0], v[1], v[2]));
}

struct PoseList {
  std::vector<double> stamps;
  std::vector<SE3> poses;
};

// "t tx ty tz qx qy qz qw" (TUM groundtruth, ICL index-based groundtruth).
PoseList read_pose_list(const std::string& file) {
  PoseList out;
  for (const TextRow& r : read_text_table(file)) {
    require_columns(r, 8, file);
    const double t = parse_number(r.tokens[0], file, r.line);
    require_increasing(out.stamps.empty() ? 0 : out.stamps.back(), t, out.stamps.empty(), file, r.line);
    out.stamps.push_back(t);
    out.poses.push_back(pose_from_tokens(r, 1, file));
  }
  return out;
}

// A path from a list file names an existing regular file. Any such path may be
// garbage (too long, a directory): that is "not there", never a filesystem_error.
bool is_listed_file(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

// One warning for all listed colour images that are not files on disk (a partial
// copy of a dataset is normal: our ICL folder lists 1240 frames but holds 101):
// their frames are skipped.
void warn_missing(const std::string& list_file, const std::vector<std::string>& missing, std::size_t total) {
  if (missing.empty()) return;
  std::string first;
  for (std::size_t i = 0; i < std::min<std::size_t>(3, missing.size()); ++i)
    first += (i ? ", " : "") + missing[i];
  spdlog::warn("{}: {} of {} listed images are missing and their frames were skipped (first: {}{})", list_file,
               missing.size(), total, first, missing.size() > 3 ? ", ..." : "");
}

// Listed depth images that are not on disk: depth is only read for evaluation, so
// their frames stay (without depth), and one warning says so.
void warn_missing_depth(const std::string& list_file, const std::vector<std::string>& missing, std::size_t total) {
  if (missing.empty()) return;
  spdlog::warn("{}: {} of {} listed depth images are missing: their frames are kept without depth (first: {}{})",
               list_file, missing.size(), total, missing.front(), missing.size() > 1 ? ", ..." : "");
}

bool is_image_name(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".ppm" ||
         ext == ".pgm" || ext == ".tif" || ext == ".tiff";
}

// Natural order: digit runs compare by value, so 2.png < 10.png; for
// zero-padded names it equals plain lexicographic order.
bool natural_less(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) && std::isdigit(static_cast<unsigned char>(b[j]))) {
      std::size_t i2 = i, j2 = j;
      while (i2 < a.size() && std::isdigit(static_cast<unsigned char>(a[i2]))) ++i2;
      while (j2 < b.size() && std::isdigit(static_cast<unsigned char>(b[j2]))) ++j2;
      std::string na = a.substr(i, i2 - i), nb = b.substr(j, j2 - j);
      na.erase(0, std::min(na.find_first_not_of('0'), na.size()));
      nb.erase(0, std::min(nb.find_first_not_of('0'), nb.size()));
      if (na.size() != nb.size()) return na.size() < nb.size();
      if (na != nb) return na < nb;
      i = i2, j = j2;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i, ++j;
    }
  }
  if ((a.size() - i) != (b.size() - j)) return (a.size() - i) < (b.size() - j);
  return a < b;
}

std::vector<std::string> list_images(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && is_image_name(e.path())) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end(), natural_less);
  return names;
}

// First run of digits in a file name, e.g. 0007 in "0007_depth_raw.png".
std::optional<long long> numeric_key(const std::string& name) {
  const auto b = std::find_if(name.begin(), name.end(), [](unsigned char c) { return std::isdigit(c); });
  if (b == name.end()) return std::nullopt;
  const auto e = std::find_if(b, name.end(), [](unsigned char c) { return !std::isdigit(c); });
  if (e - b > 18) return std::nullopt;
  return std::stoll(std::string(b, e));
}

Sequence read_tum(const std::string& root) {
  Sequence seq;
  seq.root = root;
  const std::string rgb_file = join(root, "rgb.txt");
  const std::string depth_file = join(root, "depth.txt");
  const std::string gt_file = join(root, "groundtruth.txt");
  if (!fs::exists(rgb_file)) throw InputError(rgb_file, 0, "TUM sequence has no rgb.txt");
  const std::vector<ListEntry> rgb = read_stamp_list(rgb_file, root);
  std::vector<ListEntry> depth;
  if (fs::exists(depth_file)) depth = read_stamp_list(depth_file, root);
  const bool has_depth = !depth.empty();  // an empty depth.txt: a monocular sequence
  PoseList gt;
  if (fs::exists(gt_file)) gt = read_pose_list(gt_file);

  // Every rgb image is a frame; its depth is the one associate.py pairs with it, if any. Depth is
  // only read for evaluation, so an rgb image without one stays a frame (a depth.txt with every
  // other line, or none overlapping, must not drop rgb frames).
  std::vector<std::pair<std::size_t, std::optional<std::size_t>>> pairs;
  for (std::size_t i = 0; i < rgb.size(); ++i) pairs.emplace_back(i, std::nullopt);
  std::size_t with_depth = 0;
  if (has_depth) {
    std::vector<double> ta, tb;
    for (const auto& e : rgb) ta.push_back(e.stamp);
    for (const auto& e : depth) tb.push_back(e.stamp);
    for (const auto& [i, j] : associate_stamps(ta, tb, kMaxStampDiff)) pairs[i].second = j, ++with_depth;
    if (with_depth < rgb.size())
      spdlog::info("{}: {} of {} rgb frames have no depth image within {} s in {} (frames without depth)",
                   rgb_file, rgb.size() - with_depth, rgb.size(), kMaxStampDiff, depth_file);
  }

  std::vector<std::string> missing, missing_depth;
  for (const auto& [i, j] : pairs) {
    SequenceFrame f;
    f.timestamp = rgb[i].stamp;
    f.rgb_path = rgb[i].path;
    if (!is_listed_file(f.rgb_path)) {
      missing.push_back(f.rgb_path);
      continue;
    }
    if (j) f.depth_path = depth[*j].path;
    if (j && !is_listed_file(f.depth_path)) missing_depth.push_back(f.depth_path), f.depth_path.clear();
    if (const auto k = nearest_stamp(gt.stamps, f.timestamp, kMaxStampDiff)) f.T_world_cam_gt = gt.poses[*k];
    seq.frames.push_back(std::move(f));
  }
  warn_missing(rgb_file, missing, rgb.size());
  warn_missing_depth(depth_file, missing_depth, with_depth);
  if (seq.frames.empty()) throw InputError(rgb_file, 0, "no frames with existing images");
  return seq;
}

Sequence read_icl(const std::string& root) {
  Sequence seq;
  seq.root = root;
  const std::string assoc_file = join(root, "associations.txt");
  const std::string gt_file = join(root, "groundtruth.txt");
  if (!fs::exists(assoc_file)) throw InputError(assoc_file, 0, "ICL-NUIM sequence has no associations.txt");
  PoseList gt;
  if (fs::exists(gt_file)) gt = read_pose_list(gt_file);
  // Index-based: pose k belongs to the frame whose stamp is exactly k.
  std::map<long long, std::size_t> gt_by_index;
  for (std::size_t k = 0; k < gt.stamps.size(); ++k) {
    if (gt.stamps[k] != std::round(gt.stamps[k]))
      throw InputError(gt_file, 0, "ICL-NUIM ground truth must be indexed by integer frame numbers");
    gt_by_index[std::llround(gt.stamps[k])] = k;
  }

  std::vector<std::string> missing, missing_depth;
  std::size_t listed = 0;
  double prev = 0;
  bool first = true;
  for (const TextRow& r : read_text_table(assoc_file)) {
    // "t_depth depth_path t_rgb rgb_path" (ICL-NUIM order); also accept the
    // associate.py order "t_rgb rgb_path t_depth depth_path".
    require_columns(r, 4, assoc_file);
    std::size_t di = 0, ri = 2;
    if (r.tokens[1].find("rgb") != std::string::npos && r.tokens[3].find("depth") != std::string::npos)
      std::swap(di, ri);
    const double t = parse_number(r.tokens[ri], assoc_file, r.line);
    parse_number(r.tokens[di], assoc_file, r.line);
    require_increasing(prev, t, first, assoc_file, r.line);
    prev = t, first = false;
    ++listed;
    SequenceFrame f;
    f.timestamp = t;
    f.rgb_path = join(root, r.tokens[ri + 1]);
    f.depth_path = join(root, r.tokens[di + 1]);
    if (!is_listed_file(f.rgb_path)) {
      missing.push_back(f.rgb_path);
      continue;
    }
    if (!is_listed_file(f.depth_path)) missing_depth.push_back(f.depth_path), f.depth_path.clear();
    if (t == std::round(t)) {
      const auto it = gt_by_index.find(std::llround(t));
      if (it != gt_by_index.end()) f.T_world_cam_gt = gt.poses[it->second];
    }
    seq.frames.push_back(std::move(f));
  }
  warn_missing(assoc_file, missing, listed);
  warn_missing_depth(assoc_file, missing_depth, listed);
  if (seq.frames.empty()) throw InputError(assoc_file, 0, "no frames with existing images");
  return seq;
}

bool starts_with_ci(const std::string& s, const char* prefix) {
  for (std::size_t i = 0; prefix[i]; ++i)
    if (i >= s.size() || std::tolower(static_cast<unsigned char>(s[i])) != prefix[i]) return false;
  return true;
}

bool is_depth_name(const std::string& n) { return starts_with_ci(n, "depth"); }
bool is_mask_name(const std::string& n) { return starts_with_ci(n, "label") || starts_with_ci(n, "mask"); }

// Attaches companion files (depth or masks) to the frames: by the number in
// the file name when both sides have unique numbers, else by sorted position
// when the counts agree. Returns how many frames got one.
std::size_t attach(const std::vector<std::string>& frame_names, const fs::path& dir,
                   const std::vector<std::string>& files, std::vector<std::string*> targets) {
  std::map<long long, std::string> by_key;
  bool keyed = true;
  for (const auto& n : files) {
    const auto k = numeric_key(n);
    if (!k || !by_key.emplace(*k, n).second) keyed = false;
  }
  std::map<long long, int> frame_keys;
  for (const auto& n : frame_names) {
    const auto k = numeric_key(n);
    if (!k || frame_keys[*k]++) keyed = false;
  }
  std::size_t attached = 0;
  for (std::size_t i = 0; i < frame_names.size(); ++i) {
    std::string f;
    if (keyed) {
      const auto it = by_key.find(*numeric_key(frame_names[i]));
      if (it != by_key.end()) f = it->second;
    } else if (files.size() == frame_names.size()) {
      f = files[i];
    }
    if (!f.empty()) *targets[i] = (dir / f).lexically_normal().string(), ++attached;
  }
  return attached;
}

double ns_to_seconds(long long ns) {
  return static_cast<double>(ns / 1000000000) + static_cast<double>(ns % 1000000000) * 1e-9;
}

// Nanoseconds as an integer of up to 19 digits (EuRoC, ROS); nullopt otherwise.
std::optional<long long> parse_ns(const std::string& s) {
  if (s.empty() || s.size() > 19 || !std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); }))
    return std::nullopt;
  try {
    return std::stoll(s);
  } catch (const std::out_of_range&) {
    return std::nullopt;
  }
}

// The time a file name states: seconds ("1305031102.175304", "17"), or
// nanoseconds for an integer of 18+ digits ("1403636579763555584").
std::optional<double> name_time(const std::string& stem) {
  const auto dots = std::count(stem.begin(), stem.end(), '.');
  if (stem.empty() || dots > 1 || stem.front() == '.' || stem.back() == '.' ||
      !std::all_of(stem.begin(), stem.end(), [](unsigned char c) { return std::isdigit(c) || c == '.'; }))
    return std::nullopt;
  if (dots == 0 && stem.size() >= 18) {
    const auto ns = parse_ns(stem);
    return ns ? std::optional<double>(ns_to_seconds(*ns)) : std::nullopt;
  }
  return std::stod(stem);
}

// Frame times of an image folder: i / fps; else the names' own, when every
// name states one (the names are then sorted by it: natural order misplaces
// decimals of unequal length); else the index.
std::vector<double> folder_times(std::vector<std::string>& names, const fs::path& img_dir, double fps) {
  std::vector<double> t(names.size());
  for (std::size_t i = 0; i < names.size(); ++i) t[i] = fps > 0 ? static_cast<double>(i) / fps : static_cast<double>(i);
  if (fps > 0) return t;
  std::vector<std::pair<double, std::string>> named;
  for (const auto& n : names) {
    const auto v = name_time(fs::path(n).stem().string());
    if (!v) return t;
    named.emplace_back(*v, n);
  }
  std::stable_sort(named.begin(), named.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (std::size_t i = 0; i < named.size(); ++i) {
    if (i > 0 && !(named[i].first > named[i - 1].first))
      throw InputError((img_dir / named[i].second).string(), 0,
                       "states the same time as " + named[i - 1].second + " (frame times from the file names)");
    t[i] = named[i].first;
    names[i] = named[i].second;
  }
  return t;
}

Sequence read_folder(const std::string& root, double fps) {
  Sequence seq;
  seq.root = root;
  const fs::path dir(root);
  fs::path img_dir = dir;
  std::vector<std::string> names, same_depth, same_mask;
  for (const auto& n : list_images(dir)) {
    if (is_depth_name(n)) same_depth.push_back(n);
    else if (is_mask_name(n)) same_mask.push_back(n);
    else names.push_back(n);
  }
  // "rgb_0050.png" next to "label_0050.png" (Pop-up corridor samples): when
  // some names start with rgb, only those are frames.
  if (std::any_of(names.begin(), names.end(), [](const std::string& n) { return starts_with_ci(n, "rgb"); }))
    names.erase(std::remove_if(names.begin(), names.end(), [](const std::string& n) { return !starts_with_ci(n, "rgb"); }),
                names.end());
  if (names.empty()) {
    for (const char* sub : {"rgb", "raw_imgs", "images", "image", "color"}) {
      if (fs::is_directory(dir / sub) && !(names = list_images(dir / sub)).empty()) {
        img_dir = dir / sub;
        break;
      }
    }
  }
  if (names.empty()) throw InputError(root, 0, "folder holds no images (nor rgb/, raw_imgs/, images/)");
  const std::vector<double> times = folder_times(names, img_dir, fps);
  for (std::size_t i = 0; i < names.size(); ++i) {
    SequenceFrame f;
    f.timestamp = times[i];
    f.rgb_path = (img_dir / names[i]).lexically_normal().string();
    seq.frames.push_back(std::move(f));
  }

  auto companions = [&](std::initializer_list<const char*> subs, const std::vector<std::string>& same,
                        std::string SequenceFrame::*member, const char* what) {
    fs::path cdir = dir;
    std::vector<std::string> files = same;
    if (files.empty())
      for (const char* sub : subs)
        if (fs::is_directory(dir / sub) && (dir / sub) != img_dir && !(files = list_images(dir / sub)).empty()) {
          cdir = dir / sub;
          break;
        }
    if (files.empty()) return;
    std::vector<std::string*> targets;
    for (auto& f : seq.frames) targets.push_back(&(f.*member));
    const std::size_t n = attach(names, cdir, files, targets);
    if (n < names.size()) spdlog::warn("{}: {} found for {} of {} images", cdir.string(), what, n, names.size());
  };
  companions({"depth", "depth_imgs"}, same_depth, &SequenceFrame::depth_path, "depth");
  companions({"labels", "label", "masks", "mask"}, same_mask, &SequenceFrame::mask_path, "ground masks");

  // Optional pose file, line i = image i: "t tx ty tz qx qy qz qw".
  for (const char* pf : {"truth_cam_poses.txt", "poses.txt", "groundtruth.txt"}) {
    const std::string file = (dir / pf).string();
    if (!fs::exists(file)) continue;
    if (fps > 0) throw InputError(file, 0, "this pose file states the frame times: fps (--fps) is for folders without one");
    const PoseList poses = read_pose_list(file);
    if (poses.poses.size() != names.size())
      throw InputError(file, 0, std::to_string(poses.poses.size()) + " poses for " + std::to_string(names.size()) +
                                    " images (need one line per image)");
    for (std::size_t i = 0; i < names.size(); ++i) {
      seq.frames[i].timestamp = poses.stamps[i];
      seq.frames[i].T_world_cam_gt = poses.poses[i];
    }
    break;
  }
  return seq;
}

// cam0 of a EuRoC MAV folder: DIR/mav0/cam0, DIR/cam0 (DIR = mav0) or DIR.
std::optional<fs::path> euroc_cam0(const fs::path& dir) {
  for (const fs::path& c : {dir / "mav0" / "cam0", dir / "cam0", dir})
    if (fs::is_regular_file(c / "data.csv") && fs::is_directory(c / "data")) return c;
  return std::nullopt;
}

Sequence read_euroc(const std::string& root) {
  const auto cam0 = euroc_cam0(root);
  if (!cam0) throw InputError(join(root, "mav0/cam0/data.csv"), 0, "EuRoC sequence has no mav0/cam0/data.csv and data/");
  const std::string csv = (*cam0 / "data.csv").string();
  Sequence seq;
  seq.root = root;
  std::vector<std::string> missing;
  std::size_t listed = 0;
  double prev = 0;
  for (const TextRow& r : read_text_table(csv)) {  // "timestamp [ns],filename"
    require_columns(r, 2, csv);
    const auto ns = parse_ns(r.tokens[0]);
    if (!ns) throw InputError(csv, r.line, "'" + r.tokens[0] + "' is not a time in nanoseconds");
    SequenceFrame f;
    f.timestamp = ns_to_seconds(*ns);
    require_increasing(prev, f.timestamp, listed == 0, csv, r.line);
    prev = f.timestamp;
    ++listed;
    f.rgb_path = (*cam0 / "data" / r.tokens[1]).lexically_normal().string();
    if (!is_listed_file(f.rgb_path)) missing.push_back(f.rgb_path);
    else seq.frames.push_back(std::move(f));
  }
  warn_missing(csv, missing, listed);
  if (seq.frames.empty()) throw InputError(csv, 0, "no frames with existing images");
  return seq;
}

Sequence read_video(const std::string& file, double fps) {
  const VideoInfo v = probe_video(file);
  Sequence seq;
  seq.root = fs::path(file).parent_path().string();
  seq.video = file;
  for (std::size_t k = 0; k < v.stamps.size(); ++k) {
    SequenceFrame f;
    f.timestamp = fps > 0 ? static_cast<double>(k) / fps : v.stamps[k];
    if (k > 0 && !(f.timestamp > seq.frames.back().timestamp))
      throw InputError(file, 0, "frame " + std::to_string(k) + ": its time " + std::to_string(f.timestamp) +
                                    " s does not increase (previous " + std::to_string(seq.frames.back().timestamp) +
                                    " s); --fps sets the times instead");
    f.rgb_path = file;
    f.video_frame = static_cast<int>(k);
    seq.frames.push_back(std::move(f));
  }
  if (v.undecodable > 0)
    spdlog::warn("{}: {} frames did not decode and are skipped (the first before frame {} at {:.3f} s)", file,
                 v.undecodable, v.first_undecodable, seq.frames[static_cast<std::size_t>(v.first_undecodable)].timestamp);
  if (v.untimed > 0) spdlog::debug("{}: {} frames at the end without a time, timed one frame after the previous", file, v.untimed);
  if (v.listed > static_cast<int>(v.stamps.size()) + v.undecodable)
    spdlog::warn("{}: the container lists {} frames, {} decode (a truncated file?)", file, v.listed, v.stamps.size());
  return seq;
}

}  // namespace

std::string SequenceFrame::stem() const {
  if (video_frame < 0) return fs::path(rgb_path).stem().string();
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06d", video_frame);
  return buf;
}

Sequence read_sequence(const std::string& dir, DatasetFormat fmt, double fps) {
  const bool file = fs::is_regular_file(dir);
  if (!file && !fs::is_directory(dir)) throw InputError(dir, 0, "sequence folder or video file does not exist");
  if (fmt == DatasetFormat::kAuto) {
    if (file) fmt = DatasetFormat::kVideo;
    else if (fs::exists(fs::path(dir) / "rgb.txt")) fmt = DatasetFormat::kTum;
    else if (fs::exists(fs::path(dir) / "associations.txt")) fmt = DatasetFormat::kIcl;
    else if (euroc_cam0(dir)) fmt = DatasetFormat::kEuroc;
    else fmt = DatasetFormat::kFolder;
  }
  if (file != (fmt == DatasetFormat::kVideo))
    throw InputError(dir, 0, file ? "is a file, not a dataset folder (a video needs format auto or video)"
                                  : "format video needs a video file, not a folder");
  if (fps > 0 && fmt != DatasetFormat::kFolder && fmt != DatasetFormat::kVideo)
    throw InputError(dir, 0, "the sequence's list states its frame times: fps (--fps) is for image folders and videos");
  Sequence seq = fmt == DatasetFormat::kTum     ? read_tum(dir)
                 : fmt == DatasetFormat::kIcl   ? read_icl(dir)
                 : fmt == DatasetFormat::kEuroc ? read_euroc(dir)
                 : fmt == DatasetFormat::kVideo ? read_video(dir, fps)
                                                : read_folder(dir, fps);
  fs::path p = fs::path(dir).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  seq.name = file ? p.stem().string() : p.filename().string();
  return seq;
}

void require_image_size(const Sequence& seq, std::size_t first, cv::Size size) {
  for (std::size_t i = first; i < seq.frames.size(); ++i) {
    const SequenceFrame& f = seq.frames[i];
    if (f.video_frame >= 0) continue;
    const auto s = image_file_size(f.rgb_path);
    if (!s || *s == size) continue;
    const std::string dims = std::to_string(s->width) + "x" + std::to_string(s->height);
    const std::string want = std::to_string(size.width) + "x" + std::to_string(size.height);
    throw InputError(f.rgb_path, 0,
                     i > first ? "image is " + dims + ", the sequence's images before it and the camera " + want +
                                     " (mixed image sizes)"
                               : "image is " + dims + ", the camera's size is " + want);
  }
}

void to_standard_convention(Camera& cam, Sequence& seq) {
  if (!(cam.fy() < 0)) return;
  cam = cam.flip_y_convention();
  for (SequenceFrame& f : seq.frames)
    if (f.T_world_cam_gt) f.T_world_cam_gt = flip_y_pose(*f.T_world_cam_gt);
}

SE3 flip_y_pose(const SE3& T) {
  const Eigen::Matrix3d F = Eigen::Vector3d(1, -1, 1).asDiagonal();
  return SE3(Eigen::Matrix3d(F * T.rotation() * F), Eigen::Vector3d(F * T.translation()));
}

}  // namespace popslam
