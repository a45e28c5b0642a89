// One parallel runner for independent jobs: the campaign reduction (one recording per job) and the
// DEM sweep (one simulation per job) both hand out their jobs here.
#pragma once

#include <cstddef>
#include <functional>

namespace damprig {

// Runs job(k) once for every k in [0, count) on up to `threads` threads (the calling thread is one
// of them), handing out the jobs in order of k as threads free up. `progress(done, count)` is
// called after each job, one call at a time. When a job throws, no further jobs are handed out, the
// running ones finish, and the exception of the lowest-numbered failed job is rethrown (jobs that
// must not stop the others catch their own errors).
void run_jobs(std::size_t count,
              int threads,
              const std::function<void(std::size_t)>& job,
              const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace damprig
