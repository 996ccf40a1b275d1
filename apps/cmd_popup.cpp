// popslam popup | popup-eval: thin wrappers over popup/popup.h and
// eval/popup_eval.h.
#include <spdlog/spdlog.h>

#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "commands.h"
#include "popslam/core/error.h"
#include "popslam/core/yaml_config.h"
#include "popslam/core/progress.h"
#include "popslam/eval/popup_eval.h"
#include "popslam/eval/tops_eval.h"
#include "popslam/io/calibration.h"
#include "popslam/io/image_io.h"
#include "popslam/lines/edge_selection.h"
#include "popslam/lines/line_detector.h"
#include "popslam/popup/popup.h"
#include "popslam/popup/popup_io.h"
#include "popslam/popup/vanishing_points.h"
#include "popslam/segment/ceiling_segmentation.h"
#include "popslam/segment/ground_segmenter.h"

namespace popslam::cli {
namespace {

// Everything `popup` reads from its --config YAML (each block optional).
struct PopupCommandOptions {
  PopupOptions popup;
  LineDetectorOptions lines;
  EdgeSelectionOptions edges;
  CeilingEdgeOptions ceiling_edges;
  VanishingPointOptions vp;
  SegmentOptions segment;
  template <class V>
  void visit(V& v) {
    v("popup", popup, "pop-up geometry and depth uncertainty");
    v("lines", lines, "line segment detection");
    v("edges", edges, "ground-wall edge selection");
    v("ceiling_edges", ceiling_edges, "ceiling-wall edge selection (--ceiling-mask, --ceiling-classical)");
    v("vp", vp, "vanishing-point rotation (--pose-from-vp)");
    v("segment", segment, "ground segmentation when --mask is not given");
  }
};

struct PopupArgs {
  std::string image, camera, mask, pose, out, config, ceiling_mask;
  double height = 1.0, roll_deg = 0, pitch_deg = 0, ceiling_height = 0;
  bool ceiling_classical = false;
  bool pose_from_vp = false;
  int cloud_step = 2;
};

SE3 parse_pose(const std::string& s) {
  std::istringstream is(s);
  double v[7];
  for (double& x : v)
    if (!(is >> x)) throw Error("--pose needs 7 numbers \"tx ty tz qx qy qz qw\"");
  std::string rest;
  if (is >> rest) throw Error("--pose: trailing text '" + rest + "'");
  const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  if (!(q.norm() > 1e-9)) throw Error("--pose: zero quaternion");
  return SE3(q.normalized(), Eigen::Vector3d(v[0], v[1], v[2]));
}

void run_popup(const PopupArgs& a, CLI::App* cmd) {
  PopupCommandOptions o;
  load_options(a.config, o);
  check_options_from(a.config, [&] { o.popup.check(); });
  const Camera cam = load_camera(a.camera);
  if (!cam.is_standard())
    throw InputError(a.camera, 0, "pop-up needs fy > 0 and no distortion (undistort first; ICL: use a flipped image)");
  const cv::Mat rgb = load_rgb(a.image);
  if (rgb.cols != cam.width() || rgb.rows != cam.height())
    throw InputError(a.image, 0, "image is " + std::to_string(rgb.cols) + "x" + std::to_string(rgb.rows) +
                                     " but the camera is " + std::to_string(cam.width()) + "x" +
                                     std::to_string(cam.height()));
  const LineSegments lines = detect_lines(rgb, o.lines);

  // One VP frame for --pose-from-vp and the pop-up's Manhattan wall snapping.
  const auto vp = estimate_manhattan_rotation(cam, lines, o.vp);
  SE3 T;
  if (cmd->count("--pose")) {
    T = parse_pose(a.pose);
  } else if (a.pose_from_vp) {
    if (!vp.ok) throw Error("--pose-from-vp: " + vp.message + " (give --roll/--pitch instead)");
    T = pose_from_vanishing_points(vp, a.height);
    const auto rph = roll_pitch_height(T);
    spdlog::info("VP pose: roll {:.2f} deg, pitch {:.2f} deg, height {:.2f} m ({} inlier lines)",
                 rph.roll * 180 / M_PI, rph.pitch * 180 / M_PI, rph.height, vp.inliers);
  } else {
    T = pose_from_roll_pitch_height(a.roll_deg * M_PI / 180, a.pitch_deg * M_PI / 180, a.height);
  }

  cv::Mat mask;
  if (!a.mask.empty()) {
    mask = load_mask(a.mask);
  } else {
    auto seg = make_ground_segmenter(o.segment);
    SegmentationHints hints;
    hints.camera = cam;
    hints.T_world_cam = T;
    auto r = seg->segment(rgb, hints);
    if (r.ok) mask = r.mask;
    else spdlog::warn("segmentation '{}' gave no mask", seg->name());
  }
  const Eigen::Vector3d vvp = vertical_vanishing_point(cam, T);
  const EdgeSelection sel = select_ground_edges(lines, mask, o.edges, &vvp);
  std::optional<CeilingEvidence> ceiling;
  if (!a.ceiling_mask.empty() || a.ceiling_classical) {
    ceiling.emplace();
    ceiling->height = a.ceiling_height;
    ceiling->image = rgb;
    if (!a.ceiling_mask.empty()) {
      ceiling->mask = load_mask(a.ceiling_mask);
    } else {
      SegmentOptions so = o.segment;
      so.backend = SegmentBackend::kClassical;
      auto seg = make_ground_segmenter(so);
      SegmentationHints hints;
      hints.camera = cam;
      hints.T_world_cam = T;
      auto r = segment_ceiling(*seg, rgb, hints);
      if (r.ok) ceiling->mask = r.mask;
    }
    ceiling->edges = select_ceiling_edges(lines, ceiling->mask, o.edges, &vvp, o.ceiling_edges).edges;
  }
  const PopupModel m = pop_up(cam, T, sel.edges, mask, o.popup, lines, &vp, ceiling ? &*ceiling : nullptr);
  for (const std::string& w : m.warnings) spdlog::warn("pop-up: {}", w);
  write_popup_outputs(a.out, m, cam, rgb, a.cloud_step);
  int walls = 0;
  for (const auto& p : m.planes) walls += p.label == PlaneLabel::kWall;
  std::cout << "pop-up: " << lines.size() << " lines, " << sel.edges.size() << " ground edges, " << walls
            << " walls, ground " << (m.has_ground() ? "yes" : "no") << ", labelled "
            << 100.0 * cv::countNonZero(m.labels) / m.labels.total() << " % -> " << a.out << "\n";
}

}  // namespace

void add_popup_command(CLI::App& app) {
  auto a = std::make_shared<PopupArgs>();
  auto* cmd = app.add_subcommand(
      "popup",
      "single-image pop-up 3D plane model (Pop-up SLAM Sec. III): writes depth.png (16-bit, m*5000, 0 = no plane), "
      "labels.png (0 none, 1 ground, 2 wall, 3 ceiling), overlay.png, cloud.ply (world frame) and planes.json. "
      "World: z up, floor at z = 0. Roll/pitch convention: R_world_cam = R_level Rx(-pitch) Rz(roll), R_level "
      "looking along world +y; pitch > 0 looks down, roll > 0 turns the camera clockwise about its optical axis "
      "(seen from behind)");
  cmd->add_option("--image", a->image, "input image")->required()->check(CLI::ExistingFile);
  cmd->add_option("--camera", a->camera, "camera preset (tum-fr1|tum-fr2|tum-fr3|icl) or calibration YAML")->required();
  cmd->add_option("--mask", a->mask, "ground mask PNG (255 = ground); default: the configured segmentation");
  auto* cm = cmd->add_option("--ceiling-mask", a->ceiling_mask,
                             "ceiling mask PNG (255 = ceiling): walls are also popped from ceiling-wall edges");
  auto* cc = cmd->add_flag("--ceiling-classical", a->ceiling_classical,
                           "the same with the classical segmentation of the upside-down image (weaker: on ICL it "
                           "leaks into shaded walls)");
  cm->excludes(cc);
  cmd->add_option("--ceiling-height", a->ceiling_height,
                  "ceiling height above the floor [m]; 0 = from walls showing both contacts, else popup.ceiling_height "
                  "when popup.use_ceiling")
      ->check(at_least(0))
      ->capture_default_str();
  auto* pose = cmd->add_option("--pose", a->pose,
                               "camera-to-world pose \"tx ty tz qx qy qz qw\" (TUM order) in a z-up world, floor z = 0");
  auto* vp = cmd->add_flag("--pose-from-vp", a->pose_from_vp,
                           "roll and pitch from Manhattan vanishing points, height from --height");
  cmd->add_option("--height", a->height, "camera height above the floor [m]")->check(above(0))->capture_default_str();
  auto* roll = cmd->add_option("--roll", a->roll_deg, "roll [deg] (see convention above)")
                   ->check(between(-180, 180))
                   ->capture_default_str();
  auto* pitch = cmd->add_option("--pitch", a->pitch_deg, "pitch [deg], > 0 looks down")
                    ->check(between(-90, 90))
                    ->capture_default_str();
  pose->excludes(vp)->excludes(roll)->excludes(pitch);
  vp->excludes(roll)->excludes(pitch);
  cmd->add_option("--out", a->out, "output folder")->required();
  cmd->add_option("--config", a->config, "YAML with optional blocks popup, lines, edges, ceiling_edges, vp, segment");
  cmd->add_option("--cloud-step", a->cloud_step, "write every n-th pixel to cloud.ply")
      ->check(at_least(1))
      ->capture_default_str();
  cmd->callback([a, cmd] { run_popup(*a, cmd); });

  auto e = std::make_shared<PopupEvalOptions>();
  auto ds = std::make_shared<std::string>();
  auto cam = std::make_shared<std::string>();
  auto masks = std::make_shared<std::string>();
  auto cfg = std::make_shared<std::string>();
  auto synth = std::make_shared<int>(0);
  auto ground = std::make_shared<std::string>(enum_name(e->ground));
  auto ceiling = std::make_shared<std::string>(enum_name(e->ceiling));
  auto ceiling_height = std::make_shared<std::string>(enum_name(e->ceiling_height));
  auto* ev = app.add_subcommand(
      "popup-eval",
      "measure the single-image pop-up on a dataset with GT depth and poses: GT roll/pitch/height in a "
      "floor-aligned world (RANSAC floor on GT depth); prints mean abs depth error and % within 0.1 m over "
      "ground+wall pixels, coverage, plane normal error vs GT RANSAC planes, VP rotation error");
  ev->add_option("--dataset", *ds, "sequence folder (TUM, ICL-NUIM, or folder with depth and poses)");
  ev->add_option("--camera", *cam, "camera preset or calibration YAML");
  ev->add_option("--masks", *masks, "folder of ground masks (sets --seg masks)");
  ev->add_option("--seg", *ground, "ground source: gt (GT floor masks) | classical | masks | onnx | learned")
      ->check(CLI::IsMember({"gt", "classical", "masks", "onnx", "learned"}))
      ->capture_default_str();
  ev->add_option("--ceiling", *ceiling,
                 "ceiling evidence (walls also popped from ceiling-wall edges): none | gt (GT ceiling masks) | classical "
                 "| segmenter (the --seg backend's own ceiling: learned, onnx with ceiling classes)")
      ->check(CLI::IsMember({"none", "gt", "classical", "segmenter"}))
      ->capture_default_str();
  ev->add_option("--ceiling-height", *ceiling_height,
                 "ceiling height: image (from walls showing both contacts) | gt (the dataset's)")
      ->check(CLI::IsMember({"image", "gt"}))
      ->capture_default_str();
  ev->add_flag("!--gt-feet-band", e->trim_gt_feet,
              "keep the band of wall (its first 3 cm) at each foot in the GT floor masks (off by default: "
              "trim_floor_mask_at_feet)");
  ev->add_option("--max-frames", e->max_frames, "evaluate only the first n frames (0 = all)")
      ->check(at_least(0))
      ->capture_default_str();
  ev->add_option("--overlays", e->overlay_dir, "write overlay_<stem>.png (and mask_<stem>.png) of every n-th frame here");
  ev->add_option("--overlay-every", e->overlay_every, "n of --overlays")->check(at_least(1))->capture_default_str();
  ev->add_option("--synthetic-vp", *synth, "instead: VP rotation error on n synthetic Manhattan frames")
      ->check(at_least(0));
  ev->add_option("--config", *cfg, "YAML with optional blocks popup, lines, edges, ceiling_edges, vp, segment");
  ev->callback([=] {
    PopupCommandOptions o;
    load_options(*cfg, o);
    e->vp = o.vp;
    if (*synth > 0) {
      std::cout << evaluate_vp_synthetic(*synth, e->vp).to_text();
      return;
    }
    if (ds->empty() || cam->empty()) throw Error("popup-eval needs --dataset and --camera (or --synthetic-vp N)");
    e->popup = o.popup;
    e->lines = o.lines;
    e->edges = o.edges;
    e->segment = o.segment;
    e->ceiling_edges = o.ceiling_edges;
    e->ground = parse_enum<PopupEvalGround>(*ground, "--seg");
    e->ceiling = parse_enum<PopupEvalCeiling>(*ceiling, "--ceiling");
    e->ceiling_height = parse_enum<PopupEvalCeilingHeight>(*ceiling_height, "--ceiling-height");
    if (!masks->empty()) {
      e->ground = PopupEvalGround::kMasks;
      e->segment.masks.dir = *masks;
    }
    std::cout << evaluate_popup_sequence(*ds, *cam, *e).to_text();
  });

  auto t = std::make_shared<TopsEvalOptions>();
  auto tcfg = std::make_shared<std::string>();
  auto tground = std::make_shared<std::string>(enum_name(t->ground));
  auto* et = app.add_subcommand(
      "eval-tops",
      "object tops of the single-image pop-up on random rendered rooms with furniture, doors, baseboards and posters "
      "(exact ground truth, true pose): precision / recall of the walls cut at an object's top, their height error, "
      "room walls cut below their height");
  et->add_option("--count", t->count, "images")->check(between(1, 100000))->capture_default_str();
  et->add_option("--seed", t->seed, "seed of the scenes and views (4242: apart from the segmenter's 7 and 1001)")
      ->check(at_least(0))
      ->capture_default_str();
  et->add_option("--seg", *tground, "ground source: gt (the rendered floor) | classical | onnx | learned")
      ->check(CLI::IsMember({"gt", "classical", "onnx", "learned"}))
      ->capture_default_str();
  et->add_option("--match-tol", t->match_tol, "a top within this of the true height is right [m]")
      ->check(above(0))
      ->capture_default_str();
  et->add_option("--overlays", t->overlay_dir, "write overlay_<id>.png of images with a wrong or missed top here");
  et->add_option("--config", *tcfg, "YAML with optional blocks popup, lines, edges, vp, segment");
  auto tprogress = std::make_shared<bool>(true);
  et->add_flag("!--no-progress", *tprogress, "no progress bar");
  et->callback([=] {
    PopupCommandOptions o;
    load_options(*tcfg, o);
    check_options_from(*tcfg, [&] { o.popup.check(); });
    t->popup = o.popup;
    t->lines = o.lines;
    t->edges = o.edges;
    t->vp = o.vp;
    t->segment = o.segment;
    t->ground = parse_enum<PopupEvalGround>(*tground, "--seg");
    Progress bar("eval-tops", static_cast<std::size_t>(t->count), *tprogress, "images/s");
    const TopsEvalReport r = evaluate_tops(*t, [&](int, int) { bar.step(); });
    bar.finish();
    std::cout << format_tops_report(r);
  });
}

}  // namespace popslam::cli
