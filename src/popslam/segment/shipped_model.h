#pragma once
// Where the models shipped with popslam (the repository's models/ folder,
// installed to share/popslam/models) are found at run time.
#include <string>
#include <vector>

namespace popslam {

/// The project's floor/wall/ceiling network (segment.backend learned).
inline constexpr const char* kLearnedModelFile = "segnet_fwc.onnx";

/// The folders searched, in order: $POPSLAM_MODEL_DIR (when set),
/// <folder of the running executable>/../share/popslam/models (an install),
/// the source tree's models/ (a build tree; compiled in).
std::vector<std::string> model_search_dirs();

/// The first existing <dir>/file of model_search_dirs(); InputError naming
/// file and every folder looked in when there is none.
std::string find_shipped_model(const std::string& file);

}  // namespace popslam
