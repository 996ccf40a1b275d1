// popslam eval-segment: thin wrapper over eval/segmentation_eval.h
// (floor IoU, precision, recall of a ground segmenter over a dataset; wall
// and ceiling IoU for multi-class backends where the GT has them).
#include <spdlog/spdlog.h>

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "popslam/core/error.h"
#include "popslam/core/yaml_config.h"
#include "popslam/eval/segmentation_eval.h"
#include "popslam/segment/classical_segmenter.h"
#include "popslam/segment/colour_oracle.h"
#include "popslam/segment/ground_segmenter.h"

namespace popslam::cli {
namespace {
// What eval-segment reads from its --config YAML.
struct SegmentFileOptions {
  SegmentOptions segment;
  template <class V>
  void visit(V& v) {
    v("segment", segment, "ground segmentation");
  }
};
}  // namespace

void add_segment_command(CLI::App& app) {
  struct Args {
    std::string dataset, config, seg = "classical", masks, masks_prefix, onnx, overlays, format = "auto";
    SegmentDatasetOptions data;
    bool no_prior = false, json = false;
    int oracle_bins = 64;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "eval-segment",
      "floor IoU / precision / recall of a ground segmenter, and wall / ceiling IoU of multi-class ones: a folder of "
      "rgb_<id> + label_<id>.png pairs (+ optional classes_<id>.png: 0 other, 1 floor, 2 wall, 3 ceiling, 255 "
      "ignore), or a sequence with GT depth + pose (GT floor, ceiling and walls from depth)");
  cmd->add_option("--dataset", a->dataset, "dataset folder")->required();
  cmd->add_option("--camera", a->data.camera,
                  "camera preset (tum-fr1, tum-fr2, tum-fr3, icl) or calibration YAML (sequences: default by folder)");
  cmd->add_option("--format", a->format, "sequences: auto | tum | icl | folder")
      ->check(CLI::IsMember({"auto", "tum", "icl", "folder"}))
      ->capture_default_str();
  cmd->add_option("--seg", a->seg,
                  "segmenter: classical | onnx | learned | masks, or an oracle fitted to each image's own GT: colour-oracle "
                  "(best per-pixel colour classifier) | classical-oracle (the classical model with GT colour models)")
      ->check(CLI::IsMember({"classical", "onnx", "learned", "masks", "colour-oracle", "classical-oracle"}))
      ->capture_default_str();
  cmd->add_option("--oracle-bins", a->oracle_bins, "colour-oracle: Lab bins per channel")
      ->check(CLI::Range(2, 64))
      ->capture_default_str();
  cmd->add_option("--masks", a->masks, "folder of predicted masks to score (implies --seg masks)");
  cmd->add_option("--masks-prefix", a->masks_prefix, "only files starting with this in --masks are masks (e.g. label_)");
  cmd->add_option("--onnx", a->onnx, "ONNX model for --seg onnx or learned (else segment.onnx.model / segment.learned.model of --config; "
                  "learned: the shipped model when neither is given)");
  cmd->add_option("--config", a->config, "YAML with a 'segment' block (SegmentOptions)");
  cmd->add_flag("--no-prior", a->no_prior, "sequences: do not give the GT roll/pitch/height as hints");
  cmd->add_option("--level-height", a->data.level_height,
                  "labelled folders: hint a level camera this high above the floor [m] (needs --camera; 0 = none)")
      ->check(at_least(0));
  cmd->add_option("--max-frames", a->data.max_frames, "score at most this many frames (0 = all)")->check(at_least(0));
  cmd->add_flag("--json", a->json, "print one JSON object instead of text lines");
  cmd->add_option("--overlays", a->overlays,
                  "write overlay_<frame>.png here: prediction green, missed GT floor red, false floor blue");
  cmd->callback([a] {
    SegmentFileOptions file;
    load_options(a->config, file);
    SegmentOptions& opt = file.segment;
    const bool oracle = a->masks.empty() && (a->seg == "colour-oracle" || a->seg == "classical-oracle");
    opt.backend = !a->masks.empty() ? SegmentBackend::kMasks
                  : oracle          ? SegmentBackend::kClassical  // options are checked as the classical segmenter's
                                    : parse_enum<SegmentBackend>(a->seg, "--seg");
    if (!a->masks.empty()) opt.masks.dir = a->masks;
    if (!a->masks_prefix.empty()) opt.masks.prefix = a->masks_prefix;
    if (!a->onnx.empty()) opt.onnx.model = opt.learned.model = a->onnx;
    if (opt.backend == SegmentBackend::kMasks && opt.masks.dir.empty()) throw Error("--seg masks needs --masks DIR");
    if (opt.backend == SegmentBackend::kOnnx && opt.onnx.model.empty()) throw Error("--seg onnx needs --onnx FILE");
    check_options_from(a->config, [&] { opt.check(); });
    a->data.pose_prior = !a->no_prior;
    // Wall / ceiling GT (a RANSAC per frame) only for the backends that label them.
    a->data.class_gt = opt.backend == SegmentBackend::kLearned ||
                       (opt.backend == SegmentBackend::kOnnx && opt.onnx.has_classes());
    a->data.format = parse_enum<DatasetFormat>(a->format, "--format");
    const auto samples = load_segmentation_dataset(a->dataset, a->data);
    std::filesystem::path p = std::filesystem::path(a->dataset).lexically_normal();
    if (p.filename().empty()) p = p.parent_path();  // "dir/"
    SegmentationFrameCallback on_frame;
    if (!a->overlays.empty()) {
      std::filesystem::create_directories(a->overlays);
      on_frame = [dir = a->overlays](const SegmentationSample& smp, const cv::Mat& pred, const FrameSegmentationScore&) {
        const cv::Mat shown = pred.empty() ? cv::Mat(smp.gt.size(), CV_8U, cv::Scalar(0)) : pred;
        const std::string out = (std::filesystem::path(dir) / ("overlay_" + smp.name + ".png")).string();
        if (!cv::imwrite(out, draw_segmentation_overlay(smp.bgr, shown, smp.gt, smp.valid)))
          throw InputError(out, 0, "cannot write");
      };
    }
    if (oracle) {
      const ClassicalSegmenterOptions classical = opt.classical;
      const int bins = a->oracle_bins;
      const bool colour = a->seg == "colour-oracle";
      const auto oracle_mask = [&](const SegmentationSample& smp) {
        const cv::Mat labels = oracle_labels(smp.gt, smp.valid);
        if (colour) return colour_oracle_mask(smp.bgr, labels, bins);
        return segment_floor_classical(smp.bgr, classical, smp.hints.camera, smp.hints.T_world_cam, labels).mask;
      };
      const SegmentationScore s = evaluate_segmentation(oracle_mask, samples, p.filename().string(), on_frame);
      std::cout << segmentation_report(s, colour ? "colour-oracle-" + std::to_string(bins) : a->seg, a->json);
      return;
    }
    auto seg = make_ground_segmenter(opt);
    const SegmentationScore s = evaluate_segmentation(*seg, samples, p.filename().string(), on_frame);
    std::cout << segmentation_report(s, seg->name(), a->json);
  });
}

}  // namespace popslam::cli
