// A DEM run in the recording format: the tip displacement and a constant speed channel for
// `damprig reduce`, the case and run as metadata, the energy bookkeeping (dem/energy) and the
// particle snapshots (dem/particles) beside them. Every time in it counts from the record's first
// sample (the start of the hold); dem_record_start_s says when that was since the insertion.
#pragma once

#include <string>

#include "damprig/dem/procedure.hpp"
#include "damprig/rig/recording.hpp"

namespace damprig::dem_recording {

// Where a run came from, written to the recording's provenance group.
struct RunProvenance {
  std::string tool = "damprig dem run";
  std::string version;
  std::string commit;
  std::string case_sha256;
  std::string bed_file;  // the saved bed it started from ("" when it settled its own)
  std::string bed_sha256;
};

rig::Recording run_recording(const dem::DemCase& c,
                             const dem::DemRunResult& r,
                             const RunProvenance& provenance);

// The recording with the cam holding the tip for `lead_in_s` [s] before its first sample (the
// segmentation wants a hold of a few periods before a release, the DEM records a short one): each
// channel's first sample repeated, dem_release_time_s moved by the lead-in and dem_lead_in_s
// added. The energy series and snapshots are left out (they do not cover the lead-in), as they
// are of what a rig records.
rig::Recording with_lead_in(const rig::Recording& run, double lead_in_s);

// The case's contact model and rolling model as the case file spells them.
const char* normal_model_name(dem::NormalModel m);
const char* rolling_model_name(dem::RollingModel m);

}  // namespace damprig::dem_recording
