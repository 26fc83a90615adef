// Memory ordering between the servo tick and the main loop, on the tick's side.
//
// On the head controller (VERGENCE_FW_SINGLE_CORE, defined for the Cortex-M build) the tick is
// an interrupt on the core that runs the main loop: the main loop never runs while a tick does,
// and a core sees its own stores in program order. The tick's half of every hand-over then
// needs only the compiler's ordering (signal fences), and its read-modify-writes need no
// exclusive monitor: no DMB and no LDREX/STREX in the tick. On the host, where the HIL emulator
// runs the tick on a thread of its own, these are the real acquire/release operations.
//
// Only the tick may use these. The main loop's side keeps std::atomic's own operations (its
// read-modify-writes must stay atomic against the interrupt).
#pragma once

#include <atomic>
#include <type_traits>

#include "vergence/fw/fixed.hpp"

namespace vergence::fw::tick_sync {

#if defined(VERGENCE_FW_SINGLE_CORE)
inline constexpr bool kSingleCore = true;
#else
inline constexpr bool kSingleCore = false;
#endif

template <class T>
VERGENCE_FW_HOT T load_acquire(const std::atomic<T>& a) {
  if constexpr (kSingleCore) {
    const T v = a.load(std::memory_order_relaxed);
    std::atomic_signal_fence(std::memory_order_acquire);
    return v;
  } else {
    return a.load(std::memory_order_acquire);
  }
}

template <class T>
VERGENCE_FW_HOT void store_release(std::atomic<T>& a, std::type_identity_t<T> v) {
  if constexpr (kSingleCore) {
    std::atomic_signal_fence(std::memory_order_release);
    a.store(v, std::memory_order_relaxed);
  } else {
    a.store(v, std::memory_order_release);
  }
}

/// Orders the tick's earlier accesses before its later relaxed stores.
VERGENCE_FW_HOT void fence_release() {
  if constexpr (kSingleCore) {
    std::atomic_signal_fence(std::memory_order_release);
  } else {
    std::atomic_thread_fence(std::memory_order_release);
  }
}

/// exchange(v) with acquire-release ordering.
template <class T>
VERGENCE_FW_HOT T exchange(std::atomic<T>& a, std::type_identity_t<T> v) {
  if constexpr (kSingleCore) {
    std::atomic_signal_fence(std::memory_order_seq_cst);
    const T old = a.load(std::memory_order_relaxed);
    a.store(v, std::memory_order_relaxed);
    std::atomic_signal_fence(std::memory_order_seq_cst);
    return old;
  } else {
    return a.exchange(v, std::memory_order_acq_rel);
  }
}

/// compare_exchange_strong(expected, desired), relaxed.
template <class T>
VERGENCE_FW_HOT bool compare_exchange(std::atomic<T>& a, T& expected,
                                      std::type_identity_t<T> desired) {
  if constexpr (kSingleCore) {
    const T current = a.load(std::memory_order_relaxed);
    if (current != expected) {
      expected = current;
      return false;
    }
    a.store(desired, std::memory_order_relaxed);
    return true;
  } else {
    return a.compare_exchange_strong(expected, desired, std::memory_order_relaxed);
  }
}

/// compare_exchange(seen, desired) for a value the tick itself read from `a` earlier in this
/// tick. On the MCU the main loop cannot have written `a` since (the tick interrupts it), so it
/// is only the store; on the host it is the compare-exchange, and false if the value changed.
template <class T>
VERGENCE_FW_HOT bool replace_seen(std::atomic<T>& a, std::type_identity_t<T> seen,
                                  std::type_identity_t<T> desired) {
  if constexpr (kSingleCore) {
    a.store(desired, std::memory_order_relaxed);
    return true;
  } else {
    return a.compare_exchange_strong(seen, desired, std::memory_order_relaxed);
  }
}

}  // namespace vergence::fw::tick_sync
