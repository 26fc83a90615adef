// `vergence head ...` end to end on the host: the vergence executable against fake_head over a
// pty, and the decoders on captures written here.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "headlink/can.hpp"
#include "headlink/stream.hpp"
#include "shell.hpp"
#include "vergence/record/topic_writer.hpp"
#include "vergence/record/writer.hpp"
#include "vergence/topics/names.hpp"

#ifndef VERGENCE_EXE
#error "VERGENCE_EXE (path of the vergence executable) must be defined"
#endif
#ifndef FAKE_HEAD_EXE
#error "FAKE_HEAD_EXE must be defined"
#endif

namespace {

using vergence::test::Output;
using vergence::test::run;

// fake_head serving on a pty for the duration of a test (started and stopped by its pid).
class FakeHead {
 public:
  FakeHead() {
    int fds[2];
    if (pipe(fds) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      dup2(fds[1], STDOUT_FILENO);
      close(fds[0]);
      close(fds[1]);
      execl(FAKE_HEAD_EXE, FAKE_HEAD_EXE, "--pty", static_cast<char*>(nullptr));
      _exit(127);
    }
    close(fds[1]);
    out_ = fdopen(fds[0], "r");
    std::array<char, 256> line{};
    if (out_ != nullptr && std::fgets(line.data(), line.size(), out_) != nullptr) {
      const std::string text = line.data();
      if (text.rfind("ready ", 0) == 0) path_ = text.substr(6, text.find('\n') - 6);
    }
  }
  ~FakeHead() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      waitpid(pid_, nullptr, 0);
    }
    if (out_ != nullptr) std::fclose(out_);
  }
  const std::string& path() const { return path_; }

 private:
  pid_t pid_ = -1;
  FILE* out_ = nullptr;
  std::string path_;
};

const std::string kVergence = VERGENCE_EXE;

TEST(HeadCli, StatusMoveSaccadeStopOverAPty) {
  FakeHead head;
  ASSERT_FALSE(head.path().empty());
  const std::string link = " --serial " + head.path();
  auto status = run(kVergence + " head status" + link);
  ASSERT_EQ(status.status, 0) << status.text;
  EXPECT_NE(status.text.find("firmware 1.2.3"), std::string::npos) << status.text;
  EXPECT_NE(status.text.find("mode operational"), std::string::npos) << status.text;
  EXPECT_NE(status.text.find("pan"), std::string::npos) << status.text;
  // The fake node accepts motions but its axes never move: the motion commands wait for the
  // outcome and say so, exit 3 (head_motion_test.cpp drives the firmware core, which moves).
  auto move = run(kVergence + " head move pan 0.25" + link);
  EXPECT_EQ(move.status, 3) << move.text;
  EXPECT_NE(move.text.find("pan target 0.250000: NOT REACHED"), std::string::npos) << move.text;
  auto saccade = run(kVergence + " head saccade --pan 0.1 --vergence-left 0.05" + link);
  EXPECT_EQ(saccade.status, 3) << saccade.text;
  EXPECT_NE(saccade.text.find("123.5 ms"), std::string::npos) << saccade.text;
  EXPECT_NE(saccade.text.find("NOT REACHED"), std::string::npos) << saccade.text;
  EXPECT_EQ(run(kVergence + " head stop" + link).status, 0);
  EXPECT_EQ(run(kVergence + " head home pan elevation" + link).status, 0);
  auto bad_axis = run(kVergence + " head move tilt 1" + link);
  EXPECT_NE(bad_axis.status, 0);
  EXPECT_NE(bad_axis.text.find("unknown axis 'tilt'"), std::string::npos) << bad_axis.text;
}

TEST(HeadCli, MonitorJsonStreamsLines) {
  FakeHead head;
  ASSERT_FALSE(head.path().empty());
  auto out = run(kVergence + " head monitor --json --duration 0.5 --serial " + head.path());
  ASSERT_EQ(out.status, 0) << out.text;
  EXPECT_NE(out.text.find("{\"fields\":"), std::string::npos) << out.text;
  EXPECT_NE(out.text.find("\"message\":\"AxisStates\""), std::string::npos) << out.text;
}

