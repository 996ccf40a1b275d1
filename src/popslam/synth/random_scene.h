#pragma once
// Random indoor scenes for segmentation training data (docs/synth.md,
// "synth-segment"): rooms, L-shaped rooms, corridors (straight, with a turn
// or a T junction) and open offices with randomised geometry, materials,
// furniture, doors, baseboards and lights. Variety matters more than the
// realism of any one scene: the network trained on them must work on real
// corridors, offices, carpets, wooden and glossy floors.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "popslam/synth/scene.h"

namespace popslam::synth {

struct RandomSceneOptions {
  double ceiling_probability = 0.9;
  int max_boxes = 12;
  int max_doors = 6;
  int max_lights = 8;
  double floor_poster_probability = 0.25;
  double floor_pattern_probability = 0.4;
  double wall_poster_probability = 0.4;

  template <class V>
  void visit(V& v) {
    v("ceiling_probability", ceiling_probability, "share of scenes with a ceiling [0-1]");
    v("max_boxes", max_boxes, "furniture boxes per scene at most (desks, cabinets, shelves, boxes)");
    v("max_doors", max_doors, "doors per scene at most");
    v("max_lights", max_lights, "point lights per scene at most (at least 1)");
    v("floor_poster_probability", floor_poster_probability, "share of floors with posters (rugs, markings) [0-1]");
    v("floor_pattern_probability", floor_pattern_probability, "share of floors with a tile/plank grid [0-1]");
    v("wall_poster_probability", wall_poster_probability, "share of scenes with wall posters [0-1]");
  }
  void check() const;
};

/// Deterministic for a seed on every platform (std::mt19937 mapped by hand,
/// never the standard distributions). scene.name is the kind: "room",
/// "l-room", "corridor", "corridor-turn", "corridor-t" or "open-office".
Scene random_scene(const RandomSceneOptions& opt, std::uint32_t seed);

/// Uniform draws from a std::mt19937 with our own mappings (the standard
/// distributions are implementation-defined).
class SceneRng {
 public:
  explicit SceneRng(std::uint32_t seed) : g_(seed) {}
  double uniform();                      // [0, 1)
  double uniform(double lo, double hi);  // [lo, hi)
  double log_uniform(double lo, double hi);
  int integer(int lo, int hi);           // [lo, hi], both inclusive
  bool chance(double p) { return uniform() < p; }

 private:
  std::mt19937 g_;
};

/// A seed derived from a base seed and an index (splitmix-style mixing, so
/// neighbouring indices give unrelated streams).
std::uint32_t mix_seed(std::uint32_t seed, std::uint32_t index);

/// A uniform point of the scene's floor that `accept`s, by rejection from
/// the floor's bounding box (nullopt after `tries` draws).
std::optional<Eigen::Vector2d> random_floor_point(const Scene& scene, SceneRng& rng,
                                                  const std::function<bool(const Eigen::Vector2d&)>& accept, int tries);

/// Where a camera may stand: inside a floor polygon, at least `wall_margin`
/// from every wall segment and outside every box footprint grown by
/// `box_margin`.
bool free_floor_point(const Scene& scene, const Eigen::Vector2d& p, double wall_margin, double box_margin);

}  // namespace popslam::synth
