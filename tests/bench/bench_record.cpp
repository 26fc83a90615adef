// What recording costs: the writer's throughput for a stereo pair of 640×480 frames per step
// (two sensor_msgs/Image through the TopicWriter: CDR, chunking, compression, the file), in
// bytes of pixels per second. The frames are real camera images (OpenCV's sample chessboard
// pairs, grey, and the Aloe pair, colour), five different pairs in turn, so that the
// compressor sees a sensor's texture and noise rather than a synthetic pattern that compresses
// to nothing. Issue 18 asks for at least 150 MB/s with zstd on one core.
//
// Arguments: encoding (0 mono8, 1 rgb8), compression (0 none, 1 zstd, 2 lz4), zstd level, and
// whether every chunk is fdatasync'ed (the default of the writer; the disk's speed then shows).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "vergence/record/topic_writer.hpp"
#include "vergence/record/writer.hpp"

namespace {

namespace record = vergence::record;
namespace topics = vergence::topics;

const std::string kData = "/usr/share/doc/opencv-doc/examples/data/";

topics::Image image_of(const cv::Mat& m, const std::string& encoding, const std::string& frame) {
  topics::Image image;
  image.header.frame_id = frame;
  image.height = static_cast<std::uint32_t>(m.rows);
  image.width = static_cast<std::uint32_t>(m.cols);
  image.encoding = encoding;
  image.step = static_cast<std::uint32_t>(m.step[0]);
  image.data = topics::SharedBytes::copy_of(m.data, m.total() * m.elemSize());
  return image;
}

// Five stereo pairs, 640×480, in the encoding asked for.
std::vector<std::pair<topics::Image, topics::Image>> stereo_pairs(bool rgb) {
  std::vector<std::pair<topics::Image, topics::Image>> pairs;
  const auto load = [&](const std::string& name, int shift) {
    cv::Mat m = cv::imread(kData + name, rgb ? cv::IMREAD_COLOR : cv::IMREAD_GRAYSCALE);
    if (m.empty()) return m;
    cv::resize(m, m, cv::Size{640 + 8 * shift, 480 + 6 * shift});
    m = m(cv::Rect{4 * shift, 3 * shift, 640, 480}).clone();  // a different view each time
    if (rgb) cv::cvtColor(m, m, cv::COLOR_BGR2RGB);
    return m;
  };
  for (int i = 0; i < 5; ++i) {
    const cv::Mat left =
        rgb ? load("aloeL.jpg", i) : load("left0" + std::to_string(i + 1) + ".jpg", 0);
    const cv::Mat right =
        rgb ? load("aloeR.jpg", i) : load("right0" + std::to_string(i + 1) + ".jpg", 0);
    if (left.empty() || right.empty()) return {};
    const std::string encoding = rgb ? "rgb8" : "mono8";
    pairs.emplace_back(image_of(left, encoding, "left_camera_optical_frame"),
                       image_of(right, encoding, "right_camera_optical_frame"));
  }
  return pairs;
}

void BM_WriteStereo(benchmark::State& state) {
  const bool rgb = state.range(0) == 1;
  const auto pairs = stereo_pairs(rgb);
  if (pairs.empty()) {
    state.SkipWithError("the OpenCV sample images (opencv-doc) are missing");
    return;
  }
  record::WriterOptions options;
  options.compression = static_cast<record::Compression>(state.range(1));
  options.zstd_level = static_cast<int>(state.range(2));
  options.sync_every_chunk = state.range(3) != 0;
  const auto path = std::filesystem::temp_directory_path() / "bench_record.mcap";
  std::uint64_t bytes = 0;
  std::uint64_t file_bytes = 0;
  {
    record::Writer writer{path, options};
    record::TopicWriter topics{writer};
    std::uint64_t t_ns = 0;
    std::size_t k = 0;
    for (auto _ : state) {
      const auto& [left, right] = pairs[k++ % pairs.size()];
      topics.write("/camera/left/image_raw", left, t_ns);
      topics.write("/camera/right/image_raw", right, t_ns);
      t_ns += 33'333'333;
      bytes += left.data.size + right.data.size;
    }
    writer.close();
    file_bytes = std::filesystem::file_size(path);
  }
  std::filesystem::remove(path);
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
  state.counters["ratio"] = static_cast<double>(bytes) / static_cast<double>(file_bytes);
}

}  // namespace

// mono8 and rgb8; none, zstd at levels -5, -3, -1, 1, 3, lz4; without a sync per chunk (the
// CPU's cost) and, for the default settings, with it (the disk's).
BENCHMARK(BM_WriteStereo)
    ->ArgNames({"rgb", "compression", "level", "sync"})
    ->Args({0, 0, 0, 0})
    ->Args({0, 1, -5, 0})
    ->Args({0, 1, -3, 0})
    ->Args({0, 1, -1, 0})
    ->Args({0, 1, 1, 0})
    ->Args({0, 1, 3, 0})
    ->Args({0, 2, 0, 0})
    ->Args({1, 0, 0, 0})
    ->Args({1, 1, -3, 0})
    ->Args({1, 1, -1, 0})
    ->Args({1, 1, 1, 0})
    ->Args({1, 1, 3, 0})
    ->Args({1, 2, 0, 0})
    ->Args({0, 1, 1, 1})
    ->Args({1, 1, 1, 1})
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
