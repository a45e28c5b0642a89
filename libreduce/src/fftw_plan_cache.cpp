#include "fftw_plan_cache.hpp"

#include <climits>
#include <map>
#include <mutex>
#include <tuple>

#include "damprig/core/error.hpp"

namespace damprig::reduce::detail {
namespace {

enum class PlanKind { kRealToComplex, kComplexBackwardInPlace, kComplexForwardInPlace };

using PlanKey = std::tuple<PlanKind, std::size_t, int, int>;

class PlanCache {
 public:
  ~PlanCache() {
    for (auto& [key, plan] : plans_) fftw_destroy_plan(plan);
  }

  template <typename MakePlan>
  fftw_plan get(const PlanKey& key, MakePlan&& make_plan) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto found = plans_.find(key);
    if (found != plans_.end()) return found->second;
    fftw_plan plan = make_plan();
    DAMPRIG_CHECK(plan != nullptr, "FFTW could not make a plan of length ", std::get<1>(key));
    plans_.emplace(key, plan);
    return plan;
  }

 private:
  std::mutex mutex_;
  std::map<PlanKey, fftw_plan> plans_;
};

PlanCache& cache() {
  static PlanCache instance;
  return instance;
}

int fftw_length(std::size_t n) {
  DAMPRIG_CHECK(
      n >= 1 && n <= static_cast<std::size_t>(INT_MAX), "FFT length ", n, " out of range");
  return static_cast<int>(n);
}

}  // namespace

fftw_plan real_to_complex_plan(std::size_t n, double* in, fftw_complex* out) {
  const PlanKey key{PlanKind::kRealToComplex,
                    n,
                    fftw_alignment_of(in),
                    fftw_alignment_of(reinterpret_cast<double*>(out))};
  return cache().get(key,
                     [&] { return fftw_plan_dft_r2c_1d(fftw_length(n), in, out, FFTW_ESTIMATE); });
}

fftw_plan complex_backward_in_place_plan(std::size_t n, fftw_complex* data) {
  const int alignment = fftw_alignment_of(reinterpret_cast<double*>(data));
  const PlanKey key{PlanKind::kComplexBackwardInPlace, n, alignment, alignment};
  return cache().get(key, [&] {
    return fftw_plan_dft_1d(fftw_length(n), data, data, FFTW_BACKWARD, FFTW_ESTIMATE);
  });
}

fftw_plan complex_forward_in_place_plan(std::size_t n, fftw_complex* data) {
  const int alignment = fftw_alignment_of(reinterpret_cast<double*>(data));
  const PlanKey key{PlanKind::kComplexForwardInPlace, n, alignment, alignment};
  return cache().get(key, [&] {
    return fftw_plan_dft_1d(fftw_length(n), data, data, FFTW_FORWARD, FFTW_ESTIMATE);
  });
}

}  // namespace damprig::reduce::detail
