# Ground segmentation, line detection and ground-wall edge selection
# (Pop-up SLAM Sec. III-A/B): the documented defaults. Each top-level map
# is one options struct: segment = SegmentOptions, lines =
# LineDetectorOptions, edges = EdgeSelectionOptions.
segment:
  # ground segmentation backend: classical | masks | onnx | learned
  backend: classical
  # backend 'masks': precomputed masks
  masks:
    # folder of 8-bit masks (255 = ground); matched by stem, trailing frame number, or timestamp
    dir: ""
    # only files whose name starts with this are masks (e.g. label_; empty = all)
    prefix: ""
    # timestamp matching: max |t_frame - t_mask| [s]
    max_dt: 0.02
  # backend 'classical': training-free floor boundary
  classical:
    # width of the downscaled image the boundary DP runs on [px]
    work_width: 160
    # floor seed: this bottom fraction of the rows ...
    seed_bottom_fraction: 0.12
    # ... and this central fraction of the columns
    seed_center_fraction: 0.5
    # non-floor seed without a horizon: this top fraction of the rows
    other_top_fraction: 0.35
    # floor seed mode: passes of the 3x3x3 bin blur before taking the peak (noisy floors)
    seed_mode_blur: 1
    # floor seed: bins within this many L bins (and one a, b bin) of the mode (shading)
    seed_lightness_bins: 1
    # floor seed: also bins connected to the mode through blurred band density >= this x the mode's (0 = off)
    seed_flood_fraction: 0
    # floor seed: a second colour peak joins when its density is >= this x the mode's (0 = off)
    seed_second_mode_fraction: 0
    # bins per Lab channel of the colour histograms
    hist_bins: 16
    # a and b histogram bins span 128 +- this (8-bit Lab; 128 = full range)
    chroma_range: 128
    # weight of the uniform component of the floor colour density
    floor_uniform: 0.02
    # weight of the uniform component of the non-floor colour density
    other_uniform: 0.5
    # per-pixel log-likelihood ratio clipped to +-this
    llr_clip: 3
    # weight of the boundary edge strength (per column, in LLR units)
    w_edge: 6
    # cost of each edge response inside the floor run (floors are low-texture)
    w_inside_edge: 6
    # boundary smoothness: cost per row of change between columns (work resolution)
    w_smooth: 0.6
    # truncation of the smoothness cost (allows jumps at occluders)
    jump_cost: 12
    # colour model re-estimations from the DP labelling (>= 1)
    iterations: 2
    # bound the floor by the horizon when camera and T_world_cam are given
    use_horizon: true
    # floor starts this far below the horizon [px, full resolution]
    horizon_margin_px: 2
    # full-resolution edge snapping band, +- rows [px] (0 = none)
    refine_band_px: 4
    # full-resolution snapping: cost per row of change between columns
    refine_smooth: 0.5
    # floor blobs above the curve (behind occluders): min area, fraction of the image (0 = off)
    extra_min_area: 0.01
    # ... whose 5x5-smoothed colour LLR exceeds this ...
    extra_min_llr: 1
    # ... and whose 5x5-smoothed normalised gradient stays below this
    extra_max_texture: 0.5
  # backend 'onnx': segmentation network via OpenCV dnn
  onnx:
    # path of the .onnx file
    model: ""
    # network input width [px]
    input_width: 320
    # network input height [px]
    input_height: 240
    # per-channel mean subtracted from 0..255 values (network channel order)
    mean: [0, 0, 0]
    # per-channel divisor applied after the mean (255 = inputs in [0, 1])
    scale: [255, 255, 255]
    # feed RGB (true) or BGR (false)
    swap_rb: true
    # output channel indices that count as ground
    floor_classes: [1]
    # output channel indices that count as wall (empty = floor only, no labels)
    wall_classes: []
    # output channel indices that count as ceiling (empty = floor only, no labels)
    ceiling_classes: []
    # apply softmax (C > 1) or sigmoid (C = 1) to the raw output
    softmax: true
    # ground where the ground probability exceeds this
    threshold: 0.5
  # backend 'learned': the project's floor / wall / ceiling network
  learned:
    # path of the .onnx file (empty = the shipped models/segnet_fwc.onnx: $POPSLAM_MODEL_DIR, <exe>/../share/popslam/models, the source tree's models/)
    model: ""
    # network input width [px]
    input_width: 160
    # network input height [px]
    input_height: 120
    # per-channel mean subtracted from 0..255 RGB values
    mean: [127.5, 127.5, 127.5]
    # per-channel divisor applied after the mean
    scale: [127.5, 127.5, 127.5]
    # class probabilities to image resolution: bilinear | guided (edge-aware, grey image as guide)
    upsampling: guided
    # guided upsampling: window radius [px, image resolution]
    guided_radius: 8
    # guided upsampling: regularisation (grey in [0, 1], squared); larger = smoother, fewer edges followed
    guided_eps: 0.001
    # floor mask where the floor probability exceeds this
    threshold: 0.5
    # with a pose hint, no floor more than this above the horizon [deg] (negative = off)
    horizon_margin_deg: 2
lines:
  # line detector: fld (Fast Line Detector, fast_line_detector.h) | fld_ximgproc (OpenCV's, same segments, slower) | lsd (OpenCV LSD)
  method: fld
  # LSD refinement: none | std | adv (LSD_REFINE_*; the original release used adv)
  lsd_refine: std
  # drop segments with both endpoints within this distance of the same image border [px]
  border_margin: 10
  # drop segments shorter than this [px] (0 = keep all)
  min_length: 0
  # histogram-equalise grey images whose mean intensity is below this [0..255] (0 = never)
  equalize_below: 90
  # FLD: minimum segment length [px]
  fld_length_threshold: 10
  # FLD: max point-to-line distance when fitting [px]
  fld_distance_threshold: 1.414
  # FLD: first Canny hysteresis threshold
  fld_canny_th1: 50
  # FLD: second Canny hysteresis threshold
  fld_canny_th2: 50
  # FLD: Canny Sobel aperture (3, 5 or 7; fld_ximgproc also 0 = the image is an edge map)
  fld_canny_aperture: 3
  # fld_ximgproc only: merge collinear segments
  fld_do_merge: false
edges:
  # drop segments within this angle of vertical [deg]
  vertical_deg: 15
  # drop candidate segments shorter than this [px]
  min_length: 15
  # delta_close of Eq. 2: max distance of every edge sample to the ground boundary xi [px]
  close_px: 50
  # delta_ovlp of Eq. 3: max pairwise horizontal overlap of selected edges [px]
  overlap_px: 20
  # join broken collinear pieces before the greedy selection
  pre_merge: true
  # pre-join: max gap between end and start, and max lateral offset [px]
  pre_merge_dist: 10
  # pre-join: max angle difference [deg]
  pre_merge_angle_deg: 10
  # side of the square morphological closing applied to the mask before extracting xi [px] (<= 1 = none)
  closing_kernel: 11
  # points of the ground contour this close to the image border are not part of xi [px]
  curve_border_px: 2
  # cut horizontally overlapping selected edges at the middle of their overlap
  trim_overlaps: true
  # post-processing: drop selected edges shorter than this [px]
  post_short: 20
  # post-processing: snap end(i) and start(i+1) to their midpoint when closer than this [px]
  bind_px: 15
  # post-processing: merge neighbours whose endpoints are this close to the other's line [px]
  merge_dist: 10
  # post-processing: merge neighbours with angle difference below this [deg]
  merge_angle_deg: 10
  # post-processing: extend the outer ends to the image border if the extended edge stays this close to xi [px] (0 = never)
  extend_px: 50
