// Bag-of-words scores on real images (ICSL corridor, ../shared/data): an
// image is more like a shifted, blurred copy of itself and like the next
// frame than like a frame seconds away.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "popslam/odometry/feature_odometry.h"
#include "popslam/place/keyframe_database.h"
#include "popslam/place/vocabulary.h"

namespace popslam {
namespace {

namespace fs = std::filesystem;
const std::string kIcsl = std::string(POPSLAM_SHARED_DIR) + "/data/icsl_corridor_train/rgb";

std::string frame(int i) {
  char name[32];
  std::snprintf(name, sizeof name, "/%010d.png", i);
  return kIcsl + name;
}

cv::Mat descriptors_of(const cv::Mat& image) {
  FeatureOdometryOptions o;
  o.max_features = 500;
  return extract_features(image, o).descriptors;
}

// 5 px right, 3 px down, 5x5 Gaussian blur: what a small camera shake does.
cv::Mat shaken(const cv::Mat& image) {
  cv::Mat shifted, out;
  const cv::Mat t = (cv::Mat_<double>(2, 3) << 1, 0, 5, 0, 1, 3);
  cv::warpAffine(image, shifted, t, image.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  cv::GaussianBlur(shifted, out, cv::Size(5, 5), 1.0);
  return out;
}

class PlaceRecognition : public testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(frame(81))) GTEST_SKIP() << "ICSL corridor frames missing: " << kIcsl;
    // Trained on every 5th frame (81, 86, ...): the frames scored below
    // (102, 103, 202, 222) are not among them.
    std::vector<cv::Mat> train;
    for (int i = 81; i <= 230; i += 5) train.push_back(descriptors_of(cv::imread(frame(i))));
    VocabularyOptions o;
    o.branching = 8;
    o.levels = 3;
    vocab_ = Vocabulary::train(train, o);
  }
  BowVector bow(const cv::Mat& image) const { return vocab_.transform(descriptors_of(image)); }
  Vocabulary vocab_;
};

TEST_F(PlaceRecognition, NearImagesScoreHigherThanDistantOnes) {
  const cv::Mat img = cv::imread(frame(102));
  const BowVector q = bow(img);
  const double copy = l1_score(q, bow(shaken(img)));
  const double next = l1_score(q, bow(cv::imread(frame(103))));
  const double far1 = l1_score(q, bow(cv::imread(frame(202))));
  const double far2 = l1_score(q, bow(cv::imread(frame(222))));
  // Measured 0.67 (copy) and 0.63 (next) against 0.29 (both distant
  // frames). A vocabulary that did not tell places apart would give ratios
  // near 1; 1.5 leaves room for other ORB or OpenCV builds.
  for (double far : {far1, far2}) {
    EXPECT_GT(copy, 1.5 * far);
    EXPECT_GT(next, 1.5 * far);
  }
}

// Every 10th frame from 83 in a database; the shaken copy of each must find
// its own frame first among the 15, and score it at least `margin` times
// every frame 50 or more frames (1.7 s) away.
void expect_finds_shaken_copies(const Vocabulary& vocab, double margin) {
  const auto bow = [&](const cv::Mat& image) { return vocab.transform(descriptors_of(image)); };
  KeyframeDatabaseOptions o;
  o.min_id_gap = 0;
  o.max_results = 15;
  KeyframeDatabase db(o);
  std::vector<cv::Mat> images;
  for (int i = 83; i <= 230; i += 10) {
    images.push_back(cv::imread(frame(i)));
    db.add(i, bow(images.back()));
  }
  for (std::size_t k = 0; k < images.size(); ++k) {
    const int id = 83 + 10 * static_cast<int>(k);
    const std::vector<PlaceMatch> r = db.query(bow(shaken(images[k])), 1000);
    ASSERT_FALSE(r.empty());
    EXPECT_EQ(r[0].id, id);
    for (const PlaceMatch& m : r)
      if (std::abs(m.id - id) >= 50) {
        EXPECT_GT(r[0].score, margin * m.score) << id << " vs " << m.id;
      }
  }
}

TEST_F(PlaceRecognition, DatabaseFindsTheFrameOfAShakenCopy) {
  // None of these frames was trained on (they are 83 + 10 i). Measured: the
  // smallest ratio is 1.47 (frame 153); its 10-frame neighbours come close
  // (0.45 against 0.47), as a view 0.3 s later should.
  expect_finds_shaken_copies(vocab_, 1.3);
}

TEST_F(PlaceRecognition, ShippedVocabulary) {
  // The shipped file loads with the shape models/README.md gives and ranks
  // like the small one. It was trained on all 150 ICSL frames, so this is a
  // check of the file, not a measure of how well it generalises. Measured:
  // smallest ratio 4.09 (10,000 words tell frames apart better than the
  // small tree's 512); 2.5 fails a file that lost that.
  const Vocabulary v = Vocabulary::load(std::string(POPSLAM_SOURCE_DIR) + "/models/" + kShippedVocabularyFile);
  EXPECT_EQ(v.branching(), 10);
  EXPECT_EQ(v.levels(), 4);
  EXPECT_GT(v.word_count(), 9000u);
  expect_finds_shaken_copies(v, 2.5);
}

}  // namespace
}  // namespace popslam
