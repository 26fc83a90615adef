// Fuzz target: a Foxglove WebSocket client's text message as the live server parses it
// (live/protocol.hpp). It must never throw, crash or hang; every problem is a status text, and
// what parses is well-formed.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "vergence/live/protocol.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text{reinterpret_cast<const char*>(data), size};
  const vergence::live::ClientRequest r = vergence::live::parse_client_request(text);
  using Kind = vergence::live::ClientRequest::Kind;
  if (r.kind == Kind::invalid && r.errors.empty()) std::abort();  // refused without a reason
  if (r.kind != Kind::subscribe && !r.subscriptions.empty()) std::abort();
  if (r.kind != Kind::unsubscribe && !r.subscription_ids.empty()) std::abort();
  return 0;
}
