#include "vergence/grid/map_merge.hpp"

#include "vergence/grid/world2d.hpp"

#include <gtest/gtest.h>

namespace vergence::grid {
namespace {

TEST(MergeGrids, ContainsBothMapsAndAgreesWhereTheyOverlap) {
  OccupancyGrid a(10, 10, 1.0);
  OccupancyGrid b(10, 10, 1.0);
  a.set_probability(2, 2, 0.9);
  b.set_probability(1, 1, 0.9);  // at (1.5, 1.5) in B
  b.set_probability(8, 8, 0.2);
  const Pose2 b_in_a{15.0, 0.0, 0.0};
  const OccupancyGrid m = merge_grids(a, b, b_in_a);
  EXPECT_EQ(m.width(), 25);
  EXPECT_EQ(m.height(), 10);
  EXPECT_GT(m.probability_at({2.5, 2.5}), 0.85);
  EXPECT_GT(m.probability_at({16.5, 1.5}), 0.85);
  EXPECT_LT(m.probability_at({23.5, 8.5}), 0.3);
  EXPECT_DOUBLE_EQ(m.probability_at({12.5, 5.5}), 0.5);
}

TEST(MergeGrids, EvidenceAddsInLogOdds) {
  OccupancyGrid a(4, 4, 1.0);
  OccupancyGrid b(4, 4, 1.0);
  a.set_probability(1, 1, 0.7);
  b.set_probability(1, 1, 0.7);
  const OccupancyGrid m = merge_grids(a, b, {});
  EXPECT_NEAR(m.probability(1, 1), probability_of(2.0 * log_odds_of(0.7)), 1e-5);
}

TEST(OverlayImage, ColoursObstaclesOfEachMapAndTheirOverlap) {
  OccupancyGrid a(4, 4, 1.0);
  OccupancyGrid b(4, 4, 1.0);
  a.set_probability(0, 0, 0.9);
  a.set_probability(3, 3, 0.9);
  b.set_probability(3, 3, 0.9);
  b.set_probability(1, 0, 0.9);
  const cv::Mat img = overlay_image(a, b, {});
  ASSERT_EQ(img.rows, 4);
  // Row 0 of the picture is the top of the map (iy = 3).
  EXPECT_EQ(img.at<cv::Vec3b>(0, 3), cv::Vec3b(0, 220, 255));  // both: yellow
  EXPECT_EQ(img.at<cv::Vec3b>(3, 0), cv::Vec3b(40, 40, 220));  // A only: red
  EXPECT_EQ(img.at<cv::Vec3b>(3, 1), cv::Vec3b(40, 180, 40));  // B only: green
  const cv::Mat both = overlay_before_after(a, b, {}, {});
  EXPECT_EQ(both.cols, 2 * 4 + 4);
}

}  // namespace
}  // namespace vergence::grid
