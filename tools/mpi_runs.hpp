// `damprig dem fit` under mpirun: rank 0 runs the optimiser and the cache, the other ranks run the
// DEM simulations it sends them. Without MPI at build time the fit runs on threads only, and a
// start by mpirun with several ranks is refused (each rank would otherwise run the whole fit).
#pragma once

#include <memory>

#include "damprig/dem_fit/calibration.hpp"

namespace damprig::tools {

// Whether mpirun (Open MPI, or a PMI launcher) started this process as one of several ranks.
bool started_by_mpirun();

// MPI for the time it lives (MPI_Init ... MPI_Finalize); rank 0 tells the other ranks to stop when
// it ends, whether the fit succeeded or threw.
class MpiRuns {
 public:
  MpiRuns();
  ~MpiRuns();
  MpiRuns(const MpiRuns&) = delete;
  MpiRuns& operator=(const MpiRuns&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  // Rank 0: a runner that sends each run to an idle rank and collects the results in order.
  dem_fit::RunBatch runner();
  // The other ranks: run what rank 0 sends until it says stop.
  void serve(const dem_fit::TrialSimulator& simulator);

 private:
  int rank_ = 0;
  int size_ = 1;
};

}  // namespace damprig::tools
