// SPDX-License-Identifier: MIT
#pragma once
// Parameters of the real-time loop (rt_loop.hpp): [loop] in attituded.toml, read
// straight into them by the config parser. The defaults here are the documented ones.
#include <cstddef>

namespace att {

// Loop thread stack. TSan's instrumented frames do not fit the 128 KiB pre-fault in
// 256 KiB: give that build more.
#if defined(__SANITIZE_THREAD__)
inline constexpr std::size_t kLoopStackBytes = 1024 * 1024;
#else
inline constexpr std::size_t kLoopStackBytes = 256 * 1024;
#endif

struct LoopParams {
  double rate_hz = 200.0;  // wake-ups per second, Hz (1..1000)
  int priority = 50;       // SCHED_FIFO priority 1..99; 0 = keep the inherited policy
  int cpu = -1;            // affinity, -1 = none
  std::size_t stack_bytes =
      kLoopStackBytes;  // loop thread stack, locked and pre-faulted (not a key)
};

}  // namespace att
