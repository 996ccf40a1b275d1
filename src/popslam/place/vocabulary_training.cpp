#include "popslam/place/vocabulary_training.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "popslam/core/error.h"
#include "popslam/odometry/feature_odometry.h"

namespace popslam {

namespace fs = std::filesystem;

void VocabularyTrainingOptions::check() const {
  tree.check();
  if (max_features < 1) throw Error("vocabulary training: max_features must be >= 1");
  if (max_images < 0) throw Error("vocabulary training: max_images must be >= 0");
}

std::vector<std::string> list_training_images(const std::vector<std::string>& folders) {
  std::vector<std::string> out;
  for (const std::string& dir : folders) {
    if (!fs::is_directory(dir)) throw InputError(dir, 0, "not a folder of training images");
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
      if (!e.is_regular_file()) continue;
      std::string ext = e.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") out.push_back(e.path().string());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

VocabularyTrainingResult train_vocabulary(const std::vector<std::string>& folders,
                                          const VocabularyTrainingOptions& opt) {
  opt.check();
  std::vector<std::string> files = list_training_images(folders);
  if (files.empty()) {
    std::string names;
    for (const std::string& f : folders) names += (names.empty() ? "" : ", ") + f;
    throw Error("vocabulary: no *.png / *.jpg image below " + names);
  }
  if (opt.max_images > 0 && static_cast<int>(files.size()) > opt.max_images) {
    std::vector<std::string> picked;
    for (int i = 0; i < opt.max_images; ++i)
      picked.push_back(files[static_cast<std::size_t>(i) * files.size() / static_cast<std::size_t>(opt.max_images)]);
    files = std::move(picked);
  }
  FeatureOdometryOptions orb;
  orb.max_features = opt.max_features;
  VocabularyTrainingResult r;
  std::vector<cv::Mat> descriptors;
  for (const std::string& file : files) {
    const cv::Mat image = cv::imread(file, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
    // 16-bit PNGs are depth maps of RGB-D sets that sit beside the colour images.
    if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
      ++r.skipped;
      spdlog::debug("vocabulary: skipped {} (unreadable or not an 8-bit grey / colour image)", file);
      continue;
    }
    const FeatureFrame f = extract_features(image, orb);
    if (f.descriptors.empty()) continue;
    ++r.images;
    r.descriptors += static_cast<std::size_t>(f.descriptors.rows);
    descriptors.push_back(f.descriptors);
  }
  if (r.skipped > 0) spdlog::warn("vocabulary: skipped {} files that are not 8-bit grey or colour images", r.skipped);
  if (descriptors.empty()) throw Error("vocabulary: no ORB features in the training images");
  r.vocabulary = Vocabulary::train(descriptors, opt.tree);
  return r;
}

}  // namespace popslam
