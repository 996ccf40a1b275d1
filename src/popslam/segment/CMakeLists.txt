popslam_add_stage(segment
  SOURCES ground_segmenter.cpp ceiling_segmentation.cpp classical_segmenter.cpp colour_oracle.cpp onnx_segmenter.cpp
          segmentation_eval.cpp
  DEPS popslam_core popslam_geometry popslam_io popslam_eval
       opencv_core opencv_imgproc opencv_imgcodecs opencv_dnn nlohmann_json::nlohmann_json)
