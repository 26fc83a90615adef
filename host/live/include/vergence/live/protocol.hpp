// What a client of the Foxglove WebSocket protocol may ask of this server, parsed from its text
// message: subscribe and unsubscribe (the other ops of the spec, for capabilities this server
// does not announce, are refused). Parsing never throws: every problem is one status text.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace vergence::live {

struct Subscription {
  std::uint32_t id = 0;
  std::uint32_t channel = 0;
};

struct ClientRequest {
  enum class Kind { subscribe, unsubscribe, invalid };
  Kind kind = Kind::invalid;
  std::vector<Subscription> subscriptions;      // subscribe: the well-formed ones
  std::vector<std::uint32_t> subscription_ids;  // unsubscribe: the well-formed ones
  std::vector<std::string> errors;              // one status message per problem
};

ClientRequest parse_client_request(std::string_view text);

}  // namespace vergence::live
