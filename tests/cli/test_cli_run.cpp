// `popslam run` on sequences as users have them (issue 31): a real TUM
// sequence whose ground truth starts after the first image (fr3/cabinet
// keyframes in TUM format, the first GT poses removed), and a synthetic room
// (`popslam synth`) as a video, a EuRoC MAV folder and an image folder timed
// by --fps; bad inputs exit 2 naming the file.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "cli_run.h"
#include "popslam/io/sequence.h"
#include "popslam/io/trajectory.h"

namespace popslam {
namespace {

namespace fs = std::filesystem;
using testing::CliRun;
using testing::quote;
using testing::run_cli;
const std::string kCabinet = std::string(POPSLAM_SHARED_DIR) + "/data/tum_fr3_cabinet_keyframes";

// The cabinet keyframes as a TUM folder: rgb.txt naming the images in place,
// no depth.txt, groundtruth.txt without its first `drop` poses.
fs::path cabinet_tum(int drop) {
  const fs::path d = testing::cli_temp_dir() / "cabinet_tum";
  fs::create_directories(d);
  const Sequence seq = read_sequence(kCabinet);
  std::ofstream rgb(d / "rgb.txt"), gt(d / "groundtruth.txt");
  rgb << "# color images\n# timestamp filename\n";
  gt << "# timestamp tx ty tz qx qy qz qw\n";
  for (std::size_t i = 0; i < seq.frames.size(); ++i) {
    char t[32];
    std::snprintf(t, sizeof t, "%.4f", seq.frames[i].timestamp);
    rgb << t << " " << fs::absolute(seq.frames[i].rgb_path).string() << "\n";
    if (static_cast<int>(i) < drop) continue;
    const SE3& T = *seq.frames[i].T_world_cam_gt;
    const Eigen::Quaterniond q(T.rotation());
    gt << t << " " << T.translation().x() << " " << T.translation().y() << " " << T.translation().z() << " " << q.x()
       << " " << q.y() << " " << q.z() << " " << q.w() << "\n";
  }
  return d;
}

// The synthetic room, `frames` frames at 30 Hz (rgb/, masks/, calib.yaml, ...).
fs::path synth_room(int frames) {
  const fs::path d = testing::cli_temp_dir() / "room";
  const CliRun r = run_cli("synth --preset room --frames " + std::to_string(frames) + " --out " + quote(d.string()));
  EXPECT_EQ(r.code, 0) << r.err;
  return d;
}

// The room's images in time order (their names are their times).
std::vector<fs::path> room_images(const fs::path& room) {
  std::vector<fs::path> out;
  for (const SequenceFrame& f : read_sequence(room.string()).frames) out.push_back(f.rgb_path);
  return out;
}

void write_video(const fs::path& file, const char* fourcc, const std::vector<fs::path>& images) {
  const cv::Mat first = cv::imread(images.front().string());
  cv::VideoWriter w(file.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc(fourcc[0], fourcc[1], fourcc[2], fourcc[3]),
                    30, first.size());
  ASSERT_TRUE(w.isOpened()) << file << " " << fourcc;
  for (const fs::path& p : images) w.write(cv::imread(p.string()));
}

std::string run_args(const fs::path& dataset, const fs::path& camera, const fs::path& out, int every) {
  return "run --dataset " + quote(dataset.string()) + " --camera " + quote(camera.string()) + " --keyframe-every " +
         std::to_string(every) + " --out " + quote(out.string());
}

bool same_poses(const Trajectory& a, const Trajectory& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if ((a[i].T_world_cam.translation() - b[i].T_world_cam.translation()).norm() > 1e-12) return false;
  return true;
}

// TUM sequences start before their ground truth (fr3/structure_notexture_far:
// 0.15 s). With the first 3 poses gone, --init-from-gt starts at frame 3,
// says it skipped 3 frames, and the trajectory, its GT file and the first
// pose agree with that start; --first-frame 1 skips 2; no GT from the first
// frame on is an error.
TEST(CliRun, GroundTruthThatStartsLateStartsAtItsFirstPose) {
  const fs::path data = cabinet_tum(3);
  const Sequence cab = read_sequence(kCabinet);
  const fs::path out = testing::cli_temp_dir() / "out";
  const std::string args = "run --dataset " + quote(data.string()) + " --camera tum-fr3 --init-from-gt --keyframe-every 10 --no-progress";
  CliRun r = run_cli(args + " --out " + quote(out.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("skipped 3 frames without a ground-truth pose; starting at frame 3"), std::string::npos) << r.err;
  const Trajectory est = read_trajectory((out / "trajectory.txt").string());
  const Trajectory gt = read_trajectory((out / "groundtruth_keyframes.txt").string());
  ASSERT_EQ(est.size(), 6u);  // frames 3, 13, ..., 53 of 58
  ASSERT_EQ(gt.size(), est.size());
  for (std::size_t k = 0; k < est.size(); ++k) {
    EXPECT_NEAR(est[k].t, cab.frames[3 + 10 * k].timestamp, 1e-4) << k;
    EXPECT_EQ(est[k].t, gt[k].t) << k;
  }
  EXPECT_LT((est[0].T_world_cam.translation() - cab.frames[3].T_world_cam_gt->translation()).norm(), 1e-3);
  EXPECT_NE(r.err.find("58 frames (55 from frame 3), 6 keyframes"), std::string::npos) << r.err;

  r = run_cli(args + " --first-frame 1 --out " + quote((out.string() + "1")));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("skipped 2 frames"), std::string::npos) << r.err;
  r = run_cli(args + " --first-frame 3 --out " + quote((out.string() + "3")));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("skipped"), std::string::npos) << r.err;  // nothing skipped, nothing said

