#pragma once
/// \file
/// The paper's four experiments (Ji & Liu 2021, Section 4.2) as scenario values. The same
/// scenarios are shipped as scenarios/paper_*.toml; a test checks each file loads to exactly
/// the value built here. docs/experiments.md explains every choice.
///
/// Common to all four: 6 s runs (the span of the paper's Figures 6-11), 1 kHz control (the
/// xPC target), the rig's sensors and D/A as Section 4.1 describes them (sim defaults), and
/// the reference below; each run starts at rest at the reference's initial position.
///
/// Reference. The paper states "a random sinusoidal trajectory with an amplitude of 0.1 m and
/// a frequency of 1.0 Hz". The valve cannot follow that: at 1 Hz the rated flow moves the piston
/// about 30 mm at most (`hydrosteer check` and analysis::assess say so). Table 3 reports the
/// only amplitude the paper actually measured, a peak signal of 0.0295 m. hydrosteer therefore
/// uses a "random sinusoid" in the sense of a seeded multi-sine: 5 components between 0.2 and
/// 1.0 Hz, scaled to a 29.5 mm peak over the run. Its peak velocity is well inside the valve's
/// no-load flow, so every controller can, in principle, follow it. Any reference can be set in
/// a scenario file instead.

#include <array>
#include <string>
#include <string_view>

#include "hydrosteer/sim/scenario.hpp"

