# One folder per stage, mirroring src/popslam/<stage>/, then the CLI and
# install tests.
foreach(stage core geometry io synth segment lines popup backend mapping odometry place pipeline eval report cli install training)
  add_subdirectory(${stage})
endforeach()
