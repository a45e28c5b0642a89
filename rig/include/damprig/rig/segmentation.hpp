// Segmentation of a recording into free decays.
//
// Between releases the cam holds the tip, so the vibration envelope (the strain band-passed around
// the expected natural frequency, Hilbert envelope smoothed over a quarter period) sits at the
// noise floor. A decay is a run where the envelope exceeds `threshold_factor` times the floor (the
// floor is the envelope's 10th percentile, or the white-noise estimate when the record is mostly
// active): it starts at the release (the envelope rising through the threshold, moved back by one
// period) and ends four periods before the envelope falls back (the noise floor, or the cam
// catching the tip: the smoothed envelope lags the catch). A run touching the start of the record
// (or rising within its first two periods while the raw record swings by more than twice the
// threshold in its first period) is a partial decay and is rejected with that reason, as are runs
// shorter than min_cycles periods; a run cut by the end of the record (or falling within its last
// two periods while the record still swings) is analysed and marked as truncated.
#pragma once

#include <span>
#include <string>
#include <vector>

namespace damprig::rig {

struct DecaySegment {
  std::size_t first = 0;  // first sample (inclusive)
  std::size_t last = 0;   // last sample (inclusive)
  bool accepted = true;
  std::string reason;  // why rejected
};

struct SegmentationOptions {
  double expected_frequency_hz = 0.0;  // 0: the most prominent spectral peak
  double threshold_factor = 8.0;
  double min_cycles = 8.0;
};

std::vector<DecaySegment> segment_decays(std::span<const double> signal,
                                         double sample_rate_hz,
                                         const SegmentationOptions& options = {});

}  // namespace damprig::rig
