# Stages in layering order: a stage may link only stages listed before it.
set(POPSLAM_STAGES core geometry io synth segment lines popup backend mapping
                   odometry place pipeline eval report)

add_library(popslam INTERFACE)
add_library(popslam::popslam ALIAS popslam)
foreach(stage IN LISTS POPSLAM_STAGES)
  add_subdirectory(${stage})
  target_link_libraries(popslam INTERFACE popslam_${stage})
endforeach()
install(TARGETS popslam EXPORT popslamTargets)
