#pragma once
// Plane-built indoor scene for the synthetic renderer (docs/synth.md).
//
// World frame: z up, floor at z = 0 (as TUM's mocap frame and
// docs/architecture.md). A scene is described by floor polygons, vertical
// walls given as floor polylines with a height, an optional ceiling, boxes,
// door frames and baseboards, lights and a camera path. compile_scene()
// turns it into planar polygon faces that the renderer ray-casts.
#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "popslam/geometry/plane.h"

namespace popslam::synth {

/// Surface appearance: albedo colour (linear RGB in [0,1]), a low-amplitude
/// value-noise texture and optional sparse posters (high-contrast patches).
struct Material {
  Eigen::Vector3d color{0.8, 0.8, 0.8};
  double noise = 0.02;        // relative albedo noise amplitude (0 = flat)
  double noise_scale = 0.03;  // noise texel size [m]
  double posters = 0.0;       // posters per m^2 of surface (0 = textureless)
  double poster_size = 0.5;   // mean poster edge [m]
  // Optional periodic grid (tiles, planks, carpet tiles): lines every grid_u
  // along the face's u axis and grid_v along v, each cell's albedo varied by
  // up to grid_jitter. 0 = none, the default: scenes without it render as before.
  double grid_u = 0;            // line pitch along u [m]; 0 = no lines
  double grid_v = 0;            // line pitch along v [m]; 0 = no lines
  double grid_line = 0.005;     // line width [m]
  double grid_contrast = 0.3;   // relative darkening of the lines [0, 1]
  double grid_jitter = 0;       // relative albedo variation between cells [0, 0.5]
  double grid_stagger = 0;      // shift of the u lines from one v row to the next [cells, 0-1]; 0.5 = planks
};

struct FloorPolygon {
  std::vector<Eigen::Vector2d> points;  // closed: first vertex NOT repeated
  std::string material = "floor";
};

struct Baseboard {
  double height = 0.0;  // 0 = no baseboard [m]
  double depth = 0.015; // protrusion from each side of the wall [m]
  std::string material = "baseboard";
};

/// A zero-thickness, double-sided vertical wall along a floor polyline.
struct Wall {
  std::vector<Eigen::Vector2d> points;  // polyline; closed if `closed`
  bool closed = false;
  double height = 2.5;
  std::string material = "wall";
  Baseboard baseboard;
};

struct Ceiling {
  bool enabled = false;
  double height = 2.5;
  std::string material = "ceiling";
  std::vector<FloorPolygon> polygons;  // empty = the floor polygons
};

/// Axis-aligned box rotated by yaw about its vertical centre axis.
struct Box {
  Eigen::Vector2d center{0, 0};
  Eigen::Vector3d size{0.5, 0.5, 1.0};  // x, y, z extent before yaw [m]
  double yaw_deg = 0;
  double z0 = 0;  // bottom height [m]
  std::string material = "box";
};

/// A door frame centred on a wall at `at`, the wall running along yaw:
/// two jambs, a lintel and a door panel slightly proud of both wall faces.
struct Door {
  Eigen::Vector2d at{0, 0};
  double yaw_deg = 0;
  double width = 0.9, height = 2.05;
  double frame = 0.06;  // jamb/lintel width [m]
  double depth = 0.03;  // frame protrusion from each wall face [m]
  std::string material = "frame";
  std::string panel_material = "door";
};

struct Light {
  Eigen::Vector3d position{0, 0, 2.4};
  double intensity = 1.0;
  double radius = 3.0;  // falloff 1 / (1 + (d / radius)^2)
};

/// Camera path on the floor: a polyline walked at constant speed, corners
/// rounded by circular arcs of corner_radius.
struct Path {
  std::vector<Eigen::Vector2d> points;
  bool closed = false;
  double corner_radius = 0.8;
  double yaw_offset_deg = 0;  // camera heading relative to the walking direction
};

struct Scene {
  std::string name = "scene";
  std::map<std::string, Material> materials;
  std::vector<FloorPolygon> floor;
  std::vector<Wall> walls;
  Ceiling ceiling;
  std::vector<Box> boxes;
  std::vector<Door> doors;
  std::vector<Light> lights;
  double ambient = 0.3;
  Path path;
};

/// Scene file (YAML; JSON is valid YAML too). Unknown keys, non-closed floor
/// polygons (last vertex must repeat the first), self-intersecting floors,
/// walls of non-positive height, unknown materials ... throw InputError
/// "<file>:<line>: ..." at the offending node.
Scene load_scene(const std::string& path);
/// Same, from text (`source` names it in errors).
Scene parse_scene(const std::string& yaml_text, const std::string& source);
/// Writes a scene in the format load_scene reads (round-trips exactly up to
/// printing precision).
void write_scene(const std::string& path, const Scene& scene);
std::string scene_to_yaml(const Scene& scene);

/// Even-odd point-in-polygon test (poly closed implicitly, first vertex not repeated).
bool point_in_polygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p);

/// Presets: room, corridor, corridor-turns, loop60, office.
Scene preset_scene(const std::string& name);
std::vector<std::string> preset_names();
/// A preset name or a path to a scene file.
Scene load_scene_or_preset(const std::string& preset_or_file);

enum class FaceLabel { kGround, kWall, kCeiling, kObject };
const char* label_name(FaceLabel l);

/// Per-pixel classes of RenderedFrame::classes (segmentation training labels).
enum SurfaceClass : std::uint8_t { kClassOther = 0, kClassFloor = 1, kClassWall = 2, kClassCeiling = 3, kClassNone = 255 };
SurfaceClass surface_class(FaceLabel l);

/// One planar polygon of the compiled scene.
struct Face {
  std::vector<Eigen::Vector3d> polygon;  // world, in order (simple polygon)
  Eigen::Vector3d normal;                // unit; the face's front side
  double offset = 0;                     // normal . X + offset = 0
  Eigen::Vector3d axis_u, axis_v;        // in-plane unit axes (texture coords)
  bool two_sided = true;                 // walls; box faces are one-sided
  FaceLabel label = FaceLabel::kObject;
  // The class for segmentation labels: as label, but door panels, frames and
  // baseboards count as wall (label stays object: the ground-truth planes use it).
  FaceLabel segment_class = FaceLabel::kObject;
  int material = 0;                      // index into CompiledScene::materials
  int plane_id = 0;                      // >= 1, shared by coplanar same-label faces
};

struct PlaneInfo {
  int id = 0;
  Plane plane;  // world equation, normal towards the visible/inside side
  FaceLabel label = FaceLabel::kObject;
  std::vector<std::vector<Eigen::Vector3d>> polygons;
};

struct CompiledScene {
  std::vector<Face> faces;
  std::vector<Material> materials;
  std::vector<std::string> material_names;
  std::vector<PlaneInfo> planes;  // planes[i].id == i + 1
  std::vector<Light> lights;
  double ambient = 0.3;
};

/// Turns walls, boxes, doors, baseboards into faces and assigns plane ids
/// (coplanar faces of the same label share one id).
CompiledScene compile_scene(const Scene& scene);

}  // namespace popslam::synth
