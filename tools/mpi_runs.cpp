#include "mpi_runs.hpp"

#include <cstdlib>
#include <string>

#include "damprig/core/error.hpp"

#ifdef DAMPRIG_HAVE_MPI
#include <mpi.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>
#endif

namespace damprig::tools {

bool started_by_mpirun() {
  for (const char* variable : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"}) {
    const char* value = std::getenv(variable);
    if (value != nullptr && std::atoi(value) > 1) return true;
  }
  return false;
}

#ifdef DAMPRIG_HAVE_MPI
namespace {

constexpr int kJob = 1;
constexpr int kStop = 2;
constexpr int kResult = 3;

void send_text(const std::string& text, int to, int tag) {
  MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD);
}

// Waits for a message without spinning: Open MPI's blocking probe polls at full speed, which on a
// machine with as many cores as ranks took a core from the simulations while rank 0 only waited.
// A run lasts tens of milliseconds, so looking every 0.2 ms costs nothing measurable.
void wait_for_message(int from, int tag, MPI_Status& status) {
  int arrived = 0;
  for (;;) {
    MPI_Iprobe(from, tag, MPI_COMM_WORLD, &arrived, &status);
    if (arrived != 0) return;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}

std::string receive_text(int from, int tag, MPI_Status& status) {
  wait_for_message(from, tag, status);
  int count = 0;
  MPI_Get_count(&status, MPI_CHAR, &count);
  std::string text(static_cast<std::size_t>(count), '\0');
  MPI_Recv(text.data(),
           count,
           MPI_CHAR,
           status.MPI_SOURCE,
           status.MPI_TAG,
           MPI_COMM_WORLD,
           MPI_STATUS_IGNORE);
  return text;
}

// Doubles go as JSON numbers, which nlohmann writes to round-trip exactly.
std::string job_text(std::size_t job, const dem_fit::RunRequest& r) {
  return nlohmann::json(
             {{"job", job}, {"target", r.target}, {"values", r.values}, {"seed", r.seed}})
      .dump();
}

std::string result_text(std::size_t job, const dem_fit::SimulatedDecay& s) {
  return nlohmann::json({{"job", job}, {"run", nlohmann::json::parse(dem_fit::run_to_json(s))}})
      .dump();
}

}  // namespace

MpiRuns::MpiRuns() {
  MPI_Init(nullptr, nullptr);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiRuns::~MpiRuns() {
  if (rank_ == 0) {
    for (int r = 1; r < size_; ++r) MPI_Send(nullptr, 0, MPI_CHAR, r, kStop, MPI_COMM_WORLD);
  }
  MPI_Finalize();
}

dem_fit::RunBatch MpiRuns::runner() {
  const int workers = size_ - 1;
  return [workers](const std::vector<dem_fit::RunRequest>& requests,
                   std::vector<dem_fit::SimulatedDecay>& results,
                   const std::function<void(std::size_t)>& done) {
    std::size_t next = 0;
    int pending = 0;
    for (int w = 1; w <= workers && next < requests.size(); ++w, ++next, ++pending)
      send_text(job_text(next, requests[next]), w, kJob);
    while (pending > 0) {
      MPI_Status status;
      const auto j = nlohmann::json::parse(receive_text(MPI_ANY_SOURCE, kResult, status));
      --pending;
      const std::size_t job = j.at("job").get<std::size_t>();
      dem_fit::SimulatedDecay& s = results.at(job);
      s.target = requests[job].target;
      s.parameters = requests[job].values;
      s.seed = requests[job].seed;
      dem_fit::run_from_json(j.at("run").dump(), s);
      done(job);
      if (next < requests.size()) {
        send_text(job_text(next, requests[next]), status.MPI_SOURCE, kJob);
        ++next;
        ++pending;
      }
    }
  };
}

void MpiRuns::serve(const dem_fit::TrialSimulator& simulator) {
  for (;;) {
    MPI_Status status;
    wait_for_message(0, MPI_ANY_TAG, status);
    if (status.MPI_TAG == kStop) {
      MPI_Recv(nullptr, 0, MPI_CHAR, 0, kStop, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      return;
    }
    const auto j = nlohmann::json::parse(receive_text(0, kJob, status));
    dem_fit::RunRequest r;
    r.target = j.at("target").get<std::size_t>();
    r.values = j.at("values").get<std::vector<double>>();
    r.seed = j.at("seed").get<std::uint64_t>();
    send_text(result_text(j.at("job").get<std::size_t>(), simulator.simulate(r)), 0, kResult);
  }
}

#else

MpiRuns::MpiRuns() {
  throw Error(
      "this damprig was built without MPI (libopenmpi-dev): run `damprig dem fit` with --threads, "
      "not under mpirun");
}
MpiRuns::~MpiRuns() = default;
dem_fit::RunBatch MpiRuns::runner() { return {}; }
void MpiRuns::serve(const dem_fit::TrialSimulator&) {}

#endif

}  // namespace damprig::tools
