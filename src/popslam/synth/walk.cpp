#include "popslam/synth/walk.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "popslam/core/error.h"

namespace popslam::synth {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

struct Piece {
  bool arc = false;
  Vector2d a{0, 0};    // line start, or arc centre
  Vector2d dir{1, 0};  // line direction
  double r = 0;        // arc radius
  double phi0 = 0;     // arc start angle (centre -> point)
  double turn = 0;     // +1 left (ccw), -1 right
  double len = 0;
};

double heading_of(const Vector2d& d) { return std::atan2(d.y(), d.x()); }

std::vector<Piece> build(const Path& p) {
  const std::size_t n = p.points.size();
  if (n < 2) throw Error("scene has no camera path (needs 'path' with at least 2 points)");
  std::vector<Vector2d> entry(n), exit(n);
  std::vector<Piece> arcs(n);
  std::vector<bool> has_arc(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    entry[i] = exit[i] = p.points[i];
    const bool interior = p.closed || (i > 0 && i + 1 < n);
    if (!interior) continue;
    const Vector2d prev = p.points[(i + n - 1) % n], cur = p.points[i], next = p.points[(i + 1) % n];
    const Vector2d din = (cur - prev).normalized(), dout = (next - cur).normalized();
    const double cross = din.x() * dout.y() - din.y() * dout.x();
    const double theta = std::atan2(cross, din.dot(dout));  // signed turn angle
    if (std::abs(theta) < 1e-9 || p.corner_radius <= 0) continue;
    // Tangent length; never more than half of either adjacent segment.
    double t = p.corner_radius * std::tan(std::abs(theta) / 2);
    t = std::min({t, 0.5 * (cur - prev).norm(), 0.5 * (next - cur).norm()});
    const double r = t / std::tan(std::abs(theta) / 2);
    entry[i] = cur - din * t;
    exit[i] = cur + dout * t;
    const double s = theta > 0 ? 1 : -1;
    const Vector2d left(-din.y(), din.x());
    Piece a;
    a.arc = true;
    a.a = entry[i] + left * (s * r);
    a.r = r;
    a.phi0 = heading_of(entry[i] - a.a);
    a.turn = s;
    a.len = r * std::abs(theta);
    arcs[i] = a;
    has_arc[i] = true;
  }
  std::vector<Piece> out;
  const std::size_t segs = p.closed ? n : n - 1;
  for (std::size_t i = 0; i < segs; ++i) {
    const std::size_t j = (i + 1) % n;
    Piece l;
    l.a = exit[i];
    l.dir = (entry[j] - exit[i]);
    l.len = l.dir.norm();
    l.dir = l.len > 0 ? Vector2d(l.dir / l.len) : Vector2d((p.points[j] - p.points[i]).normalized());
    out.push_back(l);
    if (has_arc[j] && (p.closed || j + 1 < n)) out.push_back(arcs[j]);
  }
  return out;
}

// Position and heading at arc length s along the pieces (clamped).
void sample(const std::vector<Piece>& pieces, double s, Vector2d& pos, double& heading) {
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    const Piece& pc = pieces[k];
    if (s > pc.len && k + 1 < pieces.size()) {
      s -= pc.len;
      continue;
    }
    s = std::clamp(s, 0.0, pc.len);
    if (!pc.arc) {
      pos = pc.a + pc.dir * s;
      heading = heading_of(pc.dir);
    } else {
      const double phi = pc.phi0 + pc.turn * s / pc.r;
      pos = pc.a + pc.r * Vector2d(std::cos(phi), std::sin(phi));
      heading = phi + pc.turn * M_PI / 2;
    }
    return;
  }
}

// Smooth zero-mean jitter with unit standard deviation: three sinusoids of
// seeded frequency (0.15-1.2 Hz) and phase. Own uniform mapping so the bytes
// do not depend on the standard library's distributions.
struct Jitter {
  double f[3], ph[3];
  explicit Jitter(std::mt19937_64& rng) {
    auto u = [&] { return static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0); };
    for (int i = 0; i < 3; ++i) {
      f[i] = 0.15 + 1.05 * u();
      ph[i] = 2 * M_PI * u();
    }
  }
  double operator()(double t) const {
    double v = 0;
    for (int i = 0; i < 3; ++i) v += std::sin(2 * M_PI * f[i] * t + ph[i]);
    return v * std::sqrt(2.0 / 3.0);  // each sinusoid has variance 1/2
  }
};

}  // namespace

