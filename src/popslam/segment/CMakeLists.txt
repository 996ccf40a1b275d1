popslam_add_stage(segment
  SOURCES ground_segmenter.cpp ceiling_segmentation.cpp classical_segmenter.cpp colour_oracle.cpp onnx_segmenter.cpp
          segment_classes.cpp class_upsampling.cpp learned_segmenter.cpp shipped_model.cpp
  DEPS popslam_core popslam_geometry opencv_core opencv_imgproc opencv_imgcodecs opencv_dnn opencv_ximgproc
       spdlog::spdlog)
# The source tree's models/ is the last place shipped models are looked for
# (shipped_model.h): a build tree runs without installing.
target_compile_definitions(popslam_segment PRIVATE POPSLAM_SOURCE_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
