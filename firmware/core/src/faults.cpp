#include "vergence/fw/faults.hpp"

namespace vergence::fw {

static_assert(fault::kAll == (1U << 9) - 1, "the fault word's layout is on the wire");

const char* fault_name(std::uint32_t bit) {
  const headlink::FaultCause* c = headlink::find_fault_cause(bit);
  return c != nullptr ? c->name.data() : "unknown";
}

const char* fault_description(std::uint32_t bit) {
  const headlink::FaultCause* c = headlink::find_fault_cause(bit);
  return c != nullptr ? c->summary.data() : "unknown fault bit";
}

FaultReaction fault_reaction(std::uint32_t bit) {
  const headlink::FaultCause* c = headlink::find_fault_cause(bit);
  return c != nullptr && c->controlled_stop ? FaultReaction::controlled_stop
                                            : FaultReaction::disable_now;
}

}  // namespace vergence::fw
