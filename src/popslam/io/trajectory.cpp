#include "popslam/io/trajectory.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <spdlog/spdlog.h>

#include "popslam/core/error.h"
#include "popslam/io/text_table.h"

namespace popslam {
namespace {

// A quaternion written with 4 decimals (TUM ground truth) is off unit norm by
// ~1e-4; anything beyond 1e-2 is a corrupt or non-rotation column, not rounding.
constexpr double kUnitTolerance = 1e-2;

Eigen::Quaterniond checked_quaternion(double w, double x, double y, double z, const std::string& file,
                                      int line) {
  const Eigen::Quaterniond q(w, x, y, z);
  const double n = q.norm();
  if (!(std::abs(n - 1.0) <= kUnitTolerance)) {
    std::ostringstream os;
    os << "quaternion norm " << n << " is not close to 1";
    throw InputError(file, line, os.str());
  }
  return q.normalized();
}

Eigen::Matrix3d checked_rotation(const Eigen::Matrix3d& R, const std::string& file, int line) {
  const double ortho = (R * R.transpose() - Eigen::Matrix3d::Identity()).norm();
  const double det = R.determinant();
  if (!(ortho <= kUnitTolerance) || !(std::abs(det - 1.0) <= kUnitTolerance)) {
    std::ostringstream os;
    os << "3x3 block is not a rotation (|R R^T - I| = " << ortho << ", det = " << det << ")";
    throw InputError(file, line, os.str());
  }
  return R;
}

void require_exact_columns(const TextRow& row, std::size_t n, const std::string& file, const char* fmt) {
  if (row.tokens.size() != n)
    throw InputError(file, row.line,
                     std::string(fmt) + " line needs " + std::to_string(n) + " numbers, got " +
                         std::to_string(row.tokens.size()));
}

// EuRoC stamps are integer nanoseconds; splitting seconds and the remainder
// keeps the conversion to the nearest double (ns as a double would lose ~256 ns).
double parse_ns(const std::string& tok, const std::string& file, int line) {
  std::int64_t ns = 0;
  const char* b = tok.data();
  const char* e = b + tok.size();
  const auto [p, ec] = std::from_chars(b, e, ns);
  if (ec != std::errc() || p != e || ns < 0)
    throw InputError(file, line, "expected a non-negative integer nanosecond timestamp, got '" + tok + "'");
  return static_cast<double>(ns / 1000000000) + static_cast<double>(ns % 1000000000) * 1e-9;
}

// Shortest text that reads back to the same double.
std::string num(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

std::string stamp(double t) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.9f", t);
  return buf;
}

}  // namespace

TrajectoryFormat parse_trajectory_format(const std::string& name) {
  if (name == "tum") return TrajectoryFormat::kTum;
  if (name == "kitti") return TrajectoryFormat::kKitti;
  if (name == "euroc") return TrajectoryFormat::kEuroc;
  throw Error("unknown trajectory format '" + name + "' (expected tum, kitti or euroc)");
}

Trajectory read_trajectory(const std::string& path, TrajectoryFormat fmt) {
  const std::vector<TextRow> rows = read_text_table(path);
  Trajectory traj;
  traj.reserve(rows.size());
  for (const TextRow& row : rows) {
    const int line = row.line;
    auto at = [&](std::size_t k) { return parse_number(row.tokens[k], path, line); };
    StampedPose sp;
    switch (fmt) {
      case TrajectoryFormat::kTum: {
        require_exact_columns(row, 8, path, "TUM (t tx ty tz qx qy qz qw)");
        sp.t = at(0);
        const Eigen::Vector3d t(at(1), at(2), at(3));
        sp.T_world_cam = SE3(checked_quaternion(at(7), at(4), at(5), at(6), path, line), t);
        break;
      }
      case TrajectoryFormat::kKitti: {
        require_exact_columns(row, 12, path, "KITTI (3x4 row-major)");
        Eigen::Matrix3d R;
        Eigen::Vector3d t;
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) R(r, c) = at(4 * r + c);
          t(r) = at(4 * r + 3);
        }
        sp.t = static_cast<double>(traj.size());
        sp.T_world_cam = SE3(checked_rotation(R, path, line), t);
        break;
      }
      case TrajectoryFormat::kEuroc: {
        // Extra columns (velocities, biases in EuRoC state ground truth) are ignored.
        if (row.tokens.size() < 8)
          throw InputError(path, line,
                           "EuRoC line needs at least 8 values (ns px py pz qw qx qy qz), got " +
                               std::to_string(row.tokens.size()));
        sp.t = parse_ns(row.tokens[0], path, line);
        const Eigen::Vector3d t(at(1), at(2), at(3));
        sp.T_world_cam = SE3(checked_quaternion(at(4), at(5), at(6), at(7), path, line), t);
        break;
      }
    }
    if (!traj.empty() && sp.t < traj.back().t) {
      std::ostringstream os;
      os.precision(17);
      os << "timestamp " << sp.t << " goes back in time (previous " << traj.back().t << ")";
      throw InputError(path, line, os.str());
    }
    if (!traj.empty() && sp.t == traj.back().t) {
      // TUM ground truth rounds stamps to 0.1 ms and so repeats a few (fr2/desk
      // line 10863); the TUM tools keep the later line (a dict keyed by stamp).
      spdlog::debug("{}:{}: repeated timestamp {:.9f}, keeping this later pose", path, line, sp.t);
      traj.back() = sp;
      continue;
    }
    traj.push_back(sp);
  }
  return traj;
}

