// run_jobs: every job once, for any thread count; the first failure stops the hand-out and is
// rethrown; progress counts every finished job.
#include "damprig/core/parallel_jobs.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <string>
#include <vector>

namespace damprig {
namespace {

TEST(RunJobs, EveryJobRunsExactlyOnceForAnyThreadCount) {
  for (int threads : {1, 2, 3, 8}) {
    for (std::size_t count : {0u, 1u, 7u, 100u}) {
      std::vector<std::atomic<int>> runs(count);
      std::size_t last_done = 0;
      bool ordered = true;
      run_jobs(
          count,
          threads,
          [&](std::size_t k) { ++runs[k]; },
          [&](std::size_t done, std::size_t total) {
            ordered = ordered && done == last_done + 1 && total == count;
            last_done = done;
          });
      for (std::size_t k = 0; k < count; ++k)
        EXPECT_EQ(runs[k].load(), 1) << k << " with " << threads << " threads";
      EXPECT_TRUE(ordered);
      EXPECT_EQ(last_done, count);
    }
  }
}

TEST(RunJobs, AFailureStopsTheHandOutAndIsRethrown) {
  for (int threads : {1, 2}) {
    std::atomic<std::size_t> started{0};
    try {
      run_jobs(1000, threads, [&](std::size_t k) {
        ++started;
        if (k == 3) throw std::runtime_error("job 3 failed");
      });
      ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), "job 3 failed");
    }
    // With one thread exactly jobs 0-3 ran; with two at most a handful more.
    if (threads == 1) {
      EXPECT_EQ(started.load(), 4u);
    }
    EXPECT_LT(started.load(), 20u);
  }
}

}  // namespace
}  // namespace damprig
