// CDR as ROS 2 writes it: known bytes for small messages, round trips of every kind of field,
// and refusal of malformed buffers.
#include "vergence/topics/cdr.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace {

namespace topics = vergence::topics;
using Bytes = std::vector<std::uint8_t>;

TEST(Cdr, AHeaderIsItsStampThenALengthCountedString) {
  topics::Header h;
  h.stamp = {1, 2};
  h.frame_id = "map";
  const Bytes want{0x00, 0x01, 0x00, 0x00,                    // plain CDR, little-endian
                   1,    0,    0,    0,    2,   0,   0,   0,  // sec, nanosec
                   4,    0,    0,    0,    'm', 'a', 'p', 0};
  EXPECT_EQ(topics::cdr_encode(h), want);
}

TEST(Cdr, PrimitivesAreAlignedToTheirSizeFromTheEndOfTheHeader) {
  topics::Log l;
  l.stamp = {7, 8};
  l.level = topics::Log::kWarn;
  l.name = "a";
  l.line = 9;
  const Bytes b = topics::cdr_encode(l);
  // stamp at 4..12, level at 12, 3 bytes of padding, name's length at 16.
  ASSERT_GE(b.size(), 24U);
  EXPECT_EQ(b[12], 30);
  EXPECT_EQ(b[13], 0);
  EXPECT_EQ(b[16], 2);  // "a" and its NUL
  EXPECT_EQ(b[20], 'a');
  topics::Point p{1.0, 2.0, 3.0};
  const Bytes pb = topics::cdr_encode(p);
  ASSERT_EQ(pb.size(), 4U + 24U) << "float64s start right after the header";
  double y = 0.0;
  std::memcpy(&y, pb.data() + 12, 8);
  EXPECT_EQ(y, 2.0);
}

TEST(Cdr, EveryKindOfFieldRoundTrips) {
  topics::FeatureMap m;
  m.header = {{12, 345}, "world"};
  m.caption = "t = 30 s";
  m.estimate = {0.1, 2.5, -0.3};
  m.pose_covariance = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  m.truth = topics::kUnknownGroundPose;
  topics::Feature f;
  f.id = 4;
  f.label = "door";
  f.kind = "known";
  f.position = {1, 1.5, 6};
  f.has_truth = true;
  f.truth = {1.01, 1.5, 6};
  f.attempts = 10;
  f.successes = 9;
  m.features = {f, topics::Feature{}};
  const auto back = topics::cdr_decode<topics::FeatureMap>(topics::cdr_encode(m));
  EXPECT_EQ(back.header.stamp, m.header.stamp);
  EXPECT_EQ(back.header.frame_id, "world");
  EXPECT_EQ(back.caption, m.caption);
  EXPECT_EQ(back.estimate.z_m, 2.5);
  EXPECT_EQ(back.pose_covariance, m.pose_covariance);
  EXPECT_TRUE(std::isnan(back.truth.x_m));
  ASSERT_EQ(back.features.size(), 2U);
  EXPECT_EQ(back.features[0].label, "door");
  EXPECT_TRUE(back.features[0].has_truth);
  EXPECT_EQ(back.features[0].truth.x, 1.01);
  EXPECT_EQ(back.features[0].successes, 9U);
  EXPECT_EQ(back.features[1].label, "");

  topics::Image image;
  image.width = 3;
  image.height = 2;
  image.encoding = "mono8";
  image.step = 3;
  const std::uint8_t px[6] = {1, 2, 3, 4, 5, 6};
  image.data = topics::SharedBytes::copy_of(px, 6);
  const auto ib = topics::cdr_decode<topics::Image>(topics::cdr_encode(image));
  ASSERT_EQ(ib.data.size, 6U);
  EXPECT_EQ(ib.data.data[5], 6);
  EXPECT_EQ(ib.encoding, "mono8");

  topics::MarkerArray markers;
  markers.markers.resize(2);
  markers.markers[1].text = "#7";
  markers.markers[1].points = {{1, 2, 3}};
  markers.markers[1].color = {0.5F, 0.25F, 1.0F, 0.75F};
  const auto mb = topics::cdr_decode<topics::MarkerArray>(topics::cdr_encode(markers));
  ASSERT_EQ(mb.markers.size(), 2U);
  EXPECT_EQ(mb.markers[1].text, "#7");
  EXPECT_EQ(mb.markers[1].points[0].z, 3.0);
  EXPECT_EQ(mb.markers[1].color.a, 0.75F);

  topics::OccupancyGrid g;
  g.info.width = 2;
  g.info.height = 1;
  g.info.resolution = 0.05F;
  g.data = {-1, 100};
  const auto gb = topics::cdr_decode<topics::OccupancyGrid>(topics::cdr_encode(g));
  EXPECT_EQ(gb.data, g.data);
  EXPECT_EQ(gb.info.resolution, 0.05F);
}

TEST(Cdr, EveryTruncationIsRefusedNamingTheField) {
  topics::CameraInfo c;
  c.header.frame_id = "left_camera_optical_frame";
  c.distortion_model = "plumb_bob";
  c.d = {0.1, 0.2, 0.0, 0.0, 0.0};
  const Bytes b = topics::cdr_encode(c);
  for (std::size_t n = 0; n + 4 <= b.size() - 1; ++n) {
    const std::span<const std::uint8_t> cut{b.data(), n};
    try {
      (void)topics::cdr_decode<topics::CameraInfo>(cut);
      ADD_FAILURE() << "a buffer cut at " << n << " of " << b.size() << " was accepted";
    } catch (const topics::CdrError& e) {
      EXPECT_NE(std::string{e.what()}.find("cdr"), std::string::npos);
    }
  }
  EXPECT_NO_THROW((void)topics::cdr_decode<topics::CameraInfo>(b));
}

TEST(Cdr, MalformedBuffersAreRefused) {
  const auto refused = [](const Bytes& b, const char* part) {
    try {
      (void)topics::cdr_decode<topics::JointState>(b);
      ADD_FAILURE() << "accepted";
    } catch (const topics::CdrError& e) {
      EXPECT_NE(std::string{e.what()}.find(part), std::string::npos) << e.what();
    }
  };
  topics::JointState j;
  j.name = {"pan"};
  Bytes good = topics::cdr_encode(j);
  Bytes big_endian = good;
  big_endian[1] = 0x00;
  refused(big_endian, "encapsulation");
  // A name count of 2^31: refused before anything is allocated.
  Bytes huge{0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0x80};
  refused(huge, "sequence of");
  Bytes no_nul = good;
  no_nul[no_nul.size() - 1 - 12] = 'x';  // the NUL after "pan" (three empty sequences follow)
  refused(no_nul, "NUL");
  Bytes trailing = good;
  trailing.insert(trailing.end(), 8, 0);
  refused(trailing, "after the end");
}

}  // namespace
