#include "popslam/backend/corridor_sim.h"

#include <cmath>
#include <random>

namespace popslam {

namespace {

constexpr double kDeg = M_PI / 180.0;

SE3 camera_pose(double y, double height, double yaw, double pitch) {
  // Level camera looking along +y: x_c = +x_w, y_c = -z_w, z_c = +y_w.
  Eigen::Matrix3d R0;
  R0 << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d Rx = Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return SE3(Eigen::Matrix3d(Rz * R0 * Rx), Eigen::Vector3d(0, y, height));
}

Plane perturb(const Plane& p, double sa, double so, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Vector3d n = p.normal();
  int k = 0;
  n.cwiseAbs().minCoeff(&k);
  const Eigen::Vector3d b1 = n.cross(Eigen::Vector3d::Unit(k)).normalized(), b2 = n.cross(b1);
  const Eigen::Vector3d n2 = (n + sa * g(rng) * b1 + sa * g(rng) * b2).normalized();
  return Plane(n2, p.offset() + so * g(rng));
}

}  // namespace

CorridorData make_corridor(const CorridorOptions& o, const PlaneNoiseOptions& noise) {
  CorridorData d;
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int K = o.keyframes;
  for (int k = 0; k < K; ++k) {
    const double y = k * o.spacing;
    const double yaw = 3.0 * kDeg * std::sin(0.35 * k);
    const double pitch = -10.0 * kDeg + 2.0 * kDeg * std::sin(0.5 * k);
    d.true_poses.push_back(camera_pose(y, o.camera_height + 0.02 * std::sin(0.7 * k), yaw, pitch));
  }
  d.odometry.push_back(SE3());
  for (int k = 1; k < K; ++k) {
    Eigen::Matrix<double, 6, 1> xi;
    xi << o.odom_sigma_xyz * g(rng), o.odom_sigma_xyz * g(rng), o.odom_sigma_xyz * g(rng),
        o.odom_sigma_rpy_deg * kDeg * g(rng), o.odom_sigma_rpy_deg * kDeg * g(rng),
        o.odom_sigma_rpy_deg * kDeg * g(rng);
    d.odometry.push_back(d.true_poses[k - 1].inverse() * d.true_poses[k] * SE3::exp(xi));
  }

  // Planes with their along-corridor extent [y0, y1] for visibility.
  struct Extent {
    double y0, y1;
    int kind;  // 0 ground, 1 wall, 2 face, 3 end wall
  };
  std::vector<Extent> ext;
  d.true_planes.push_back(Plane(Eigen::Vector3d(0, 0, 1), 0.0));
  d.labels.push_back(PlaneLabel::kGround);
  ext.push_back({-1e9, 1e9, 0});
  const double y_end = (K - 1) * o.spacing + (o.end_wall ? o.end_wall_gap : o.view_max + 1.0);
  for (double y0 = 0; y0 < y_end; y0 += o.segment_length)
    for (int side = -1; side <= 1; side += 2) {
      const double a = o.wall_jitter_deg * kDeg * u(rng);
      const Eigen::Vector3d n(-side * std::cos(a), std::sin(a), 0);  // facing the corridor
      const Eigen::Vector3d p(side * (0.5 * o.width + o.wall_jitter_offset * u(rng)), y0 + 0.5 * o.segment_length, 0);
      d.true_planes.push_back(Plane::from_point_normal(p, n));
      d.labels.push_back(PlaneLabel::kWall);
      ext.push_back({y0, y0 + o.segment_length, 1});
    }
  if (o.face_every > 0)
    for (double yf = o.face_every; yf < y_end; yf += o.face_every) {
      d.true_planes.push_back(Plane::from_point_normal(Eigen::Vector3d(0, yf, 0), Eigen::Vector3d(0, -1, 0)));
      d.labels.push_back(PlaneLabel::kWall);
      ext.push_back({yf, yf, 2});
    }
  if (o.end_wall) {
    d.true_planes.push_back(Plane::from_point_normal(Eigen::Vector3d(0, y_end, 0), Eigen::Vector3d(0, -1, 0)));
    d.labels.push_back(PlaneLabel::kWall);
    ext.push_back({y_end, y_end, 3});
  }

  d.observations.resize(K);
  for (int k = 0; k < K; ++k) {
    const SE3& T = d.true_poses[k];
    const double yc = T.translation().y();
    for (int j = 0; j < static_cast<int>(d.true_planes.size()); ++j) {
      const Extent& e = ext[j];
      bool vis = false;
      if (e.kind == 0) vis = true;
      else if (e.kind == 1) vis = e.y1 > yc + o.view_min && e.y0 < yc + o.view_max;
      else if (e.kind == 2) vis = e.y0 > yc + o.view_min && e.y0 < yc + o.view_max;
      else vis = e.y0 - yc < o.end_wall_view;
      if (!vis) continue;
      CorridorObservation ob;
      ob.plane = j;
      ob.distance = std::abs(d.true_planes[j].signed_distance(T.translation()));
      ob.z_cam = d.true_planes[j].transformed_to(T);
      if (o.measurement_noise > 0)
        ob.z_cam = perturb(ob.z_cam, o.measurement_noise * noise.sigma_angle(ob.distance),
                           o.measurement_noise * noise.sigma_offset(ob.distance), rng);
      d.observations[k].push_back(ob);
    }
  }
  return d;
}

std::vector<PlaneId> feed_corridor(const CorridorData& data, const CorridorOptions& opt,
                                   const PlaneNoiseOptions& noise, PlaneGraph& graph, bool incremental) {
  const PlaneErrorModel model = graph.options().plane_error;
  std::vector<PlaneId> ids(data.true_planes.size(), -1);
  const Matrix6d L_odo = pose_sqrt_information(Eigen::Vector3d::Constant(opt.odom_sigma_xyz),
                                               Eigen::Vector3d::Constant(opt.odom_sigma_rpy_deg * kDeg));
  for (int k = 0; k < static_cast<int>(data.true_poses.size()); ++k) {
    const SE3 init = k == 0 ? data.true_poses[0] : graph.pose(k - 1) * data.odometry[k];
    const PoseId p = graph.add_pose(init, 0.1 * k);
    if (k == 0)
      graph.add_pose_prior(p, init, pose_sqrt_information(Eigen::Vector3d::Constant(1e-3), Eigen::Vector3d::Constant(1e-3)));
    else
      graph.add_odometry(p - 1, p, data.odometry[k], L_odo);
    for (const CorridorObservation& ob : data.observations[k]) {
      if (ids[ob.plane] < 0) {
        ids[ob.plane] = graph.add_plane(ob.z_cam.transformed_from(init), data.labels[ob.plane]);
        if (data.labels[ob.plane] == PlaneLabel::kGround) graph.add_ground_prior(ids[ob.plane], 1e-3, 1e-3);
      }
      graph.add_plane_measurement(p, ids[ob.plane], ob.z_cam,
                                  plane_sqrt_information(ob.z_cam, ob.distance, noise, model));
    }
    if (incremental) graph.optimize_incremental();
  }
  return ids;
}

}  // namespace popslam
