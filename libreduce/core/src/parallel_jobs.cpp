#include "damprig/core/parallel_jobs.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace damprig {

void run_jobs(std::size_t count,
              int threads,
              const std::function<void(std::size_t)>& job,
              const std::function<void(std::size_t, std::size_t)>& progress) {
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex lock;
  std::size_t done = 0;
  std::size_t failed_job = count;
  std::exception_ptr failure;
  const auto work = [&] {
    while (!stop.load()) {
      const std::size_t k = next.fetch_add(1);
      if (k >= count) return;
      try {
        job(k);
      } catch (...) {
        const std::lock_guard<std::mutex> guard(lock);
        if (k < failed_job) {
          failed_job = k;
          failure = std::current_exception();
        }
        stop = true;
      }
      if (progress) {
        const std::lock_guard<std::mutex> guard(lock);
        progress(++done, count);
      }
    }
  };
  const std::size_t workers = std::max<std::size_t>(
      1, std::min<std::size_t>(static_cast<std::size_t>(std::max(1, threads)), count));
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < workers; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace damprig