TEST(HeadCli, ParamsDumpSetAndLoad) {
  FakeHead head;
  ASSERT_FALSE(head.path().empty());
  const std::string link = " --serial " + head.path();
  const std::string file = std::string{VERGENCE_BINARY_DIR} + "/head_params_test.yaml";
  ASSERT_EQ(run(kVergence + " head params dump --max-id 8 " + file + link).status, 0);
  std::ifstream in{file};
  const std::string yaml{std::istreambuf_iterator<char>{in}, {}};
  EXPECT_NE(yaml.find("headlink_params: 1"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("2: {type: int32, value: 100}"), std::string::npos) << yaml;
  auto set = run(kVergence + " head params set 2 77" + link);
  EXPECT_EQ(set.status, 0) << set.text;
  EXPECT_NE(set.text.find("2 int32 77"), std::string::npos) << set.text;
  auto bad = run(kVergence + " head params set 2 seven" + link);
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.text.find("not a valid int32"), std::string::npos) << bad.text;
  ASSERT_EQ(run(kVergence + " head params load " + file + link).status, 0);
  auto get = run(kVergence + " head params get 2" + link);
  EXPECT_NE(get.text.find("2 int32 100"), std::string::npos) << get.text;  // restored by load
  std::ofstream{file} << "headlink_params: 1\nparams:\n  2: {type: int32, value: 3000000000}\n";
  auto invalid = run(kVergence + " head params load " + file + link);
  EXPECT_NE(invalid.status, 0);
  EXPECT_NE(invalid.text.find("params.2"), std::string::npos) << invalid.text;
}

TEST(HeadCli, MissingNodeTimesOutWithAHint) {
  FakeHead head;
  ASSERT_FALSE(head.path().empty());
  auto out = run(kVergence + " head status --node 42 --timeout 0.3 --serial " + head.path());
  EXPECT_EQ(out.status, 3) << out.text;
  EXPECT_NE(out.text.find("no Hello from head controller node 42"), std::string::npos) << out.text;
}

TEST(HeadCli, DecodesACandumpLog) {
  const std::string file = std::string{VERGENCE_BINARY_DIR} + "/head_decode_test.log";
  {
    std::ofstream log{file};
    headlink::can::TransferIds ids;
    headlink::AxisStates states;
    states.seq = 9;
    states.position[1] = -1234;
    double t = 1702569600.0;
    // An AxisStates on classic CAN (8 frames) and a Hello on FD, as candump -L prints them.
    for (std::size_t mtu : {std::size_t{8}, std::size_t{64}}) {
      const auto emit = [&](const headlink::can::Frame& f) {
        char head[48];
        std::snprintf(head, sizeof head, "(%.6f) vcan0 %08X%s", t += 0.0001, f.id,
                      f.fd ? "##1" : "#");
        log << head;
        for (std::size_t i = 0; i < f.size; ++i) {
          char b[3];
          std::snprintf(b, sizeof b, "%02X", f.data[i]);
          log << b;
        }
        log << "\n";
      };
      if (mtu == 8) {
        (void)headlink::can::send_message(states, 10, 1, ids, mtu, emit);
      } else {
        (void)headlink::can::send_message(headlink::Hello{}, 10, 1, ids, mtu, emit);
      }
    }
    log << "(1702569601.000000) vcan0 123#00\n";  // a standard-id frame of another protocol
  }
  auto out = run(kVergence + " head decode " + file);
  ASSERT_EQ(out.status, 0) << out.text;
  EXPECT_NE(out.text.find("10->1 AxisStates"), std::string::npos) << out.text;
  EXPECT_NE(out.text.find("seq=9"), std::string::npos) << out.text;
  EXPECT_NE(out.text.find("-1234"), std::string::npos) << out.text;
  EXPECT_NE(out.text.find("10->1 Hello"), std::string::npos) << out.text;
  EXPECT_NE(out.text.find("2 messages"), std::string::npos) << out.text;
  auto json = run(kVergence + " head decode --json " + file);
  EXPECT_NE(json.text.find("\"message\":\"Hello\""), std::string::npos) << json.text;

  std::ofstream{file} << "this is not a log\n";
  auto bad = run(kVergence + " head decode " + file);
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.text.find("line 1"), std::string::npos) << bad.text;
}

TEST(HeadCli, DecodesAStreamCapture) {
  const std::string file = std::string{VERGENCE_BINARY_DIR} + "/head_decode_test.bin";
  {
    std::ofstream out{file, std::ios::binary};
    std::array<std::uint8_t, headlink::stream::kMaxEncodedBytes> buf{};
    const auto a = headlink::stream::encode_message(headlink::Heartbeat{41}, 1, 10, buf);
    out.write(reinterpret_cast<const char*>(buf.data()), static_cast<std::streamsize>(a.value));
    out << "garbage";
    out.put('\0');
    const auto b = headlink::stream::encode_message(headlink::QuickStop{5, 3}, 1, 10, buf);
    out.write(reinterpret_cast<const char*>(buf.data()), static_cast<std::streamsize>(b.value));
  }
  auto out = run(kVergence + " head decode --stream " + file);
  ASSERT_EQ(out.status, 0) << out.text;
  EXPECT_NE(out.text.find("1->10 Heartbeat seq=41"), std::string::npos) << out.text;
  EXPECT_NE(out.text.find("1->10 QuickStop axis_mask=3 tag=5"), std::string::npos) << out.text;
  EXPECT_NE(out.text.find("1 framing errors"), std::string::npos) << out.text;
}

