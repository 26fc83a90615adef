// The recorder sink (recorder.hpp).
#include "vergence/record/recorder.hpp"

namespace vergence::record {

Recorder::Recorder(const std::filesystem::path& path, WriterOptions options)
    : writer_(path, std::move(options)), topics_(writer_) {}

std::string Recorder::name() const {
  return "recorder (" + writer_.path().string() + ")";
}

void Recorder::receive(const topics::Message& message) {
  const std::lock_guard lock{mutex_};
  topics_.write(message, time_ns(message.stamp));
}

void Recorder::set_channel_metadata(std::string_view topic, Metadata metadata) {
  const std::lock_guard lock{mutex_};
  topics_.set_channel_metadata(topic, std::move(metadata));
}

void Recorder::add_metadata(const std::string& name, const Metadata& metadata) {
  const std::lock_guard lock{mutex_};
  writer_.add_metadata(name, metadata);
}

void Recorder::close() {
  const std::lock_guard lock{mutex_};
  writer_.close();
  complete_ = true;
}

bool Recorder::complete() const {
  const std::lock_guard lock{mutex_};
  return complete_;
}

std::uint64_t Recorder::messages() const {
  const std::lock_guard lock{mutex_};
  return writer_.statistics().message_count;
}

}  // namespace vergence::record
