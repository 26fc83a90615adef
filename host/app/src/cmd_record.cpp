// `vergence record info FILE`: what a recording holds (docs/recording.md) — like `mcap info`:
// its channels with their types, message counts and rates, its duration, its chunks'
// compression and size, and, for a file that was cut short, what was recovered and what lost.
// `vergence record export FILE --topic T --out PATH`: one topic in the format its tools read —
// poses as a TUM trajectory, images as a PNG sequence, a grid as map_server PGM + YAML, joint
// states as CSV.
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vergence/app/command.hpp"
#include "vergence/coop/vehicle_topics.hpp"
#include "vergence/record/error.hpp"
#include "vergence/record/reader.hpp"
#include "vergence/record/stream_reader.hpp"
#include "vergence/robot/robot_front_end.hpp"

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

struct ExportArgs {
  std::string file;
  std::string topic;
  std::string out;
};

namespace topics = vergence::topics;

void write_tum_line(std::ofstream& f, const topics::Time& t, const topics::Pose& p) {
  char line[256];
  std::snprintf(line, sizeof line, "%.9f %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", t.seconds(),
                p.position.x, p.position.y, p.position.z, p.orientation.x, p.orientation.y,
                p.orientation.z, p.orientation.w);
  f << line;
}

void record_export(const ExportArgs& a) {
  std::unique_ptr<record::Reader> reader;
  try {
    reader = std::make_unique<record::Reader>(a.file);
  } catch (const record::RecordError& e) {
    throw vergence::app::usage_error(e.what());
  }
  std::string type;
  for (const auto& [id, ch] : reader->channels())
    if (ch.topic == a.topic)
      if (const auto s = reader->schemas().find(ch.schema_id); s != reader->schemas().end())
        type = s->second.name;
  if (type.empty()) throw vergence::app::usage_error(a.file + ": no topic '" + a.topic + "'");
  const std::filesystem::path out{a.out};
  std::ofstream text;
  std::size_t n = 0;
  std::optional<topics::OccupancyGrid> last_grid;
  std::vector<std::string> joint_names;
  const auto open_text = [&](const std::string& header) {
    if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
    text.open(out);
    if (!text) throw vergence::app::job_error(out.string() + ": cannot write");
    text << header;
  };
  if (type == topics::PoseWithCovarianceStamped::kRosType || type == topics::Odometry::kRosType) {
    open_text("# timestamp x y z qx qy qz qw\n");
  } else if (type == topics::Image::kRosType) {
    std::error_code ec;
    std::filesystem::create_directories(out, ec);
    if (ec) throw vergence::app::job_error(out.string() + ": cannot create: " + ec.message());
  } else if (type != topics::JointState::kRosType && type != topics::OccupancyGrid::kRosType) {
    throw vergence::app::usage_error(
        a.topic + " carries " + type +
        ": export writes poses (PoseWithCovarianceStamped, Odometry: TUM), images (Image: PNG), "
        "grids (OccupancyGrid: PGM + YAML) and joint states (JointState: CSV)");
  }
  record::ReadFilter filter;
  filter.topics = {a.topic};
  record::StreamReadStats stats;
  try {
    stats = record::read_stream(*reader, filter, [&](const topics::Message& m) {
      if (const auto* p = m.get<topics::PoseWithCovarianceStamped>()) {
        write_tum_line(text, p->header.stamp, p->pose.pose);
      } else if (const auto* o = m.get<topics::Odometry>()) {
        write_tum_line(text, o->header.stamp, o->pose.pose);
      } else if (const auto* im = m.get<topics::Image>()) {
        cv::Mat image;
        try {
          image = vergence::robot::image_mat(*im);
        } catch (const std::invalid_argument& e) {
          throw vergence::app::job_error(a.file + ": " + a.topic + " image " + std::to_string(n) +
                                         ": " + e.what());
        }
        char name[32];
        std::snprintf(name, sizeof name, "%06zu.png", n);
        if (!cv::imwrite((out / name).string(), image))
          throw vergence::app::job_error((out / name).string() + ": cannot write");
      } else if (const auto* g = m.get<topics::OccupancyGrid>()) {
        last_grid = *g;
      } else if (const auto* j = m.get<topics::JointState>()) {
        if (n == 0) {
          joint_names = j->name;
          std::string header = "timestamp";
          for (const auto& name : j->name)
            header += "," + name;
          open_text(header + "\n");
        }
        char cell[40];
        std::snprintf(cell, sizeof cell, "%.9f", j->header.stamp.seconds());
        text << cell;
        for (std::size_t i = 0; i < joint_names.size(); ++i) {
          std::snprintf(cell, sizeof cell, ",%.9g",
                        i < j->position.size() ? j->position[i] : std::nan(""));
          text << cell;
        }
        text << "\n";
      }
      ++n;
    });
  } catch (const record::RecordError& e) {
    throw vergence::app::job_error(e.what());
  }
  if (last_grid) {
    try {
      vergence::coop::save_map_files(*last_grid, out);
    } catch (const std::exception& e) {
      throw vergence::app::job_error(e.what());
    }
  }
  if (text.is_open()) {
    text.close();
    if (!text) throw vergence::app::job_error(out.string() + ": write failed");
  }
  for (const auto& [t, count] : stats.undecodable)
    std::fprintf(stderr, "record export: skipped %llu messages of %s that do not decode (%s)\n",
                 static_cast<unsigned long long>(count), t.c_str(), stats.first_error[t].c_str());
  if (n == 0) throw vergence::app::job_error(a.file + ": no message on " + a.topic);
  std::printf("record export: %zu messages of %s (%s) to %s\n", last_grid ? std::size_t{1} : n,
              a.topic.c_str(), type.c_str(), out.string().c_str());
}

const vergence::app::CommandRegistration reg{
    "record", [](CLI::App& top) {
      auto* c = top.add_subcommand(
          "record", "Recordings (MCAP files, docs/recording.md): what one holds, one topic out");
      c->require_subcommand(1);
      auto args = std::make_shared<InfoArgs>();
      auto* info = c->add_subcommand(
          "info",
          "Channels, types, message counts and rates, duration, compression and size of a "
          "recording; for a file that was cut short (the robot lost power), what was recovered");
      info->add_option("FILE", args->file, "the recording (.mcap)")->required();
      info->add_flag("--json", args->json, "print one JSON object");
      info->callback([args] { record_info(*args); });
      auto ex = std::make_shared<ExportArgs>();
      auto* exp = c->add_subcommand(
          "export",
          "One topic of a recording in its tools' format: poses as a TUM trajectory, images as "
          "PNG files OUT/000000.png..., the last grid as map_server OUT (YAML) + PGM, joint "
          "states as CSV");
      exp->add_option("FILE", ex->file, "the recording (.mcap)")->required();
      exp->add_option("--topic", ex->topic, "the topic (vergence record info lists them)")
          ->required();
      exp->add_option("--out", ex->out, "the file (TUM, CSV, map YAML) or folder (PNG)")
          ->required();
      exp->callback([ex] { record_export(*ex); });
    }};

}  // namespace
