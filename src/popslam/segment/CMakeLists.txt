popslam_add_stage(segment
  SOURCES ground_segmenter.cpp ceiling_segmentation.cpp classical_segmenter.cpp colour_oracle.cpp onnx_segmenter.cpp
  DEPS popslam_core popslam_geometry opencv_core opencv_imgproc opencv_imgcodecs opencv_dnn spdlog::spdlog)
