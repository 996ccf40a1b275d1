// `popslam synth`: render a synthetic TUM RGB-D sequence (docs/synth.md).
#include <spdlog/spdlog.h>

#include <iostream>

#include "commands.h"
#include "popslam/core/progress.h"
#include "popslam/core/yaml_config.h"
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
    opt.check();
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

}  // namespace popslam::cli
