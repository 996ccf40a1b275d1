// popslam report: the HTML report of a run folder (report/report_html.h).
#include <iostream>

#include "commands.h"
#include "popslam/report/report_html.h"

namespace popslam::cli {

void add_report_options(CLI::App* cmd, ReportOptions& o) {
  cmd->add_option("--dataset", o.dataset, "the run's dataset folder: the keyframes' images in the report");
  cmd->add_option("--align", o.align, "ground truth alignment for the ATE and the map: none | se3 | sim3 | auto (none when the run started from the GT, else sim3)")
      ->check(CLI::IsMember({"auto", "none", "se3", "sim3"}))
      ->capture_default_str();
  cmd->add_option("--max-points", o.max_cloud_points, "cloud.ply is thinned to at most this many points")
      ->check(at_least(1))
      ->capture_default_str();
  cmd->add_option("--max-thumbnails", o.thumbnails.max_keyframes, "at most this many keyframes get images (evenly spread; 0 = none)")
      ->check(at_least(0))
      ->capture_default_str();
}

void add_report_command(CLI::App& app) {
  auto o = std::make_shared<ReportOptions>();
  auto out = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand(
      "report", "one self-contained HTML file of a run: 3D map (planes, cloud, cameras, trajectory, GT), plots (trajectory, "
                "ATE / RPE, stage timings, graph, tracking), keyframe images with labels and depth, the run's figures");
  cmd->add_option("run", o->run_dir, "output folder of popslam run")->required();
  cmd->add_option("--gt", o->gt, "ground-truth TUM trajectory (default: the run's groundtruth_keyframes.txt)");
  cmd->add_option("--out", *out, "the HTML file (default RUN/report.html)");
  add_report_options(cmd, *o);
  cmd->callback([o, out] { std::cout << "report: " << write_report(*o, *out) << "\n"; });
}

}  // namespace popslam::cli
