// Cooperative cancellation. A caller owns a CancelToken and passes its address in a stage's
// options (`cancel`); the stage polls it at points that come at least every few hundred
// milliseconds and throws Cancelled. A signal handler may call cancel() (a lock-free atomic).
#pragma once

#include <atomic>

#include "sightline/core/error.hpp"

namespace sightline {

/// Thrown by a stage whose token was cancelled; its message is "cancelled".
class Cancelled : public Error {
 public:
  Cancelled() : Error("cancelled") {}
};

class CancelToken {
 public:
  void cancel() noexcept { flag_.store(true, std::memory_order_relaxed); }
  [[nodiscard]] bool cancelled() const noexcept { return flag_.load(std::memory_order_relaxed); }

 private:
  std::atomic<bool> flag_{false};
  static_assert(std::atomic<bool>::is_always_lock_free);
};

/// True when `token` is given and cancelled.
[[nodiscard]] inline bool is_cancelled(const CancelToken* token) noexcept {
  return token != nullptr && token->cancelled();
}
/// Throws Cancelled when `token` is given and cancelled.
inline void throw_if_cancelled(const CancelToken* token) {
  if (is_cancelled(token)) throw Cancelled();
}

}  // namespace sightline