void TrajectoryOptions::check() const {
  if (!(height > 0)) throw Error("trajectory height must be > 0");
  if (!(speed > 0)) throw Error("trajectory speed must be > 0");
  if (!(fps > 0)) throw Error("trajectory fps must be > 0");
  // 1000000 frames: over 9 hours at 30 Hz, each one rendered and written.
  if (frames < 0 || frames > 1000000) throw Error("trajectory frames must be in [0, 1000000]");
  if (std::abs(pitch_deg) >= 89) throw Error("trajectory pitch_deg must be within (-89, 89)");
  if (!(look_ahead >= 0)) throw Error("trajectory look_ahead must be >= 0");
  for (double j : {roll_jitter_deg, pitch_jitter_deg, yaw_jitter_deg, height_jitter})
    if (!(j >= 0)) throw Error("trajectory jitter must be >= 0");
}

double path_length(const Path& path) {
  double l = 0;
  for (const auto& p : build(path)) l += p.len;
  return l;
}

SE3 camera_pose(const Vector3d& pos, double yaw, double pitch_down, double roll) {
  const Vector3d f(std::cos(yaw), std::sin(yaw), 0), left(-std::sin(yaw), std::cos(yaw), 0), up(0, 0, 1);
  Eigen::Matrix3d R;
  R.col(0) = -left;  // camera x: right
  R.col(1) = -up;    // camera y: down
  R.col(2) = f;      // camera z: forward
  // Pitch down = rotation about camera x taking z towards +y (down).
  const Eigen::Matrix3d Rp = Eigen::AngleAxisd(-pitch_down, Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d Rr = Eigen::AngleAxisd(roll, Vector3d::UnitZ()).toRotationMatrix();
  return SE3(Eigen::Matrix3d(R * Rp * Rr), pos);
}

Trajectory generate_trajectory(const Scene& scene, const TrajectoryOptions& opt) {
  opt.check();
  const std::vector<Piece> pieces = build(scene.path);
  double total = 0;
  for (const auto& p : pieces) total += p.len;
  const double step = opt.speed / opt.fps;
  const int n = opt.frames > 0 ? opt.frames : static_cast<int>(std::floor(total / step + 1e-9)) + 1;
  std::mt19937_64 rng(static_cast<std::uint64_t>(opt.seed) * 0x9E3779B97F4A7C15ULL + 12345);
  const Jitter jr(rng), jp(rng), jy(rng), jh(rng);
  const double deg = M_PI / 180;
  Trajectory out;
  out.reserve(n);
  for (int i = 0; i < n; ++i) {
    const double t = i / opt.fps;
    double s = i * step;
    if (scene.path.closed) s = std::fmod(s, total);
    Vector2d xy;
    double heading = 0;
    sample(pieces, s, xy, heading);
    if (opt.look_ahead > 0) {
      double sa = s + opt.look_ahead, ha = 0;
      if (scene.path.closed) sa = std::fmod(sa, total);
      Vector2d ahead;
      sample(pieces, sa, ahead, ha);
      // Near the end of an open path the chord vanishes: keep the tangent.
      if ((ahead - xy).norm() > 0.25 * opt.look_ahead) heading = heading_of(ahead - xy);
    }
    const double yaw = heading + scene.path.yaw_offset_deg * deg + opt.yaw_jitter_deg * deg * jy(t);
    const double pitch = opt.pitch_deg * deg + opt.pitch_jitter_deg * deg * jp(t);
    const double roll = opt.roll_jitter_deg * deg * jr(t);
    const double z = opt.height + opt.height_jitter * jh(t);
    out.push_back({opt.start_time + t, camera_pose(Vector3d(xy.x(), xy.y(), z), yaw, pitch, roll)});
  }
  return out;
}

}  // namespace popslam::synth
