#pragma once
// Camera calibration: presets (tum-fr1, tum-fr2, tum-fr3, icl) or a YAML file
// with top-level keys fx fy cx cy width height [k1 k2 p1 p2 k3]. Other tools
// write this file: keep the key names.
#include <string>

#include "popslam/geometry/camera.h"

namespace popslam {

/// A preset name or a path to a calibration YAML; throws InputError naming
/// the file (and line) on anything invalid, e.g. zero focal length.
Camera load_camera(const std::string& preset_or_file);
void write_camera_yaml(const std::string& path, const Camera& cam);

}  // namespace popslam
