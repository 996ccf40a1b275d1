# The real-data quality tests score the segmenters with eval/segmentation_eval.h.
popslam_add_test(test_segment SOURCES test_segmenters.cpp test_classical.cpp test_colour_oracle.cpp test_learned.cpp
  DEPS popslam_segment popslam_eval opencv_imgcodecs)
# Committed fixture networks (tests/data/make_onnx_fixtures.py).
target_compile_definitions(test_segment PRIVATE POPSLAM_FIXTURE_DIR="${PROJECT_SOURCE_DIR}/tests/data")

# Tiny ONNX models for the onnx backend, generated at build time by
# scripts/make_tiny_onnx.py with Debian's python3-onnx (scripts/setup.sh).
execute_process(COMMAND /usr/bin/python3 -c "import onnx, numpy"
                RESULT_VARIABLE POPSLAM_ONNX_PY OUTPUT_QUIET ERROR_QUIET)
if(POPSLAM_ONNX_PY EQUAL 0)
  set(onnx_dir ${CMAKE_CURRENT_BINARY_DIR}/onnx)
  add_custom_command(
    OUTPUT ${onnx_dir}/tiny_seg2.onnx ${onnx_dir}/tiny_seg1.onnx
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/make_tiny_onnx.py ${onnx_dir}
    DEPENDS ${PROJECT_SOURCE_DIR}/scripts/make_tiny_onnx.py
    COMMENT "Generating tiny ONNX test models")
  add_custom_target(popslam_tiny_onnx DEPENDS ${onnx_dir}/tiny_seg2.onnx ${onnx_dir}/tiny_seg1.onnx)
  add_dependencies(test_segment popslam_tiny_onnx)
  target_compile_definitions(test_segment PRIVATE POPSLAM_TINY_ONNX_DIR="${onnx_dir}")
else()
  message(WARNING "python3-onnx not found for /usr/bin/python3: ONNX backend tests will be skipped")
  target_compile_definitions(test_segment PRIVATE POPSLAM_TINY_ONNX_DIR="")
endif()
