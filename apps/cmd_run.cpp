// popslam run | config --defaults | eval-depth | eval-planes (issue 5).
#include <iostream>

#include "commands.h"
#include "popslam/eval/map_eval.h"
#include "popslam/pipeline/run_sequence.h"
#include "popslam/report/report_html.h"

namespace popslam::cli {

void add_run_command(CLI::App& app) {
  auto cfg = std::make_shared<RunConfig>();
  auto format = std::make_shared<std::string>(enum_name(cfg->format));
  auto* run = app.add_subcommand("run", "Pop-up Plane SLAM over a sequence; writes trajectory, planes, cloud, depth, labels, stats");
  run->add_option("--dataset", cfg->dataset, "sequence folder (TUM, ICL-NUIM, EuRoC mav0 or image folder) or video file")->required();
  run->add_option("--format", *format, "auto | tum | icl | folder | euroc | video")->default_str("auto");
  run->add_option("--fps", cfg->fps, "frame rate: frame i at i / F s (image folders, videos; default: times from the file names or the video)")
      ->check(between(1e-3, 1e4));
  run->add_option("--camera", cfg->camera, "camera preset (tum-fr1, tum-fr2, tum-fr3, icl) or calibration YAML")->required();
  run->add_option("--config", cfg->config, "run configuration YAML (see `popslam config --defaults`)");
  run->add_option("--masks", cfg->masks, "folder of <rgb stem>.png ground masks (255 = ground)");
  run->add_flag("--init-from-gt", cfg->init_from_gt, "start from the ground-truth pose of the first frame that has one (metric; as the paper on TUM)");
  run->add_option("--odometry", cfg->odometry, "TUM trajectory of an external metric odometry: its keyframe-to-keyframe motions replace the feature odometry (odometry.source = file)");
  // Refused at parse time, so a value left at 0 in cfg means "not given".
  run->add_option("--keyframe-every", cfg->keyframe_every, "every N-th frame is a keyframe (default: config keyframes.every, 0 = automatic: by motion where odometry.source = direct | hybrid tracks every frame, else the frames keyframes.interval_s (1/3 s) apart: every 10th at 30 Hz)")
      ->check(at_least(1));
  run->add_option("--first-frame", cfg->first_frame, "start at this frame index (0-based; default 0; with --init-from-gt at the first frame from here with a GT pose)")
      ->check(at_least(0));
  run->add_option("--camera-height", cfg->camera_height, "camera height for the vanishing-point start [m] (default: config, 1.0)")
      ->check(above(0));
  run->add_flag("!--no-progress", cfg->progress, "no progress bar");
  run->add_option("--out", cfg->out, "output folder")->required();
  auto report = std::make_shared<bool>(false);
  run->add_flag("--report", *report, "also write OUT/report.html (as `popslam report OUT --dataset DATASET`)");
  run->callback([cfg, format, report] {
    cfg->format = parse_enum<DatasetFormat>(*format, "--format");
    run_sequence(*cfg);
    if (*report) {
      ReportOptions o;
      o.run_dir = cfg->out;
      o.dataset = cfg->dataset;
      std::cout << "report: " << write_report(o) << "\n";
    }
  });

  auto* config = app.add_subcommand("config", "print the documented configuration");
  auto defaults = std::make_shared<bool>(false);
  config->add_flag("--defaults", *defaults, "print every option with its default and meaning (YAML)");
  config->callback([defaults] {
    if (!*defaults) throw CLI::CallForHelp();
    std::cout << default_config_yaml();
  });

  struct EvalArgs {
    std::string dataset, format = "auto", camera, pred;
    bool json = false;
  };
  auto ed = std::make_shared<EvalArgs>();
  auto* edc = app.add_subcommand("eval-depth", "depth error of a run's depth/ against GT depth (mean abs error, % within 0.1 m, coverage)");
  edc->add_option("--dataset", ed->dataset, "sequence folder with GT depth")->required();
  edc->add_option("--format", ed->format, "auto | tum | icl | folder");
  edc->add_option("--camera", ed->camera, "camera preset or calibration YAML")->required();
  edc->add_option("--pred", ed->pred, "folder of predicted depth PNGs (OUT/depth)")->required();
  edc->add_flag("--json", ed->json, "one JSON object");
  edc->callback([ed] {
    const DatasetFormat format = parse_enum<DatasetFormat>(ed->format, "--format");
    std::cout << depth_eval_report(evaluate_depth_dir(ed->dataset, format, ed->camera, ed->pred), ed->json);
  });

  auto ep = std::make_shared<EvalArgs>();
  auto* epc = app.add_subcommand("eval-planes", "normal error of a run's planes against RANSAC planes of the GT depth");
  epc->add_option("--dataset", ep->dataset, "sequence folder with GT depth")->required();
  epc->add_option("--format", ep->format, "auto | tum | icl | folder");
  epc->add_option("--camera", ep->camera, "camera preset or calibration YAML")->required();
  epc->add_option("--run", ep->pred, "output folder of popslam run (planes.json, trajectory.txt)")->required();
  epc->add_flag("--json", ep->json, "one JSON object");
  epc->callback([ep] {
    const DatasetFormat format = parse_enum<DatasetFormat>(ep->format, "--format");
    std::cout << plane_eval_report(evaluate_planes_dir(ep->dataset, format, ep->camera, ep->pred), ep->json);
  });
}

}  // namespace popslam::cli
