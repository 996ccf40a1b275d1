#pragma once
// Training a vocabulary from folders of images: every *.png / *.jpg below
// them (recursively, sorted by path so the result does not depend on the
// file system's order), ORB features as the odometry extracts them
// (odometry/feature_odometry.h), then Vocabulary::train.
#include <string>
#include <vector>

#include "popslam/place/vocabulary.h"

namespace popslam {

struct VocabularyTrainingOptions {
  VocabularyOptions tree;
  int max_features = 1000;
  int max_images = 0;

  template <class V>
  void visit(V& v) {
    v("tree", tree, "the vocabulary tree");
    v("max_features", max_features, "ORB features per training image");
    v("max_images", max_images, "at most this many images, evenly spaced over the sorted list (0 = all)");
  }
  void check() const;
};

struct VocabularyTrainingResult {
  Vocabulary vocabulary;
  int images = 0;           // used
  int skipped = 0;          // not 8-bit (depth maps) or unreadable
  std::size_t descriptors = 0;
};

/// The image files below the folders, sorted by path (InputError naming a
/// folder that does not exist).
std::vector<std::string> list_training_images(const std::vector<std::string>& folders);

/// Throws popslam::Error when there is no image or no image gives a descriptor.
VocabularyTrainingResult train_vocabulary(const std::vector<std::string>& folders,
                                          const VocabularyTrainingOptions& opt);

}  // namespace popslam