namespace hydrosteer::analysis {

enum class PaperExperiment {
  kNoDisturbance,         ///< 4.2.1
  kUncertainParameters,   ///< 4.2.2: +20 kg on the slider, controllers keep nominal gains/model
  kExternalDisturbance,   ///< 4.2.3: random force of 1000 N amplitude on [1.5 s, 4.5 s)
  kPrototype,             ///< 4.2.4: synthesised cutting load, low-pass on the position
};

inline constexpr std::array<PaperExperiment, 4> kPaperExperiments{
    PaperExperiment::kNoDisturbance, PaperExperiment::kUncertainParameters,
    PaperExperiment::kExternalDisturbance, PaperExperiment::kPrototype};

/// "paper_4_2_1_no_disturbance" etc.: the scenario's name and its file's stem.
[[nodiscard]] std::string_view scenario_name(PaperExperiment experiment) noexcept;
/// The paper's section number, "4.2.1" etc.
[[nodiscard]] std::string_view paper_section(PaperExperiment experiment) noexcept;

/// File name of the cutting-load record the prototype scenario reads (next to its TOML file).
inline constexpr std::string_view kCuttingLoadFileName = "paper_4_2_4_cutting_load.csv";
inline constexpr std::string_view kCuttingLoadColumn = "force_N";

inline constexpr double kPaperDuration_s = 6.0;
inline constexpr double kPaperControlPeriod_s = 1.0e-3;
inline constexpr double kPaperReferencePeak_m = 0.0295;  ///< Table 3's max signal
/// The test reference the paper prints (Section 4): r = 0.1 sin(2 pi t) m, 0.1 m at 1 Hz, which
/// the rig cannot follow (`check` without --config, and the report, assess it).
inline constexpr sim::SineReference kPaperPrintedReference{0.1, 1.0, 0.0, 0.0};
inline constexpr double kPaperAddedMass_kg = 20.0;       ///< Section 4.2.2
inline constexpr double kPaperForceAmplitude_N = 1000.0; ///< Section 4.2.3
inline constexpr double kPaperForceOn_s = 1.5;
inline constexpr double kPaperForceOff_s = 4.5;
/// Low-pass on the position measurement in the prototype test. The paper does not give its
/// cut-off; 25 Hz is 25 times the reference's top frequency (2.3 degrees of lag at 1 Hz) and
/// attenuates the sensor noise above the hydraulic resonance (about 120 Hz) by 14 dB.
inline constexpr double kPrototypeLowpass_Hz = 25.0;

/// The default reference of all four experiments (see the file comment).
[[nodiscard]] sim::ReferenceSpec paper_reference();

/// The nominal plant of the paper (Table 1 as corrected): what every controller is designed
/// and tuned for, in all four experiments.
[[nodiscard]] model::PlantParameters paper_nominal_plant();

/// One experiment. `cutting_load_csv` is the path the prototype's CsvForceSpec points to
/// (ignored by the other three).
[[nodiscard]] sim::Scenario paper_scenario(PaperExperiment experiment,
                                           std::string cutting_load_csv =
                                               std::string(kCuttingLoadFileName));

// --- the realistic rig (issue 11; docs/experiments.md, "The realistic rig") ----------------
//
// The same four experiments on the rig as Section 4.1 and Table 1 describe it, with the effects
// the paper's model leaves out switched on; the controllers keep the paper's nominal design model
// (static valve, no friction, 100 kg), as 4.2.2 does. Shipped as scenarios/realistic_4_2_*.toml.

/// Spool damping ratio of the second-order valve (Table 1 gives only omega_sv = 150 rad/s):
/// 0.7, the middle of the 0.5-0.9 that fits proportional/servo valve responses, and the value
/// whose -90 degree point is omega_sv.
inline constexpr double kRealisticSpoolDamping = 0.7;
/// Transport delay of every sensor channel, in control periods: the xPC's A/D - compute - D/A
/// cycle plus the sensor's own update, rounded up to the simulator's period grid. With the
/// zero-order hold the loop's total delay is 1.5 T_c (docs/experiments.md).
inline constexpr int kRealisticLatency_periods = 1;
/// Pressure-transducer biases, inside the +-0.5 % FS (+-100 kPa on 0-20 MPa) of Section 4.1, of
/// opposite sign so the measured load pressure p1 - p2 is off by 100 kPa (0.36 kN of force).
inline constexpr double kRealisticPressure1Offset_Pa = 60.0e3;
inline constexpr double kRealisticPressure2Offset_Pa = -40.0e3;
/// Seal friction of a servo cylinder with low-friction seals at 15 MPa: about 0.6 % (Coulomb) and
/// 0.8 % (breakaway) of the 54 kN stall force A_p p_s (the sensitivity study uses the same).
inline constexpr double kRealisticCoulombFriction_N = 300.0;
inline constexpr double kRealisticStaticFriction_N = 450.0;

/// "realistic_4_2_1_no_disturbance" etc.: the realistic scenario's name and its file's stem.
[[nodiscard]] std::string_view realistic_scenario_name(PaperExperiment experiment) noexcept;

/// The realistic plant: paper_nominal_plant() with the second-order spool and seal friction.
[[nodiscard]] model::PlantParameters realistic_plant();

/// paper_scenario(experiment) on the realistic rig: realistic_plant() (plus 4.2.2's 20 kg),
/// one period of latency on every sensor channel, the pressure offsets above, the paper's
/// sensors and D/A otherwise (16-bit A/D, 12-bit D/A, 30 um and 33 kPa noise), the controllers
/// designed on paper_nominal_plant(). 4.2.4's 25 Hz low-pass is not in the loop: it smoothed the
/// paper's displayed signal (docs/experiments.md argues it); the metrics use the true position.
[[nodiscard]] sim::Scenario realistic_scenario(PaperExperiment experiment,
                                               std::string cutting_load_csv =
                                                   std::string(kCuttingLoadFileName));

// --- the uncertainty set U (issue 24; docs/experiments.md, "Robust control over U") --------
//
// U is a campaign over this base (scenarios/campaigns/realistic_uncertainty.toml): the rig's
// spool, latency, friction, mass, bulk modulus, supply, pressure offsets, noise and force drawn
// around the realistic 4.2.3. The I/O latency sits at the actuator (compute and D/A write),
// where a loop can see it: a delay on the sensor side shifts the measured position against the
// reference by an amount no input-output data reveals (docs/controllers.md, "What the loop
// cannot see"), so U varies the actuator side and keeps the samples fresh.

/// The design model's nominal I/O latency in U: one period, at the actuator.
inline constexpr double kUncertaintyNominalLatency_s = 1.0e-3;
/// The base's built-in scenario name.
inline constexpr std::string_view kUncertaintyBaseName = "realistic_uncertainty_base";

/// realistic_scenario(4.2.3) with the one period of latency moved from the sensors to the
/// actuator (actuator.delay_s = kUncertaintyNominalLatency_s, every sensor delay 0).
[[nodiscard]] sim::Scenario realistic_uncertainty_base();

}  // namespace hydrosteer::analysis