void write_trajectory(const std::string& path, const Trajectory& traj, TrajectoryFormat fmt) {
  std::ofstream out(path);
  if (!out) throw InputError(path, 0, "cannot open file for writing");
  switch (fmt) {
    case TrajectoryFormat::kTum:
      out << "# timestamp tx ty tz qx qy qz qw\n";
      for (const StampedPose& p : traj) {
        const auto q = p.T_world_cam.quaternion();
        const auto t = p.T_world_cam.translation();
        out << stamp(p.t) << ' ' << num(t.x()) << ' ' << num(t.y()) << ' ' << num(t.z()) << ' ' << num(q.x())
            << ' ' << num(q.y()) << ' ' << num(q.z()) << ' ' << num(q.w()) << '\n';
      }
      break;
    case TrajectoryFormat::kKitti:
      // KITTI has no stamps: a reader gives pose i the time i.
      for (const StampedPose& p : traj) {
        const Eigen::Matrix<double, 3, 4> m = p.T_world_cam.matrix3x4();
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 4; ++c) out << num(m(r, c)) << (r == 2 && c == 3 ? '\n' : ' ');
      }
      break;
    case TrajectoryFormat::kEuroc:
      out << "#timestamp, p_x, p_y, p_z, q_w, q_x, q_y, q_z\n";
      for (const StampedPose& p : traj) {
        if (!(p.t >= 0) || !std::isfinite(p.t))
          throw Error("EuRoC timestamps must be finite and non-negative, got " + num(p.t));
        // Whole seconds and fraction separately: t * 1e9 in one product would
        // round to ~256 ns at epoch-sized stamps.
        const double sec = std::floor(p.t);
        const std::int64_t ns = static_cast<std::int64_t>(sec) * 1000000000 +
                                static_cast<std::int64_t>(std::llround((p.t - sec) * 1e9));
        const auto q = p.T_world_cam.quaternion();
        const auto t = p.T_world_cam.translation();
        out << ns << ',' << num(t.x()) << ',' << num(t.y()) << ',' << num(t.z()) << ',' << num(q.w()) << ','
            << num(q.x()) << ',' << num(q.y()) << ',' << num(q.z()) << '\n';
      }
      break;
  }
  out.flush();
  if (!out) throw InputError(path, 0, "write failed");
}

}  // namespace popslam
