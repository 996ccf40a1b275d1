// `popslam synth`: render a synthetic TUM RGB-D sequence; `popslam
// synth-segment`: segmentation training images with exact classes (docs/synth.md).
#include <spdlog/spdlog.h>

#include <filesystem>
#include <iostream>

#include "commands.h"
#include "popslam/core/progress.h"
#include "popslam/core/yaml_config.h"
#include "popslam/synth/segmentation_samples.h"
#include "popslam/synth/synth_sequence.h"

namespace popslam::cli {

void add_synth_command(CLI::App& app) {
  struct Args {
    std::string preset, scene, out, config, dump_scene;
    int frames = -1, width = 0, height = 0, samples = 0, seed = -1;
    double speed = 0, cam_height = 0;
    bool clean = false, print_config = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("synth", "render a synthetic low-texture sequence with exact ground truth");
  cmd->add_option("--preset", args->preset, "scene preset: room, corridor, corridor-turns, loop60, office");
  cmd->add_option("--scene", args->scene, "scene file (YAML/JSON, docs/synth.md)");
  cmd->add_option("--out", args->out, "output TUM RGB-D folder");
  cmd->add_option("--config", args->config, "YAML options {trajectory: ..., render: ...} (see --print-config)");
  cmd->add_option("--frames", args->frames, "number of frames (0 = walk the path once)")->check(at_least(0));
  cmd->add_option("--speed", args->speed, "walking speed [m/s]")->check(above(0));
  cmd->add_option("--height", args->cam_height, "camera height [m]")->check(above(0));
  cmd->add_option("--width", args->width, "image width [px]")->check(between(8, 16384));
  cmd->add_option("--image-height", args->height, "image height [px]")->check(between(8, 16384));
  cmd->add_option("--samples", args->samples, "anti-aliasing samples per axis (1 = off)")->check(between(1, 8));
  cmd->add_option("--seed", args->seed, "seed of trajectory jitter, textures and noise")->check(at_least(0));
  cmd->add_flag("--clean", args->clean, "no sensor noise, vignetting, exposure drift or motion blur");
  cmd->add_option("--dump-scene", args->dump_scene, "write the scene as a YAML scene file and exit");
  cmd->add_flag("--print-config", args->print_config, "print the documented default options and exit");
  cmd->callback([args] {
    synth::SynthOptions opt;
    if (args->print_config) {
      YamlWriter w(std::cout);
      opt.visit(w);
      return;
    }
    load_options(args->config, opt);
    if (args->frames >= 0) opt.trajectory.frames = args->frames;
    if (args->speed > 0) opt.trajectory.speed = args->speed;
    if (args->cam_height > 0) opt.trajectory.height = args->cam_height;
    if (args->width > 0) opt.render.width = args->width;
    if (args->height > 0) opt.render.height = args->height;
    if (args->samples > 0) opt.render.samples = args->samples;
    if (args->seed >= 0) opt.trajectory.seed = opt.render.seed = args->seed;
    if (args->clean) opt.render = opt.render.clean();
    if (args->preset.empty() == args->scene.empty()) throw Error("synth: give exactly one of --preset or --scene");
    const synth::Scene scene = args->preset.empty() ? synth::load_scene(args->scene) : synth::preset_scene(args->preset);
    if (!args->dump_scene.empty()) {
      synth::write_scene(args->dump_scene, scene);
      spdlog::info("wrote scene '{}' to {}", scene.name, args->dump_scene);
      return;
    }
    if (args->out.empty()) throw Error("synth: --out DIR is required");
    check_options_from(args->config, [&] { opt.check(); });
    std::unique_ptr<Progress> bar;
    const int n = synth::render_to_folder(scene, opt, args->out, [&](int i, int total) {
      if (!bar) bar = std::make_unique<Progress>("synth " + scene.name, static_cast<std::size_t>(total));
      bar->step();
      (void)i;
    });
    if (bar) bar->finish();
    spdlog::info("wrote {} frames of '{}' to {}", n, scene.name, args->out);
  });
}

void add_synth_segment_command(CLI::App& app) {
  struct Args {
    std::string out, config;
    int count = 0, width = 0, height = 0, views = 0, samples = 0, seed = -1;
    bool print_config = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "synth-segment", "render random indoor scenes with exact floor / wall / ceiling labels (segmenter training data)");
  cmd->add_option("--out", args->out, "output folder: rgb_*, classes_*, label_* PNGs and samples.csv");
  cmd->add_option("--count", args->count, "number of samples")->check(at_least(1));
  cmd->add_option("--seed", args->seed, "seed of scenes, poses and sensor effects")->check(at_least(0));
  cmd->add_option("--width", args->width, "image width [px]")->check(between(8, 16384));
  cmd->add_option("--image-height", args->height, "image height [px]")->check(between(8, 16384));
  cmd->add_option("--views-per-scene", args->views, "samples per random scene")->check(at_least(1));
  cmd->add_option("--samples", args->samples, "anti-aliasing samples per axis (1 = off)")->check(between(1, 8));
  cmd->add_option("--config", args->config, "YAML SegmentationSampleOptions (see --print-config)");
  cmd->add_flag("--print-config", args->print_config, "print the documented default options and exit");
  cmd->callback([args] {
    synth::SegmentationSampleOptions opt;
    if (args->print_config) {
      YamlWriter w(std::cout);
      opt.visit(w);
      return;
    }
    load_options(args->config, opt);
    if (args->seed >= 0) opt.seed = args->seed;
    if (args->width > 0) opt.width = args->width;
    if (args->height > 0) opt.height = args->height;
    if (args->views > 0) opt.views_per_scene = args->views;
    if (args->samples > 0) opt.samples = args->samples;
    if (args->out.empty()) throw Error("synth-segment: --out DIR is required");
    if (args->count < 1) throw Error("synth-segment: --count N is required");
    if (std::filesystem::exists(args->out) && !std::filesystem::is_directory(args->out))
      throw Error("synth-segment: --out " + args->out + " is an existing file");
    check_options_from(args->config, [&] { opt.check(); });
    Progress bar("synth-segment", static_cast<std::size_t>(args->count), true, "samples/s");
    const auto f = synth::write_segmentation_samples(opt, args->count, args->out, [&](int, int) { bar.step(); });
    bar.finish();
    spdlog::info("wrote {} samples to {}; pixel fractions: other {:.3f}, floor {:.3f}, wall {:.3f}, ceiling {:.3f}, "
                 "ignore {:.3f}",
                 args->count, args->out, f[0], f[1], f[2], f[3], f[4]);
  });
}

}  // namespace popslam::cli
