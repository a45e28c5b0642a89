// damprig::reduce — signal reduction for free decays. This umbrella header is also the table of
// contents of the library:
//
//   error.hpp                 damprig::Error and DAMPRIG_CHECK: how failures are reported
//   analytic_signal.hpp       analytic signal (FFTW), instantaneous amplitude, phase, frequency
//   zero_phase_filter.hpp     Butterworth design, forward-backward (zero-phase) filtering
//   spectrum.hpp              Welch power spectral density, spectral peak
//   rotation_lines.hpp        fit and removal of rotation-synchronous lines
//   hvd.hpp                   Hilbert vibration decomposition (Feldman 2006)
//   freevib.hpp               FREEVIB instantaneous natural frequency and damping (Feldman 1994)
//   log_decrement.hpp         peak-based damping (logarithmic decrement)
//   viscous_decay_fit.hpp     whole-waveform least-squares viscous decay fit (Ceres)
//   free_decay.hpp            one decay: detection, dominant component, all estimators, curves
//   decay_cycles.hpp          per-cycle damped-sinusoid fits: f_n(A), zeta(A) from the release
//   dimensionless_groups.hpp  Gamma, Gamma_R, equivalent layers
//   signal_table.hpp          reading text/CSV signal exports
//   unit_scale.hpp            records worked on at unit scale (a power of two, exact)
//   output_file.hpp           atomic result files, SHA-256 of inputs
//   version.hpp               version and commit for provenance
#pragma once

#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"
#include "damprig/core/version.hpp"
#include "damprig/reduce/analytic_signal.hpp"
#include "damprig/reduce/decay_cycles.hpp"
#include "damprig/reduce/dimensionless_groups.hpp"
#include "damprig/reduce/free_decay.hpp"
#include "damprig/reduce/freevib.hpp"
#include "damprig/reduce/hvd.hpp"
#include "damprig/reduce/log_decrement.hpp"
#include "damprig/reduce/rotation_lines.hpp"
#include "damprig/reduce/signal_table.hpp"
#include "damprig/reduce/spectrum.hpp"
#include "damprig/reduce/unit_scale.hpp"
#include "damprig/reduce/viscous_decay_fit.hpp"
#include "damprig/reduce/zero_phase_filter.hpp"
