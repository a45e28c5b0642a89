// The calibration's sections of the campaign report (rig/campaign_report.hpp): the fitted
// parameters with their intervals, the fit's status and misfit (flagged where the noise does not
// explain it), the calibration plot (measured and calibrated curves, the posterior, the region),
// and the held-out comparison of a prediction.
#pragma once

#include <filesystem>
#include <vector>

#include "damprig/dem_fit/calibration.hpp"
#include "damprig/dem_fit/prediction.hpp"
#include "damprig/rig/campaign_report.hpp"

namespace damprig::dem_fit {

// The section of a FIT.h5 (read from `path`).
rig::ReportSection fit_report_section(const FitSummary& fit, const std::filesystem::path& path);

// The held-out comparison of a prediction.h5 (read from `path`): per case and speed, the measured
// bins inside the predicted 95 % band.
rig::ReportSection prediction_report_section(const std::vector<PredictedCurve>& curves,
                                             const std::filesystem::path& path);

}  // namespace damprig::dem_fit
