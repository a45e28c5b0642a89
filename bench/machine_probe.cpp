// Two properties of the machine that the DEM's speed figures depend on and a VM does not report
// (no hardware counters): the core clock, from a chain of dependent integer additions (one a
// cycle), which turns callgrind's instruction counts into instructions a cycle; and the round
// trip of a cache line between two threads, which every line that crosses the two threads' slab
// boundary pays each step. Prints both; takes about two seconds.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Additions a second in one dependency chain: the clock where an addition takes one cycle.
double dependent_additions_per_second() {
  constexpr long kRounds = 500'000'000;
  unsigned long x = 1;
  const auto start = std::chrono::steady_clock::now();
  for (long i = 0; i < kRounds; ++i) {
#if defined(__x86_64__)
    // Four additions to the same register: the loop's own counter runs beside them.
    asm volatile("add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0" : "+r"(x));
#else
    asm volatile("" : "+r"(x));
    x += 1;
    asm volatile("" : "+r"(x));
    x += 1;
    asm volatile("" : "+r"(x));
    x += 1;
    asm volatile("" : "+r"(x));
    x += 1;
#endif
  }
  const double s = seconds_since(start);
  if (x != 4 * kRounds + 1) std::printf("(the chain lost additions)\n");
  return 4.0 * static_cast<double>(kRounds) / s;
}

// One thread writes a line, the other answers on another line: the mean round trip [s].
double cache_line_round_trip_s() {
  constexpr long kTrips = 1'000'000;
  struct alignas(64) Flag {
    std::atomic<long> value{0};
  };
  Flag ping, pong;
  std::thread answer([&] {
    for (long i = 1; i <= kTrips; ++i) {
      while (ping.value.load(std::memory_order_acquire) != i) {
      }
      pong.value.store(i, std::memory_order_release);
    }
  });
  const auto start = std::chrono::steady_clock::now();
  for (long i = 1; i <= kTrips; ++i) {
    ping.value.store(i, std::memory_order_release);
    while (pong.value.load(std::memory_order_acquire) != i) {
    }
  }
  const double s = seconds_since(start);
  answer.join();
  return s / static_cast<double>(kTrips);
}

}  // namespace

int main() {
  std::printf("clock (dependent additions): %.2f GHz\n", dependent_additions_per_second() / 1e9);
  if (std::thread::hardware_concurrency() < 2) {
    std::printf("cache-line round trip: needs two hardware threads\n");
    return 0;
  }
  std::printf("cache-line round trip between two threads: %.0f ns\n",
              cache_line_round_trip_s() * 1e9);
  return 0;
}
