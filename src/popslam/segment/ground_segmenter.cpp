#include "popslam/segment/ground_segmenter.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "popslam/segment/class_upsampling.h"
#include "popslam/segment/segment_classes.h"

namespace popslam {

namespace fs = std::filesystem;

void SegmentOptions::check() const {
  masks.check();
  classical.check();
  if (backend == SegmentBackend::kOnnx) onnx.check();
  learned.check();
}

namespace {
void warn(SegmentationResult& r, const std::string& who, const std::string& msg) {
  spdlog::warn("{}: {}", who, msg);
  r.warnings.push_back(msg);
}
}  // namespace

bool usable_image(const cv::Mat& img, SegmentationResult& r, const std::string& who) {
  if (!img.empty() && img.depth() == CV_8U && (img.channels() == 1 || img.channels() == 3)) return true;
  warn(r, who, "empty or non-8-bit image");
  return false;
}

namespace {

// Trailing run of digits (with an optional decimal part) of a stem:
// "label_0050" -> "0050", "1341841278.8427" -> "1341841278.8427",
// "0003_rgb_raw" -> "0003" (first run when the stem ends in letters).
std::string frame_number(const std::string& stem) {
  int end = static_cast<int>(stem.size());
  while (end > 0 && !std::isdigit(static_cast<unsigned char>(stem[end - 1]))) --end;
  if (end == 0) return "";
  int begin = end;
  while (begin > 0 && (std::isdigit(static_cast<unsigned char>(stem[begin - 1])) || stem[begin - 1] == '.')) --begin;
  while (begin < end && stem[begin] == '.') ++begin;
  return stem.substr(begin, end - begin);
}

std::optional<double> parse_time(const std::string& num) {
  if (num.find('.') == std::string::npos) return std::nullopt;  // frame index, not a time
  try {
    return std::stod(num);
  } catch (...) {
    return std::nullopt;
  }
}

// Numbers compare as integers when both are plain digit runs ("50" == "0050").
bool same_number(const std::string& a, const std::string& b) {
  if (a.empty() || b.empty()) return false;
  if (a == b) return true;
  const bool da = std::all_of(a.begin(), a.end(), ::isdigit), db = std::all_of(b.begin(), b.end(), ::isdigit);
  if (!da || !db) return false;
  const auto strip = [](const std::string& s) {
    const size_t p = s.find_first_not_of('0');
    return p == std::string::npos ? std::string("0") : s.substr(p);
  };
  return strip(a) == strip(b);
}

class ClassicalGroundSegmenter : public GroundSegmenter {
 public:
  explicit ClassicalGroundSegmenter(const ClassicalSegmenterOptions& o) : opt_(o) {
    opt_.check();
    // OpenCV builds its 8-bit Lab conversion tables on first use (~100 ms
    // measured, once per process): done here so the first frame does not
    // stall a live run. Results do not depend on it.
    cv::Mat lab;
    cv::cvtColor(cv::Mat(1, 1, CV_8UC3, cv::Scalar::all(128)), lab, cv::COLOR_BGR2Lab);
  }
  SegmentationResult segment(const cv::Mat& bgr, const SegmentationHints& h) override {
    SegmentationResult r;
    if (!usable_image(bgr, r, "classical segmenter")) return r;
    ClassicalSegmentation c = segment_floor_classical(bgr, opt_, h.camera, h.T_world_cam);
    r.mask = c.mask;
    r.ok = !r.mask.empty();
    return r;
  }
  std::string name() const override { return "classical"; }

 private:
  ClassicalSegmenterOptions opt_;
};

class OnnxGroundSegmenter : public GroundSegmenter {
 public:
  explicit OnnxGroundSegmenter(const OnnxSegmenterOptions& o) : net_(o) {}
  SegmentationResult segment(const cv::Mat& bgr, const SegmentationHints&) override {
    SegmentationResult r;
    if (!usable_image(bgr, r, "onnx segmenter")) return r;
    if (net_.options().has_classes()) {
      // Bilinear per class: the floor channel is the floor-only path's probability exactly.
      segmentation_from_classes(upsample_bilinear(net_.class_probabilities(bgr), bgr.size()),
                                net_.options().threshold, r);
      return r;
    }
    r.probability = net_.probability(bgr);
    cv::compare(r.probability, net_.options().threshold, r.mask, cv::CMP_GT);
    r.ok = true;
    return r;
  }
  std::string name() const override { return "onnx"; }

