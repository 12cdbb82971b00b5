// Coverage for libFuzzer from GCC: GCC's -fsanitize-coverage=trace-pc calls __sanitizer_cov_trace_pc
// at every basic block, which libFuzzer 14 no longer counts; this definition (linked ahead of
// libFuzzer's, -Wl,--allow-multiple-definition) hashes the caller's address into an array of 8-bit
// counters registered with libFuzzer as an inline-counter module. trace-cmp (also from GCC) feeds
// libFuzzer's comparison hooks directly.
#include <cstdint>

extern "C" void __sanitizer_cov_8bit_counters_init(uint8_t* start, uint8_t* stop);

namespace {
constexpr unsigned kSlots = 1u << 18;
alignas(64) uint8_t g_counters[kSlots];
struct Register {
  Register() { __sanitizer_cov_8bit_counters_init(g_counters, g_counters + kSlots); }
} g_register;
}  // namespace

extern "C" void __sanitizer_cov_trace_pc() {
  const auto pc = reinterpret_cast<uintptr_t>(__builtin_return_address(0));
  ++g_counters[(pc ^ (pc >> 18)) & (kSlots - 1)];
}

// GCC's trace-cmp also reports floating-point comparisons, which libFuzzer has no hooks for.
extern "C" void __sanitizer_cov_trace_cmpf(float, float) {}
extern "C" void __sanitizer_cov_trace_cmpd(double, double) {}
