// `popslam vocabulary`: train the place-recognition vocabulary from folders
// of images and save it (docs/place.md).
#include <spdlog/spdlog.h>

#include <chrono>
#include <iostream>

#include "commands.h"
#include "popslam/core/timing.h"
#include "popslam/place/vocabulary_training.h"

namespace popslam::cli {

void add_vocabulary_command(CLI::App& app) {
  struct Args {
    std::vector<std::string> images;
    std::string out;
    VocabularyTrainingOptions opt;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "vocabulary", "train a vocabulary tree of ORB descriptors for place recognition (*.png / *.jpg below the folders)");
  cmd->add_option("--images", a->images, "folder of training images (searched recursively; repeatable)")->required();
  cmd->add_option("--out", a->out, "vocabulary file to write")->required();
  cmd->add_option("--k", a->opt.tree.branching, "children per node")->check(between(2, 255))->capture_default_str();
  cmd->add_option("--levels", a->opt.tree.levels, "depth of the tree: at most k^levels words")
      ->check(between(1, 10))
      ->capture_default_str();
  cmd->add_option("--iterations", a->opt.tree.iterations, "k-medians centre updates per node")
      ->check(at_least(0))
      ->capture_default_str();
  cmd->add_option("--max-features", a->opt.max_features, "ORB features per image")->check(at_least(1))->capture_default_str();
  cmd->add_option("--max-images", a->opt.max_images, "at most this many images, evenly spaced over the sorted list (0 = all)")
      ->check(at_least(0))
      ->capture_default_str();
  cmd->add_option("--seed", a->opt.tree.seed, "seed of the clustering")->check(at_least(0))->capture_default_str();
  cmd->callback([a] {
    const auto t0 = std::chrono::steady_clock::now();
    const VocabularyTrainingResult r = train_vocabulary(a->images, a->opt);
    const double train_s = ms_since(t0) / 1000.0;
    r.vocabulary.save(a->out);
    std::cout << "images: " << r.images << "\n"
              << "descriptors: " << r.descriptors << "\n"
              << "words: " << r.vocabulary.word_count() << "\n"
              << "nodes: " << r.vocabulary.node_count() << "\n"
              << "time_s: " << train_s << "\n";
    spdlog::info("wrote {} ({} words, k = {}, L = {})", a->out, r.vocabulary.word_count(), a->opt.tree.branching,
                 a->opt.tree.levels);
  });
}

}  // namespace popslam::cli
