#include "vergence/vision/patch.hpp"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>

namespace vergence::vision {
namespace {

const std::string kSamples = "/usr/share/doc/opencv-doc/examples/data/";

// A textured test image: smoothed white noise (blobs of a few pixels).
cv::Mat texture(int w, int h, int seed) {
  cv::Mat f(h, w, CV_32F);
  cv::RNG rng(static_cast<std::uint64_t>(seed));
  rng.fill(f, cv::RNG::NORMAL, 0.0, 1.0);
  cv::GaussianBlur(f, f, cv::Size(0, 0), 2.0);
  cv::normalize(f, f, 20, 235, cv::NORM_MINMAX);
  cv::Mat out;
  f.convertTo(out, CV_8U);
  return out;
}

TEST(Patch, NssdIsZeroForAffineIntensityChangesAndFourForInversion) {
  const cv::Mat a = texture(15, 15, 1);
  cv::Mat b;
  a.convertTo(b, CV_8U, 0.5, 40.0);
  EXPECT_LT(nssd(a, b), 0.01);
  cv::Mat inv = 255 - a;
  EXPECT_NEAR(nssd(a, inv), 4.0, 0.01);
  const cv::Mat c = texture(15, 15, 2);
  EXPECT_GT(nssd(a, c), 0.4);
}

TEST(Patch, BestPatchesAreStrongestFirstAndDoNotOverlap) {
  const cv::Mat img = texture(320, 240, 3);
  const auto found = find_best_patches(img, cv::Rect(0, 0, 320, 240), 10);
  ASSERT_EQ(found.size(), 10u);
  for (std::size_t i = 0; i < found.size(); ++i) {
    if (i > 0) {
      EXPECT_LE(found[i].min_eigenvalue, found[i - 1].min_eigenvalue);
    }
    for (std::size_t j = 0; j < i; ++j) {
      const Eigen::Vector2d d = (found[i].centre_px - found[j].centre_px).cwiseAbs();
      EXPECT_TRUE(d.x() >= 15 || d.y() >= 15) << i << " overlaps " << j;
    }
  }
  // The first is the maximum of the minimum-eigenvalue map over valid centres.
  cv::Mat eig;
  cv::cornerMinEigenVal(img, eig, 15, 3);
  double best = 0.0;
  cv::minMaxLoc(eig(cv::Rect(8, 8, 320 - 16, 240 - 16)), nullptr, &best);
  EXPECT_NEAR(found[0].min_eigenvalue, best, 1e-6 * best);
}

TEST(Patch, FlatImagesGiveNoCandidates) {
  const cv::Mat flat(240, 320, CV_8U, cv::Scalar(128));
  EXPECT_TRUE(find_best_patches(flat, cv::Rect(0, 0, 320, 240), 5).empty());
}

TEST(Patch, EllipseSearchFindsASubPixelShift) {
  const cv::Mat img = texture(320, 240, 4);
  const Eigen::Vector2d at{160, 120};
  const cv::Mat patch = extract_patch(img, at, 15);
  cv::Mat shifted;
  const cv::Mat M = (cv::Mat_<double>(2, 3) << 1, 0, 7.3, 0, 1, -4.6);
  cv::warpAffine(img, shifted, M, img.size(), cv::INTER_CUBIC);
  const PatchMatch m = search_ellipse(shifted, patch, {at, 25.0 * Eigen::Matrix2d::Identity()});
  ASSERT_TRUE(m.ok()) << to_string(m.failure);
  EXPECT_NEAR(m.position_px.x(), 167.3, 0.2);
  EXPECT_NEAR(m.position_px.y(), 115.4, 0.2);
  EXPECT_LT(m.nssd, 0.1);
}

TEST(Patch, ARegionWithoutTheFeatureIsAFailureNotAFalseMatch) {
  const cv::Mat img = texture(320, 240, 5);
  const cv::Mat other = texture(320, 240, 6);
  const cv::Mat patch = extract_patch(other, {100, 100}, 15);
  int false_matches = 0;
  for (int y = 40; y < 220; y += 40) {
    for (int x = 40; x < 300; x += 40) {
      const PatchMatch m = search_ellipse(img, patch, {{x, y}, 16.0 * Eigen::Matrix2d::Identity()});
      if (m.ok()) ++false_matches;
      EXPECT_EQ(m.failure == MatchFailure::no_match || m.ok(), true);
    }
  }
  EXPECT_EQ(false_matches, 0);
  // And an ellipse off the image is reported as such.
  const PatchMatch off = search_ellipse(img, patch, {{-200, -200}, Eigen::Matrix2d::Identity()});
  EXPECT_EQ(off.failure, MatchFailure::outside_image);
  const cv::Mat flat(15, 15, CV_8U, cv::Scalar(100));
  EXPECT_EQ(search_ellipse(img, flat, {{160, 120}, Eigen::Matrix2d::Identity()}).failure,
            MatchFailure::flat_patch);
}

TEST(Patch, EllipseLimitsTheSearch) {
  // The patch's true place lies outside a narrow ellipse along x: no match, although a wide
  // one finds it.
  const cv::Mat img = texture(320, 240, 7);
  const cv::Mat patch = extract_patch(img, {200, 120}, 15);
  Eigen::Matrix2d narrow;
  narrow << 4.0, 0.0, 0.0, 400.0;
  EXPECT_FALSE(search_ellipse(img, patch, {{160, 120}, narrow}).ok());
  Eigen::Matrix2d wide;
  wide << 400.0, 0.0, 0.0, 4.0;
  const PatchMatch m = search_ellipse(img, patch, {{160, 120}, wide});
  ASSERT_TRUE(m.ok());
  EXPECT_NEAR(m.position_px.x(), 200.0, 0.1);
}

TEST(Patch, RealViewpointChangeOnGraffiti) {
  // Mikolajczyk's graffiti images 1 and 3 (opencv-doc), about 30 degrees of viewpoint change
  // apart, with their ground-truth homography H1to3p. Patches picked in image 1 are searched
  // for in image 3 around the homography's prediction (offset by a few pixels, 3-sigma
  // ellipse of 15 px, a typical size for a tracked feature); accepted matches must be where the
  // homography says. 15x15 NSSD is beyond its comfort across 30 degrees: only about a fifth
  // of the patches match, and the others must fail rather than match somewhere else.
  const cv::Mat a = cv::imread(kSamples + "graf1.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat b = cv::imread(kSamples + "graf3.png", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(a.empty()) << "install opencv-doc (scripts/setup)";
  ASSERT_FALSE(b.empty());
  cv::Mat H;
  cv::FileStorage fs(kSamples + "H1to3p.xml", cv::FileStorage::READ);
  fs.getFirstTopLevelNode() >> H;
  ASSERT_EQ(H.rows, 3);
  const auto candidates = find_best_patches(a, central_region(a.size(), 0.6), 40);
  int tried = 0;
  int matched = 0;
  int wrong = 0;
  for (const auto& c : candidates) {
    std::vector<cv::Point2d> src{{c.centre_px.x(), c.centre_px.y()}};
    std::vector<cv::Point2d> dst;
    cv::perspectiveTransform(src, dst, H);
    const Eigen::Vector2d truth{dst[0].x, dst[0].y};
    if (truth.x() < 20 || truth.y() < 20 || truth.x() > b.cols - 20 || truth.y() > b.rows - 20) {
      continue;
    }
    ++tried;
    const cv::Mat patch = extract_patch(a, c.centre_px, 15);
    const PatchMatch m = search_ellipse(
        b, patch, {truth + Eigen::Vector2d(2, -1.5), 25.0 * Eigen::Matrix2d::Identity()});
    if (!m.ok()) continue;
    ++matched;
    if ((m.position_px - truth).norm() > 3.0) ++wrong;
  }
  ASSERT_GE(tried, 20);
  // Measured: 8 of 40 matched, none wrongly (OpenCV 4.6, this machine).
  EXPECT_GE(matched, tried / 6) << matched << " of " << tried;
  EXPECT_LE(wrong, matched / 10) << wrong << " wrong of " << matched;
}

TEST(Patch, EpipolarSearchOnARealStereoPair) {
  // aloeL/aloeR (Middlebury, opencv-doc) is a rectified pair: the epipolar curve of an ideal
  // parallel head is the image row. The matches must agree with the ground-truth disparity
  // (aloeGT.png, disparity in pixels of the left image).
  const cv::Mat l = cv::imread(kSamples + "aloeL.jpg", cv::IMREAD_GRAYSCALE);
  const cv::Mat r = cv::imread(kSamples + "aloeR.jpg", cv::IMREAD_GRAYSCALE);
  const cv::Mat gt = cv::imread(kSamples + "aloeGT.png", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(l.empty() || r.empty() || gt.empty()) << "install opencv-doc (scripts/setup)";
  ASSERT_EQ(gt.size(), l.size());
  HeadModel head;
  head.left.width_px = head.right.width_px = l.cols;
  head.left.height_px = head.right.height_px = l.rows;
  head.left.cx_px = head.right.cx_px = l.cols / 2.0;
  head.left.cy_px = head.right.cy_px = l.rows / 2.0;
  head.left.fx_px = head.left.fy_px = head.right.fx_px = head.right.fy_px = 600.0;
  PatchOptions opts;
  opts.min_depth_m = 0.4;  // disparities up to 600 * 0.18 / 0.4 = 270 px
  const auto candidates = find_best_patches(l, central_region(l.size(), 0.6), 30);
  int tried = 0;
  int good = 0;
  for (const auto& c : candidates) {
    const int d =
        gt.at<std::uint8_t>(static_cast<int>(c.centre_px.y()), static_cast<int>(c.centre_px.x()));
    if (d == 0) continue;  // unknown disparity
    ++tried;
    const cv::Mat patch = extract_patch(l, c.centre_px, 15);
    const PatchMatch m = search_epipolar(r, patch, head, {}, c.centre_px, opts);
    if (m.ok() && std::abs((c.centre_px.x() - m.position_px.x()) - d) <= 2.0 &&
        std::abs(c.centre_px.y() - m.position_px.y()) <= 1.0) {
      ++good;
    }
  }
  ASSERT_GE(tried, 15);
  EXPECT_GE(good, tried * 7 / 10) << good << " of " << tried;
}

}  // namespace
}  // namespace vergence::vision