 private:
  OnnxGroundNet net_;
};

}  // namespace

MaskFolderSegmenter::MaskFolderSegmenter(const MaskFolderOptions& opt) : opt_(opt) {
  opt_.check();
  if (opt_.dir.empty()) throw InputError("segment.masks.dir", 0, "no mask folder given");
  if (!fs::is_directory(opt_.dir)) throw InputError(opt_.dir, 0, "mask folder not found");
  for (const auto& e : fs::directory_iterator(opt_.dir)) {
    if (!e.is_regular_file()) continue;
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (ext != ".png" && ext != ".pgm" && ext != ".bmp" && ext != ".jpg" && ext != ".jpeg" && ext != ".tif" &&
        ext != ".tiff")
      continue;
    if (!opt_.prefix.empty() && e.path().filename().string().rfind(opt_.prefix, 0) != 0) continue;
    Entry en;
    en.path = e.path().string();
    en.stem = e.path().stem().string();
    en.number = frame_number(en.stem);
    en.time = parse_time(en.number);
    entries_.push_back(en);
  }
  std::sort(entries_.begin(), entries_.end(), [](const Entry& a, const Entry& b) { return a.path < b.path; });
  if (entries_.empty()) throw InputError(opt_.dir, 0, "mask folder holds no images");
}

std::string MaskFolderSegmenter::find_mask(const SegmentationHints& h) const {
  // 1. identical stem; 2. same frame number ("rgb_0050" <-> "label_0050");
  // 3. nearest timestamp within max_dt.
  if (!h.stem.empty())
    for (const auto& e : entries_)
      if (e.stem == h.stem) return e.path;
  const std::string num = frame_number(h.stem);
  if (!num.empty() && !parse_time(num)) {
    const Entry* hit = nullptr;
    for (const auto& e : entries_)
      if (same_number(e.number, num)) {
        if (hit) return "";  // ambiguous: refuse rather than guess
        hit = &e;
      }
    if (hit) return hit->path;
  }
  std::optional<double> t = h.timestamp;
  if (!t) t = parse_time(num);
  if (t) {
    const Entry* best = nullptr;
    for (const auto& e : entries_)
      if (e.time && std::abs(*e.time - *t) <= opt_.max_dt && (!best || std::abs(*e.time - *t) < std::abs(*best->time - *t)))
        best = &e;
    if (best) return best->path;
  }
  return "";
}

SegmentationResult MaskFolderSegmenter::segment(const cv::Mat& bgr, const SegmentationHints& h) {
  SegmentationResult r;
  const std::string path = find_mask(h);
  if (path.empty()) {
    warn(r, "masks segmenter", "no mask in " + opt_.dir + " for frame '" + h.stem + "'");
    return r;
  }
  const cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (m.empty() || m.depth() != CV_8U || m.channels() != 1) {
    warn(r, "masks segmenter", path + ": not an 8-bit single-channel mask");
    return r;
  }
  if (!bgr.empty() && m.size() != bgr.size()) {
    warn(r, "masks segmenter",
         path + ": mask is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) + ", image is " +
             std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows));
    return r;
  }
  cv::compare(m, 127, r.mask, cv::CMP_GT);
  r.ok = true;
  return r;
}

std::unique_ptr<GroundSegmenter> make_ground_segmenter(const SegmentOptions& opt) {
  opt.check();
  if (opt.backend == SegmentBackend::kMasks) return std::make_unique<MaskFolderSegmenter>(opt.masks);
  if (opt.backend == SegmentBackend::kOnnx) return std::make_unique<OnnxGroundSegmenter>(opt.onnx);
  if (opt.backend == SegmentBackend::kLearned) return make_learned_segmenter(opt.learned, opt.classical);
  return std::make_unique<ClassicalGroundSegmenter>(opt.classical);
}

}  // namespace popslam
