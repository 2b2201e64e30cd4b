#pragma once
/// \file
/// Design of an identification experiment for a rig (`hydrosteer excite`, docs/identification.md,
/// "Excitation"): a multisine position reference for the rig's own closed loop.
///
///   - lines: `lines` frequencies log-spaced from min_frequency_Hz to max_frequency_Hz, each a
///     whole number of cycles over the duration (the multisine is periodic in the run, so no
///     line leaks into another), distinct;
///   - amplitudes: constant velocity below the loop's crossover (a_k proportional to 1/f_k) and
///     constant position above it, so that the command (the rig's controller times the
///     tracking error) carries about equal power on every line above the crossover, where the
///     spool and the hydraulics show; the crossover is the proportional loop's
///     k_p K_v sqrt(p_s - p_r) / A from the rig file (2 Hz for another controller);
///   - phases: random (seeded), then the crest factor minimised by clipping: the signal is
///     clipped at a fraction of its peak and each line's phase taken from the clipped signal,
///     keeping the amplitudes (the best of the iterations is kept);
///   - a raised-cosine fade-in over the first second (at most a tenth of the run), so the
///     reference starts where the rig rests;
///   - scale: the largest for which the rig file's model, running the experiment in closed
///     loop, keeps the command within `command_fraction` of its limit and the feasibility
///     check (analysis::assess) of the simulated motion keeps the valve, stroke and force
///     utilisation within `utilisation` (bisection).

#include <cstdint>
#include <vector>

#include "hydrosteer/analysis/feasibility.hpp"
#include "hydrosteer/sim/reference.hpp"
#include "hydrosteer/sim/scenario.hpp"

namespace hydrosteer::identify {

struct ExcitationSettings {
  double duration_s = 30.0;
  double min_frequency_Hz = 0.0;  ///< 0: two cycles over the duration
  /// 0: twice the spool's natural frequency (second-order valve), at most a tenth of the
  /// control rate; 50 Hz for a static valve at 1 kHz (a twentieth of the rate).
  double max_frequency_Hz = 0.0;
  int lines = 24;
  std::uint64_t seed = 1;
  double utilisation = 0.8;       ///< valve, stroke and force utilisation the scale reaches
  double command_fraction = 0.8;  ///< of the command's limit, at most
};

struct ExcitationDesign {
  sim::MultiSineReference reference;  ///< the lines, scaled (without the fade-in)
  double crossover_Hz = 0.0;
  double peak_m = 0.0;
  double rms_m = 0.0;
  double crest_factor = 0.0;          ///< peak / rms, after the minimisation
  double crest_factor_start = 0.0;    ///< of the random phases it started from
  double peak_command_V = 0.0;        ///< in the rig model's closed-loop run
  analysis::FeasibilityReport feasibility;  ///< of the rig model's simulated motion
  std::vector<double> samples_m;      ///< the reference at the control instants, 0 .. duration
};

/// Throws std::invalid_argument for settings or a rig that cannot take an experiment (an
/// open-loop rig file, a band outside (0, Nyquist), fewer lines than fit the band).
[[nodiscard]] ExcitationDesign design_excitation(const sim::Scenario& rig,
                                                 const ExcitationSettings& settings);

}  // namespace hydrosteer::identify
