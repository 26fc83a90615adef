#include "vergence/live/protocol.hpp"

#include <nlohmann/json.hpp>

namespace vergence::live {
namespace {

using nlohmann::json;

bool is_u32(const json& v) {
  return v.is_number_unsigned() && v.get<std::uint64_t>() <= 0xFFFFFFFFU;
}

std::string shown(const json& j) {
  std::string s = j.dump();
  return s.size() > 80 ? s.substr(0, 80) + "..." : s;
}

}  // namespace

ClientRequest parse_client_request(std::string_view text) {
  ClientRequest r;
  const json j = json::parse(text.begin(), text.end(), nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    r.errors.push_back("not a JSON object: " + std::string{text.substr(0, 80)});
    return r;
  }
  const auto op = j.find("op");
  if (op == j.end() || !op->is_string()) {
    r.errors.emplace_back("a message without an \"op\"");
    return r;
  }
  const auto& name = op->get_ref<const std::string&>();
  if (name == "subscribe") {
    const auto subs = j.find("subscriptions");
    if (subs == j.end() || !subs->is_array()) {
      r.errors.emplace_back("subscribe: expected \"subscriptions\": [{id, channelId}, ...]");
      return r;
    }
    r.kind = ClientRequest::Kind::subscribe;
    for (const auto& s : *subs) {
      const bool ok = s.is_object() && s.contains("id") && s.contains("channelId") &&
                      is_u32(s["id"]) && is_u32(s["channelId"]);
      if (!ok) {
        r.errors.push_back("subscribe: a subscription is not {id, channelId}: " + shown(s));
        continue;
      }
      r.subscriptions.push_back(
          {s["id"].get<std::uint32_t>(), s["channelId"].get<std::uint32_t>()});
    }
    return r;
  }
  if (name == "unsubscribe") {
    const auto ids = j.find("subscriptionIds");
    if (ids == j.end() || !ids->is_array()) {
      r.errors.emplace_back("unsubscribe: expected \"subscriptionIds\": [...]");
      return r;
    }
    r.kind = ClientRequest::Kind::unsubscribe;
    for (const auto& v : *ids) {
      if (!is_u32(v)) {
        r.errors.push_back("unsubscribe: not a subscription id: " + shown(v));
        continue;
      }
      r.subscription_ids.push_back(v.get<std::uint32_t>());
    }
    return r;
  }
  r.errors.push_back("unknown or unsupported op \"" + name.substr(0, 40) + "\"");
  return r;
}

}  // namespace vergence::live
