#include "popslam/io/calibration.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <set>
#include <sstream>

#include "popslam/core/error.h"
#include "popslam/core/yaml_config.h"

namespace popslam {

namespace {

int line_of(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

std::string num(double v) {
  std::ostringstream os;
  os << std::setprecision(6) << v;
  return os.str();
}

Camera read_camera_yaml(const std::string& path) {
  require_not_directory(path);
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(path, 0, "cannot open calibration file");
  } catch (const YAML::ParserException& e) {
    throw InputError(path, e.mark.line + 1, "YAML syntax error: " + e.msg);
  }
  require(root.IsMap(), path, 1, "calibration must be a YAML map with fx fy cx cy width height");
  YamlReader::check_unique_keys(root, path);
  static const std::set<std::string> kKnown = {"fx", "fy", "cx", "cy", "width", "height",
                                               "k1", "k2", "p1", "p2", "k3"};
  for (const auto& kv : root) {
    if (!kv.first.IsScalar()) throw InputError(path, line_of(kv.first), "calibration keys must be plain names");
    const std::string key = kv.first.as<std::string>();
    if (!kKnown.count(key))
      throw InputError(path, line_of(kv.first),
                       "unknown calibration key '" + key + "' (known: fx fy cx cy width height k1 k2 p1 p2 k3)");
  }
  auto get = [&](const char* key, bool required, double def) -> std::pair<double, int> {
    const YAML::Node n = root[key];
    if (!n) {
      if (required) throw InputError(path, 0, std::string("calibration is missing '") + key + "'");
      return {def, 0};
    }
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      throw InputError(path, line_of(n), std::string("bad value for '") + key + "'");
    }
    if (!std::isfinite(v)) throw InputError(path, line_of(n), std::string("'") + key + "' must be finite");
    return {v, line_of(n)};
  };
  const double fx = get("fx", true, 0).first, fy = get("fy", true, 0).first;
  const double cx = get("cx", true, 0).first, cy = get("cy", true, 0).first;
  const auto [w, lw] = get("width", true, 0);
  const auto [h, lh] = get("height", true, 0);
  // Sizes are checked before the cast to int (1e12 would not fit); every other bound is Camera's.
  auto side = [&](const char* key, double v, int line) {
    if (v <= 0 || v != std::round(v)) throw InputError(path, line, std::string(key) + " must be a positive integer");
    if (v > Camera::kMaxImageSide)
      throw InputError(path, line, std::string(key) + " " + num(v) + " is too large (at most " +
                                       std::to_string(Camera::kMaxImageSide) + " px)");
    return static_cast<int>(v);
  };
  const int wi = side("width", w, lw), hi = side("height", h, lh);
  Distortion d;
  d.k1 = get("k1", false, 0).first;
  d.k2 = get("k2", false, 0).first;
  d.p1 = get("p1", false, 0).first;
  d.p2 = get("p2", false, 0).first;
  d.k3 = get("k3", false, 0).first;
  Camera cam(fx, fy, cx, cy, wi, hi, d);
  if (const auto p = cam.problem()) throw InputError(path, line_of(root[p->key]), p->message);
  return cam;
}

}  // namespace

Camera load_camera(const std::string& preset_or_file) {
  const std::string& s = preset_or_file;
  // Presets: reference.md Sec. 5 (ORB-SLAM2 TUM{1,2,3}.yaml) and the data README.
  if (s == "tum-fr1")
    return Camera(517.306408, 516.469215, 318.643040, 255.313989, 640, 480,
                  Distortion{0.262383, -0.953104, -0.005358, 0.002628, 1.163314});
  if (s == "tum-fr2")
    return Camera(520.908620, 521.007327, 325.141442, 249.701764, 640, 480,
                  Distortion{0.231222, -0.784899, -0.003257, -0.000105, 0.917205});
  if (s == "tum-fr3") return Camera(535.4, 539.2, 320.1, 247.6, 640, 480);
  // ICL-NUIM states fy < 0: see to_standard_convention() in io/sequence.h.
  if (s == "icl") return Camera(481.20, -480.00, 319.5, 239.5, 640, 480);
  if (!std::filesystem::exists(s))
    throw InputError(s, 0, "not a camera preset (tum-fr1, tum-fr2, tum-fr3, icl) nor an existing calibration file");
  return read_camera_yaml(s);
}

void write_camera_yaml(const std::string& path, const Camera& cam) {
  std::ofstream out(path);
  if (!out) throw InputError(path, 0, "cannot write calibration file");
  // 17 significant digits: a double survives the text round trip exactly.
  out << std::setprecision(17);
  out << "# popslam camera: pinhole + OpenCV radial-tangential distortion\n";
  out << "fx: " << cam.fx() << "\nfy: " << cam.fy() << "\ncx: " << cam.cx() << "\ncy: " << cam.cy() << "\n";
  out << "width: " << cam.width() << "\nheight: " << cam.height() << "\n";
  const Distortion& d = cam.distortion();
  if (!d.is_zero())
    out << "k1: " << d.k1 << "\nk2: " << d.k2 << "\np1: " << d.p1 << "\np2: " << d.p2 << "\nk3: " << d.k3 << "\n";
  if (!out) throw InputError(path, 0, "failed writing calibration file");
}

}  // namespace popslam
