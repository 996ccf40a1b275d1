# Place recognition by appearance: a vocabulary tree over binary ORB
# descriptors (hierarchical k-medians in Hamming space), bag-of-words vectors
# with tf-idf weights, and a keyframe database with an inverted index; the
# odometry's ORB features for training from images.
popslam_add_stage(place
  SOURCES binary_descriptor.cpp binary_kmedians.cpp bow_vector.cpp vocabulary.cpp vocabulary_file.cpp
          keyframe_database.cpp vocabulary_training.cpp
  DEPS popslam_core popslam_odometry opencv_core opencv_imgcodecs spdlog::spdlog)
