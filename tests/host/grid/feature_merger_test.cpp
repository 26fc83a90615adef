#include "vergence/grid/feature_merger.hpp"

#include "vergence/grid/map_merge.hpp"
#include "vergence/grid/world2d.hpp"

#include <gtest/gtest.h>

namespace vergence::grid {
namespace {

// On two views of one consistent map (B is A seen from a frame shifted and turned), the
// ORB + RANSAC baseline finds the transform.
TEST(FeatureMerge, RecoversTheTransformOfAConsistentCopy) {
  const MergeCase c = make_merge_case(9);
  const Pose2 truth{6.0, -4.0, 0.35};
  // B = A resampled in a frame at `truth`: p_A = truth(p_B).
  OccupancyGrid b(c.a.width(), c.a.height(), c.a.resolution_m(), c.a.origin());
  for (int iy = 0; iy < b.height(); ++iy) {
    for (int ix = 0; ix < b.width(); ++ix) {
      if (const auto ac = c.a.cell_of(truth.apply(b.cell_center(ix, iy)));
          ac && c.a.is_known(ac->x(), ac->y())) {
        b.set_log_odds(ix, iy, c.a.log_odds(ac->x(), ac->y()));
      }
    }
  }
  const auto r = feature_merge(c.a, b);
  ASSERT_TRUE(r.has_value());
  EXPECT_NEAR(r->b_in_a.x, truth.x, 0.5);
  EXPECT_NEAR(r->b_in_a.y, truth.y, 0.5);
  EXPECT_NEAR(r->b_in_a.theta, truth.theta, 0.03);
  EXPECT_GE(r->inliers, 12);
}

TEST(FeatureMerge, EmptyMapsGiveNoEstimate) {
  const OccupancyGrid a(50, 50, 0.1);
  EXPECT_FALSE(feature_merge(a, a).has_value());
}

TEST(FeatureImage, ColoursOccupiedBlackFreeWhiteUnknownGrey) {
  OccupancyGrid g(3, 1, 1.0);
  g.set_probability(0, 0, 0.9);
  g.set_probability(1, 0, 0.1);
  const cv::Mat img = grid_to_feature_image(g);
  EXPECT_EQ(img.at<std::uint8_t>(0, 0), 0);
  EXPECT_EQ(img.at<std::uint8_t>(0, 1), 255);
  EXPECT_EQ(img.at<std::uint8_t>(0, 2), 128);
}

}  // namespace
}  // namespace vergence::grid
