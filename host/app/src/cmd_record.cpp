// `vergence record info FILE`: what a recording holds (docs/recording.md) — like `mcap info`:
// its channels with their types, message counts and rates, its duration, its chunks'
// compression and size, and, for a file that was cut short, what was recovered and what lost.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include "vergence/app/command.hpp"
#include "vergence/record/error.hpp"
#include "vergence/record/reader.hpp"

namespace {

using vergence::app::CommandError;
namespace record = vergence::record;

struct InfoArgs {
  std::string file;
  bool json = false;
};

std::string bytes_text(double b) {
  char s[32];
  if (b >= 1024.0 * 1024.0 * 1024.0)
    std::snprintf(s, sizeof s, "%.2f GiB", b / (1024.0 * 1024.0 * 1024.0));
  else if (b >= 1024.0 * 1024.0)
    std::snprintf(s, sizeof s, "%.1f MiB", b / (1024.0 * 1024.0));
  else if (b >= 1024.0)
    std::snprintf(s, sizeof s, "%.1f KiB", b / 1024.0);
  else
    std::snprintf(s, sizeof s, "%.0f B", b);
  return s;
}

void record_info(const InfoArgs& a) {
  std::unique_ptr<record::Reader> reader;
  try {
    reader = std::make_unique<record::Reader>(a.file);
  } catch (const record::RecordError& e) {
    throw vergence::app::usage_error(e.what());
  }
  const record::Reader& r = *reader;
  const record::Recovery& rec = r.recovery();
  const record::Statistics stats = r.statistics().value_or(record::Statistics{});
  const double duration_s =
      stats.message_count > 0
          ? static_cast<double>(stats.message_end_time_ns - stats.message_start_time_ns) * 1e-9
          : 0.0;
  std::map<std::string, std::uint64_t> compressed, uncompressed, chunks;
  for (const record::ChunkIndex& c : r.chunk_indexes()) {
    const std::string name = c.compression.empty() ? "none" : c.compression;
    compressed[name] += c.compressed_size;
    uncompressed[name] += c.uncompressed_size;
    ++chunks[name];
  }
  std::error_code ec;
  const auto size = std::filesystem::file_size(a.file, ec);

  nlohmann::ordered_json j;
  j["file"] = a.file;
  j["size_bytes"] = ec ? 0 : size;
  j["profile"] = r.profile();
  j["library"] = r.library();
  j["indexed"] = rec.indexed;
  j["truncated"] = rec.truncated;
  if (!rec.indexed) j["recovery"] = rec.summary;
  j["messages"] = stats.message_count;
  j["start_s"] = static_cast<double>(stats.message_start_time_ns) * 1e-9;
  j["end_s"] = static_cast<double>(stats.message_end_time_ns) * 1e-9;
  j["duration_s"] = duration_s;
  nlohmann::ordered_json comp = nlohmann::ordered_json::object();
  for (const auto& [name, n] : chunks)
    comp[name] = {{"chunks", n},
                  {"compressed_bytes", compressed[name]},
                  {"uncompressed_bytes", uncompressed[name]}};
  j["compression"] = comp;
  nlohmann::ordered_json channels = nlohmann::ordered_json::array();
  for (const auto& [id, ch] : r.channels()) {
    const auto s = r.schemas().find(ch.schema_id);
    const auto n = stats.channel_message_counts.find(id);
    const std::uint64_t count = n == stats.channel_message_counts.end() ? 0 : n->second;
    channels.push_back(
        {{"id", id},
         {"topic", ch.topic},
         {"type", s == r.schemas().end() ? "" : s->second.name},
         {"encoding", ch.message_encoding},
         {"messages", count},
         {"rate_hz", duration_s > 0 ? static_cast<double>(count) / duration_s : 0.0}});
  }
  j["channels"] = channels;
  if (a.json) {
    std::printf("%s\n", j.dump(1).c_str());
    return;
  }
  std::printf("file:        %s (%s)\n", a.file.c_str(),
              bytes_text(static_cast<double>(size)).c_str());
  std::printf("profile:     %s, written by %s\n", r.profile().c_str(), r.library().c_str());
  if (!rec.indexed) std::printf("recovered:   %s\n", rec.summary.c_str());
  std::printf("messages:    %llu\n", static_cast<unsigned long long>(stats.message_count));
  std::printf("duration:    %.3f s (%.3f s to %.3f s)\n", duration_s,
              static_cast<double>(stats.message_start_time_ns) * 1e-9,
              static_cast<double>(stats.message_end_time_ns) * 1e-9);
  for (const auto& [name, n] : chunks) {
    const double ratio = compressed[name] > 0 ? static_cast<double>(uncompressed[name]) /
                                                    static_cast<double>(compressed[name])
                                              : 0.0;
    std::printf("compression: %s: %llu chunks, %s of %s (%.2fx)\n", name.c_str(),
                static_cast<unsigned long long>(n),
                bytes_text(static_cast<double>(compressed[name])).c_str(),
                bytes_text(static_cast<double>(uncompressed[name])).c_str(), ratio);
  }
  std::printf("channels:\n");
  for (const auto& c : channels)
    std::printf("  (%u) %-28s %8llu msgs (%7.2f Hz) : %s [%s]\n", c["id"].get<unsigned>(),
                c["topic"].get<std::string>().c_str(),
                static_cast<unsigned long long>(c["messages"].get<std::uint64_t>()),
                c["rate_hz"].get<double>(), c["type"].get<std::string>().c_str(),
                c["encoding"].get<std::string>().c_str());
}

const vergence::app::CommandRegistration reg{
    "record", [](CLI::App& top) {
      auto* c = top.add_subcommand("record",
                                   "Recordings (MCAP files, docs/recording.md): what one holds");
      c->require_subcommand(1);
      auto args = std::make_shared<InfoArgs>();
      auto* info = c->add_subcommand(
          "info",
          "Channels, types, message counts and rates, duration, compression and size of a "
          "recording; for a file that was cut short (the robot lost power), what was recovered");
      info->add_option("FILE", args->file, "the recording (.mcap)")->required();
      info->add_flag("--json", args->json, "print one JSON object");
      info->callback([args] { record_info(*args); });
    }};

}  // namespace
