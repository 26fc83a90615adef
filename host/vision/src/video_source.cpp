#include "vergence/vision/video_source.hpp"

#include "vergence/vision/error.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cctype>

namespace vergence::vision {

namespace {

bool open_capture(cv::VideoCapture& cap, const std::string& uri) {
  const bool numeric =
      !uri.empty() && uri.size() < 4 &&
      std::all_of(uri.begin(), uri.end(), [](char c) { return std::isdigit(c) != 0; });
  try {
    return numeric ? cap.open(std::stoi(uri)) : cap.open(uri);
  } catch (const cv::Exception&) {
    return false;
  }
}

cv::Mat to_gray(const cv::Mat& frame) {
  if (frame.channels() == 1) return frame;
  cv::Mat g;
  cv::cvtColor(frame, g, frame.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return g;
}

}  // namespace

VideoCaptureSource::VideoCaptureSource(std::string left_uri, std::string right_uri,
                                       FrameStamper stamper)
    : left_uri_(std::move(left_uri)),
      right_uri_(std::move(right_uri)),
      stamper_(std::move(stamper)) {
  if (!open_capture(left_, left_uri_)) {
    throw VisionError("camera '" + left_uri_ + "': cannot open (expected a V4L2 device, " +
                      "an image sequence such as left%02d.jpg, or a video file)");
  }
  if (!open_capture(right_, right_uri_)) {
    throw VisionError("camera '" + right_uri_ + "': cannot open (expected a V4L2 device, " +
                      "an image sequence such as right%02d.jpg, or a video file)");
  }
}

std::optional<StereoFrame> VideoCaptureSource::next() {
  // grab() both first, then retrieve(), so that two live cameras expose as close together as
  // the driver allows.
  const bool gl = left_.grab();
  const bool gr = right_.grab();
  if (!gl && !gr) return std::nullopt;
  if (gl != gr) {
    throw VisionError("stereo source " + describe() + ": one camera ended at frame " +
                      std::to_string(frame_index_) + " and the other did not");
  }
  cv::Mat l;
  cv::Mat r;
  if (!left_.retrieve(l) || l.empty()) {
    throw VisionError("camera '" + left_uri_ + "': cannot decode frame " +
                      std::to_string(frame_index_));
  }
  if (!right_.retrieve(r) || r.empty()) {
    throw VisionError("camera '" + right_uri_ + "': cannot decode frame " +
                      std::to_string(frame_index_));
  }
  StereoFrame f;
  f.left = to_gray(l);
  f.right = to_gray(r);
  if (f.left.depth() != CV_8U || f.right.depth() != CV_8U) {
    throw VisionError("stereo source " + describe() + ": frames are not 8-bit");
  }
  f.time_s = left_.get(cv::CAP_PROP_POS_MSEC) / 1000.0;
  ++frame_index_;
  if (stamper_) stamper_(f);
  return f;
}

std::string VideoCaptureSource::describe() const {
  return "VideoCapture(" + left_uri_ + ", " + right_uri_ + ")";
}

}  // namespace vergence::vision