  cabinet_tum(58);  // no pose at all
  r = run_cli(args + " --out " + quote((out.string() + "none")));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("error: " + data.string() + ": start.from = gt: no frame from frame 0 on has a ground-truth pose"),
            std::string::npos)
      << r.err;
}

// A video of the synthetic room: lossless (FFV1) it gives the same run as the
// room's own PNG folder; MJPG runs too, with the progress line's frames per
// second and the closing summary on stderr; a frame that does not decode is
// a warning and is skipped.
TEST(CliRun, VideoOfTheSyntheticRoom) {
  const fs::path room = synth_room(30);
  const fs::path d = testing::cli_temp_dir();
  const std::vector<fs::path> images = room_images(room);
  write_video(d / "room.avi", "FFV1", images);
  CliRun r = run_cli(run_args(d / "room.avi", room / "calib.yaml", d / "video", 5) + " --no-progress");
  ASSERT_EQ(r.code, 0) << r.err;
  r = run_cli(run_args(room, room / "calib.yaml", d / "png", 5) + " --no-progress");
  ASSERT_EQ(r.code, 0) << r.err;
  const Trajectory video = read_trajectory((d / "video" / "trajectory.txt").string());
  const Trajectory png = read_trajectory((d / "png" / "trajectory.txt").string());
  ASSERT_EQ(video.size(), 6u);
  EXPECT_TRUE(same_poses(video, png));
  for (std::size_t k = 0; k < video.size(); ++k) EXPECT_NEAR(video[k].t, png[k].t, 1e-6) << k;  // container times
  EXPECT_TRUE(fs::exists(d / "video" / "depth" / "000025.png"));  // stems: frame numbers

  write_video(d / "room_mjpg.avi", "MJPG", images);
  r = run_cli(run_args(d / "room_mjpg.avi", room / "calib.yaml", d / "mjpg", 5));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("slam: 30/30 ("), std::string::npos) << r.err;  // stderr is a file: one line per 10 %
  EXPECT_NE(r.err.find("frames/s)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("30 frames (30 from frame 0), 6 keyframes, "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" loop closures, "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" lost-tracking episodes ("), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" ms per frame ("), std::string::npos) << r.err;
  EXPECT_EQ(read_trajectory((d / "mjpg" / "trajectory.txt").string()).size(), 6u);
  const CliRun ate = run_cli("eval ate --gt " + quote((room / "groundtruth.txt").string()) + " --est " +
                             quote((d / "mjpg" / "trajectory.txt").string()) + " --align sim3 --json");
  ASSERT_EQ(ate.code, 0) << ate.err;
  EXPECT_NE(ate.out.find("\"pairs\":6"), std::string::npos) << ate.out;

  // Frame 10's JPEG data zeroed (keyframe every 5): skipped with a warning.
  std::ifstream in(d / "room_mjpg.avi", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  std::vector<std::size_t> chunks;
  for (std::size_t i = bytes.find("00dc", bytes.find("movi")); i != std::string::npos; i = bytes.find("00dc", i + 4))
    chunks.push_back(i);
  ASSERT_GE(chunks.size(), 30u);
  std::fill(bytes.begin() + static_cast<long>(chunks[10] + 10), bytes.begin() + static_cast<long>(chunks[11] - 16), '\0');
  std::ofstream(d / "bad.avi", std::ios::binary) << bytes;
  r = run_cli(run_args(d / "bad.avi", room / "calib.yaml", d / "bad", 5) + " --no-progress");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("bad.avi: 1 frames did not decode and are skipped"), std::string::npos) << r.err;
  const Trajectory bad = read_trajectory((d / "bad" / "trajectory.txt").string());
  ASSERT_EQ(bad.size(), 6u);  // 29 frames: 0, 5, ..., 25 of them
  EXPECT_NEAR(bad[2].t, 11 / 30.0, 1e-6);  // the 10th frame that decodes is the 11th written
}

// Direct odometry (issue 31 part 3): every frame tracked, keyframes by motion;
// trajectory.txt has every frame, keyframes.txt the keyframes, semidense/
// each keyframe's semi-dense depth; `--keyframe-every` forces keyframes.
TEST(CliRun, DirectOdometryWritesEveryFrame) {
  const fs::path room = synth_room(30);
  const fs::path d = testing::cli_temp_dir();
  std::ofstream(d / "direct.yaml") << "odometry:\n  source: direct\n";
  const std::string base = "run --dataset " + quote(room.string()) + " --camera " + quote((room / "calib.yaml").string()) +
                           " --masks " + quote((room / "masks").string()) + " --init-from-gt --no-progress --config " +
                           quote((d / "direct.yaml").string());
  CliRun r = run_cli(base + " --out " + quote((d / "direct").string()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("frames between them tracked by the direct odometry"), std::string::npos) << r.err;
  const Trajectory frames = read_trajectory((d / "direct" / "trajectory.txt").string());
  const Trajectory kfs = read_trajectory((d / "direct" / "keyframes.txt").string());
  EXPECT_EQ(frames.size(), 30u);
  // 1 m in 1 s at 2-3 m of depth: a keyframe every 0.3-0.45 m, not every frame.
  EXPECT_GE(kfs.size(), 2u);
  EXPECT_LE(kfs.size(), 10u);
  std::size_t pngs = 0;
  for (const auto& e : fs::directory_iterator(d / "direct" / "semidense")) pngs += e.path().extension() == ".png";
  EXPECT_EQ(pngs, kfs.size());
  EXPECT_EQ(read_trajectory((d / "direct" / "groundtruth_frames.txt").string()).size(), 30u);
  // Forced: a keyframe at least every 5 frames.
  r = run_cli(base + " --keyframe-every 5 --out " + quote((d / "forced").string()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GE(read_trajectory((d / "forced" / "keyframes.txt").string()).size(), 6u);
  EXPECT_EQ(read_trajectory((d / "forced" / "trajectory.txt").string()).size(), 30u);
}

// The room as a EuRoC MAV folder (mav0/cam0/data.csv, nanosecond names) and
// as a plain image folder run at --fps 30: the same poses as each other, each
// with its own times.
TEST(CliRun, EurocAndImageFolderOfTheSyntheticRoom) {
  const fs::path room = synth_room(20);
  const fs::path d = testing::cli_temp_dir();
  const std::vector<fs::path> images = room_images(room);
  const long long t0 = 1403636579763555584LL, dt = 33333333LL;
  fs::create_directories(d / "MH_01" / "mav0" / "cam0" / "data");
  fs::create_directories(d / "folder" / "images");
  std::ofstream csv(d / "MH_01" / "mav0" / "cam0" / "data.csv");
  csv << "#timestamp [ns],filename\n";
  for (std::size_t i = 0; i < images.size(); ++i) {
    const std::string ns = std::to_string(t0 + static_cast<long long>(i) * dt);
    csv << ns << "," << ns << ".png\n";
    fs::copy_file(images[i], d / "MH_01" / "mav0" / "cam0" / "data" / (ns + ".png"));
    char name[32];
    std::snprintf(name, sizeof name, "frame_%03zu.png", i);
    fs::copy_file(images[i], d / "folder" / "images" / name);
  }
  csv.close();
  CliRun r = run_cli(run_args(d / "MH_01", room / "calib.yaml", d / "euroc", 5) + " --no-progress");
  ASSERT_EQ(r.code, 0) << r.err;
  r = run_cli(run_args(d / "folder", room / "calib.yaml", d / "fps", 5) + " --format folder --fps 30 --no-progress");
  ASSERT_EQ(r.code, 0) << r.err;
  const Trajectory euroc = read_trajectory((d / "euroc" / "trajectory.txt").string());
  const Trajectory fps = read_trajectory((d / "fps" / "trajectory.txt").string());
  ASSERT_EQ(euroc.size(), 4u);
  EXPECT_TRUE(same_poses(euroc, fps));
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_NEAR(euroc[k].t, 1403636579.763555584 + 5 * k * 0.033333333, 1e-6) << k;
    EXPECT_NEAR(fps[k].t, 5 * k / 30.0, 1e-9) << k;
  }
  // mav0 itself is accepted too.
  r = run_cli(run_args(d / "MH_01" / "mav0", room / "calib.yaml", d / "mav0", 10) + " --no-progress");
  EXPECT_EQ(r.code, 0) << r.err;
}

TEST(CliRun, BadInputsExitTwoNamingTheFile) {
  const fs::path d = testing::cli_temp_dir();
  std::ofstream(d / "cam.yaml") << "fx: 525\nfy: 525\ncx: 319.5\ncy: 239.5\nwidth: 640\nheight: 480\n";
  std::ofstream(d / "clip.mp4") << "not a video\n";
  CliRun r = run_cli(run_args(d / "clip.mp4", d / "cam.yaml", d / "o1", 1));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("error: " + (d / "clip.mp4").string() + ": cannot open as a video"), std::string::npos) << r.err;

  // Mixed image sizes: refused before the run, naming the odd image.
  fs::create_directories(d / "mixed");
  const cv::Mat img(480, 640, CV_8UC3, cv::Scalar(90, 120, 150));
  cv::imwrite((d / "mixed" / "0.png").string(), img);
  cv::imwrite((d / "mixed" / "1.png").string(), img);
  cv::Mat small;
  cv::resize(img, small, cv::Size(320, 240));
  cv::imwrite((d / "mixed" / "2.png").string(), small);
  r = run_cli(run_args(d / "mixed", d / "cam.yaml", d / "o2", 1));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("error: " + (d / "mixed" / "2.png").string() + ": image is 320x240"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("mixed image sizes"), std::string::npos) << r.err;

  // Times that go backwards: the file and line.
  fs::create_directories(d / "euroc" / "mav0" / "cam0" / "data");
  std::ofstream(d / "euroc" / "mav0" / "cam0" / "data.csv") << "#timestamp [ns],filename\n2000000000,0.png\n1000000000,1.png\n";
  r = run_cli(run_args(d / "euroc", d / "cam.yaml", d / "o3", 1));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("mav0/cam0/data.csv:3: timestamps must increase"), std::string::npos) << r.err;
}

// An image cut short in the middle of a sequence (OpenCV would decode half a
// JPEG as whole): a warning naming it, the frame skipped, the run goes on.
// The first frame cut short is skipped the same way.
TEST(CliRun, TruncatedImageIsSkippedWithAWarning) {
  const fs::path room = synth_room(20);
  const fs::path d = testing::cli_temp_dir();
  const std::vector<fs::path> images = room_images(room);
  fs::create_directories(d / "jpg" / "images");
  std::vector<fs::path> jpgs;
  for (std::size_t i = 0; i < images.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%03zu.jpg", i);
    jpgs.push_back(d / "jpg" / "images" / name);
    ASSERT_TRUE(cv::imwrite(jpgs.back().string(), cv::imread(images[i].string()), {cv::IMWRITE_JPEG_QUALITY, 95}));
  }
  const auto truncate_half = [](const fs::path& p) { fs::resize_file(p, fs::file_size(p) / 2); };
  truncate_half(jpgs[10]);  // a keyframe at every 5th frame: 0, 5, 10, 15
  CliRun r = run_cli(run_args(d / "jpg", room / "calib.yaml", d / "out", 5) + " --format folder --fps 30 --no-progress");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find(jpgs[10].string() + ": frame frame_010 (t = 0.333 s) skipped: does not decode or is cut short"),
            std::string::npos)
      << r.err;
  Trajectory est = read_trajectory((d / "out" / "trajectory.txt").string());
  ASSERT_EQ(est.size(), 3u);
  for (std::size_t k = 0; k < est.size(); ++k) EXPECT_NEAR(est[k].t, (k < 2 ? 5 * k : 15) / 30.0, 1e-9) << k;

  truncate_half(images[0]);  // the room's own PNGs, the first frame
  r = run_cli(run_args(room, room / "calib.yaml", d / "first", 5) + " --no-progress");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find(images[0].string() + ": frame "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("skipped: does not decode or is cut short"), std::string::npos) << r.err;
  est = read_trajectory((d / "first" / "trajectory.txt").string());
  EXPECT_EQ(est.size(), 3u);  // frames 5, 10, 15

  // Empty or garbage bytes (the decoder refuses them outright) are skipped the same way, with why.
  fs::resize_file(images[0], 0);
  {
    std::ofstream garbage(images[5], std::ios::binary | std::ios::trunc);
    for (int i = 0; i < 4000; ++i) garbage.put(static_cast<char>((i * 7919) % 251));
  }
  r = run_cli(run_args(room, room / "calib.yaml", d / "garbage", 5) + " --no-progress");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find(images[0].string() + ": frame "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(images[5].string() + ": frame "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("skipped: empty file"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("skipped: not a readable image"), std::string::npos) << r.err;
  EXPECT_EQ(read_trajectory((d / "garbage" / "trajectory.txt").string()).size(), 2u);  // frames 10, 15
  std::ifstream stats(d / "garbage" / "stats.json");
  EXPECT_EQ(nlohmann::json::parse(stats)["frames_undecodable"], 2);
}

// --odometry whose stamps meet no frame (another recording, other units) is
// refused naming the file rather than silently unused.
TEST(CliRun, OdometryThatMissesEveryFrameIsRefused) {
  const fs::path room = synth_room(20);
  const fs::path d = testing::cli_temp_dir();
  Trajectory odom = read_trajectory((room / "groundtruth.txt").string());
  ASSERT_FALSE(odom.empty());
  for (StampedPose& p : odom) p.t += 1000;
  write_trajectory((d / "late.txt").string(), odom);
  const std::string base = run_args(room, room / "calib.yaml", d / "out", 5) + " --init-from-gt --no-progress --odometry ";
  CliRun r = run_cli(base + quote((d / "late.txt").string()));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("error: " + (d / "late.txt").string() + ": no pose within 0.02 s of any frame of the sequence ("),
            std::string::npos)
      << r.err;
  r = run_cli(base + quote((room / "groundtruth.txt").string()));
  EXPECT_EQ(r.code, 0) << r.err;
}

// --out empty or naming a file is refused before any work; an earlier run's
// outputs in OUT are removed first, so a run that fails leaves none of them.
TEST(CliRun, OutputFolderIsCheckedAndClearedFirst) {
  const fs::path room = synth_room(10);
  const fs::path d = testing::cli_temp_dir();
  std::ofstream(d / "file.txt") << "not a folder\n";
  CliRun r = run_cli(run_args(room, room / "calib.yaml", d / "file.txt", 5));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("error: " + (d / "file.txt").string() + ": --out names an existing file"), std::string::npos) << r.err;
  EXPECT_EQ(testing::slurp(d / "file.txt"), "not a folder\n");
  r = run_cli(run_args(room, room / "calib.yaml", "", 5));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("error: --out"), std::string::npos) << r.err;
  r = run_cli(run_args(room, room / "calib.yaml", room, 5));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--out is the dataset folder"), std::string::npos) << r.err;

  const fs::path out = d / "out";
  fs::create_directories(out / "depth");
  std::ofstream(out / "trajectory.txt") << "junk\n";
  std::ofstream(out / "groundtruth_keyframes.txt") << "junk\n";
  std::ofstream(out / "depth" / "old.png") << "junk\n";
  std::ofstream(out / "notes.txt") << "mine\n";
  r = run_cli(run_args(room / "absent", room / "calib.yaml", out, 5));
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(fs::exists(out / "trajectory.txt"));
  EXPECT_FALSE(fs::exists(out / "groundtruth_keyframes.txt"));
  EXPECT_FALSE(fs::exists(out / "depth" / "old.png"));
  EXPECT_TRUE(fs::exists(out / "notes.txt"));  // not a run output: kept
  r = run_cli(run_args(room, room / "calib.yaml", out, 5) + " --no-progress");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_trajectory((out / "trajectory.txt").string()).size(), 2u);
  EXPECT_TRUE(fs::exists(out / "stats.json"));
  EXPECT_FALSE(fs::exists(out / ".popslam-partial"));
}

// The outputs are staged and moved into OUT at the end, stats.json last: a
// run that fails while writing them (here OUT/labels is a file, so the
// labels cannot be moved in) leaves no trajectory.txt or stats.json that
// would read as its own, and no staging folder.
TEST(CliRun, FailedWriteLeavesNoOutputThatReadsAsTheRuns) {
  const fs::path room = synth_room(10);
  const fs::path out = testing::cli_temp_dir() / "out";
  fs::create_directories(out);
  std::ofstream(out / "labels") << "in the way\n";
  const CliRun r = run_cli(run_args(room, room / "calib.yaml", out, 5) + " --no-progress");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("labels"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "trajectory.txt"));
  EXPECT_FALSE(fs::exists(out / "stats.json"));
  EXPECT_FALSE(fs::exists(out / ".popslam-partial"));
}

}  // namespace
}  // namespace popslam
