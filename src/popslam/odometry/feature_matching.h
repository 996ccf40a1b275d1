#pragma once
// Descriptor matching between two keyframes' ORB features: for each feature
// of prev the best and second-best Hamming distance over the features of cur
// within search_radius_px, Lowe's ratio test, and mutual best.
#include <opencv2/core/types.hpp>
#include <vector>

#include "popslam/odometry/feature_odometry.h"

namespace popslam {

/// The inner loop that compares descriptors. All kernels return the same
/// matches (tests/odometry/test_feature_matching.cpp); they differ in speed.
enum class MatchKernel {
  automatic,  // avx512 where the CPU has it, else avx2, else scalar
  scalar,     // one candidate at a time, popcnt where the CPU has it
  avx512,     // eight candidates at a time (AVX-512 F, VL and VPOPCNTDQ)
  avx2,       // eight candidates' radius test, four at a time Hamming (AVX2 nibble-table popcount)
};

/// Whether this CPU can run the kernel (automatic and scalar: always).
bool match_kernel_available(MatchKernel kernel);
/// The kernel automatic runs on this CPU: "avx512", "avx2" or "scalar" (run stats).
const char* automatic_match_kernel();

/// Lowe-ratio, mutually best descriptor matches prev -> cur within
/// search_radius_px (queryIdx into prev, trainIdx into cur), in prev order.
/// Throws popslam::Error for non-binary descriptors or an unavailable kernel.
std::vector<cv::DMatch> match_features(const FeatureFrame& prev, const FeatureFrame& cur,
                                       const FeatureOdometryOptions& opt,
                                       MatchKernel kernel = MatchKernel::automatic);

/// The same matching with prev feature i searched within radius_px of
/// at[i] instead of its own position (search by projection: at[i] is where a
/// pose puts it); a non-finite at[i] is not searched. at has one entry per
/// prev descriptor (throws popslam::Error otherwise). mutual = false: a cur
/// keypoint claimed by several prev features goes to the nearest in
/// descriptor among those that passed their ratio test, rather than only to
/// its mutual best (which may have failed it): around a pose the search
/// discs are small, and a feature outside them should not veto a match.
std::vector<cv::DMatch> match_features_at(const FeatureFrame& prev, const std::vector<cv::Point2f>& at,
                                          const FeatureFrame& cur, double radius_px, int max_hamming, double ratio,
                                          bool mutual = true, MatchKernel kernel = MatchKernel::automatic);

}  // namespace popslam