// A recording of `n` Heartbeats the host sent over a serial line, one of them (the 4th) with a
// flipped bit, in chunks small enough that a cut file keeps some.
std::string write_frames_recording(const std::string& name, int n) {
  namespace record = vergence::record;
  namespace topics = vergence::topics;
  const std::string file = std::string{VERGENCE_BINARY_DIR} + "/" + name;
  record::WriterOptions options;
  options.chunk_size = 256;
  record::Writer w{file, options};
  record::TopicWriter t{w};
  t.set_channel_metadata(topics::topic::kHeadlinkFrames, {{"schema_hash", "0x00000000"}});
  for (int i = 0; i < n; ++i) {
    headlink::Heartbeat hb;
    hb.seq = static_cast<std::uint32_t>(i);
    std::array<std::uint8_t, headlink::stream::kMaxEncodedBytes> out{};
    const auto size = headlink::stream::encode_message(hb, 1, 10, out);
    topics::HeadlinkFrame f;
    f.header.stamp = topics::Time::from_seconds(0.05 * i);
    f.transport = topics::HeadlinkFrame::kSerial;
    f.data.assign(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(size.value));
    if (i == 3) f.data[2] ^= 0x10;
    t.write(topics::topic::kHeadlinkFrames, f, record::time_ns(f.header.stamp));
  }
  t.write(topics::topic::kJointStates, topics::JointState{}, 1);
  w.close();
  return file;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1))
    ++n;
  return n;
}

// Known by its magic, whatever its name; every frame's message with its time and direction;
// the corrupt frame counted as a framing error, as in a capture; and the catalogue it was
// recorded with is not this build's, which is said.
TEST(HeadCli, DecodesARecordingKnownByItsMagicBytes) {
  const std::string file = write_frames_recording("head_decode_recording.log", 20);
  const Output out = run(kVergence + " head decode " + file);
  ASSERT_EQ(out.status, 0) << out.text;
  EXPECT_EQ(count(out.text, " tx 1->10 Heartbeat seq="), 19U) << out.text;
  EXPECT_NE(out.text.find("(0.100000) tx 1->10 Heartbeat seq=2"), std::string::npos) << out.text;
  EXPECT_NE(out.text.find("decode: 19 messages from 20 recorded frames, 1 framing errors"),
            std::string::npos)
      << out.text;
  EXPECT_NE(out.text.find("recorded with headlink catalogue 0x00000000"), std::string::npos)
      << out.text;
}

TEST(HeadCli, DecodeOfARecordingWithoutTheFramesChannelNamesTheFileAndTheChannel) {
  const std::string file = std::string{VERGENCE_BINARY_DIR} + "/head_decode_no_frames.mcap";
  {
    vergence::record::Writer w{file};
    vergence::record::TopicWriter t{w};
    t.write("/joint_states", vergence::topics::JointState{}, 1);
    w.close();
  }
  const Output out = run(kVergence + " head decode " + file);
  EXPECT_EQ(out.status, 2) << out.text;
  EXPECT_NE(out.text.find(file + " has no /headlink/frames channel"), std::string::npos)
      << out.text;
  EXPECT_NE(out.text.find("its channels: /joint_states"), std::string::npos) << out.text;
}

// A recording cut short (the monitor lost its power): what its complete chunks hold, and how much
// was lost; cut inside its header: refused naming the file.
TEST(HeadCli, DecodeOfATruncatedRecordingKeepsItsCompleteChunks) {
  const std::string file = write_frames_recording("head_decode_cut.mcap", 60);
  const auto size = std::filesystem::file_size(file);
  std::filesystem::resize_file(file, size / 2);
  const Output out = run(kVergence + " head decode " + file);
  ASSERT_EQ(out.status, 0) << out.text;
  EXPECT_NE(out.text.find("truncated at offset"), std::string::npos) << out.text;
  const std::size_t kept = count(out.text, " Heartbeat seq=");
  EXPECT_GT(kept, 5U) << out.text;
  EXPECT_LT(kept, 59U) << out.text;
  std::filesystem::resize_file(file, 12);
  const Output none = run(kVergence + " head decode " + file);
  EXPECT_EQ(none.status, 2) << none.text;
  EXPECT_NE(none.text.find(file), std::string::npos) << none.text;
}

}  // namespace
