# The offline training tool (training/, Python with Debian's python3-torch):
# a few iterations on a handful of synthetic images, exported to ONNX, that
# OpenCV dnn in Python must load and match to torch, and that the C++
# learned backend must load and run. Skipped (exit 77) where torch is not
# installed: users need it only to retrain.
set(POPSLAM_TRAINING_PYTHON "/usr/bin/python3" CACHE FILEPATH "Python with torch, cv2 and onnx for training/")
add_test(NAME training_smoke
  COMMAND bash ${PROJECT_SOURCE_DIR}/training/smoke_test.sh ${POPSLAM_TRAINING_PYTHON} $<TARGET_FILE:popslam_cli>
          ${CMAKE_CURRENT_BINARY_DIR}/smoke)
set_tests_properties(training_smoke PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
