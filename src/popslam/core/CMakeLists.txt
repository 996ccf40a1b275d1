popslam_add_stage(core
  SOURCES error.cpp error_stats.cpp progress.cpp yaml_config.cpp
  DEPS Eigen3::Eigen yaml-cpp spdlog::spdlog nlohmann_json::nlohmann_json)
