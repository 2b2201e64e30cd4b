#include "hydrosteer/analysis/paper_scenarios.hpp"

#include <utility>

namespace hydrosteer::analysis {

std::string_view scenario_name(PaperExperiment experiment) noexcept {
  switch (experiment) {
    case PaperExperiment::kNoDisturbance: return "paper_4_2_1_no_disturbance";
    case PaperExperiment::kUncertainParameters: return "paper_4_2_2_uncertain_parameters";
    case PaperExperiment::kExternalDisturbance: return "paper_4_2_3_external_disturbance";
    case PaperExperiment::kPrototype: return "paper_4_2_4_prototype";
  }
  return "unknown";
}

std::string_view paper_section(PaperExperiment experiment) noexcept {
  switch (experiment) {
    case PaperExperiment::kNoDisturbance: return "4.2.1";
    case PaperExperiment::kUncertainParameters: return "4.2.2";
    case PaperExperiment::kExternalDisturbance: return "4.2.3";
    case PaperExperiment::kPrototype: return "4.2.4";
  }
  return "?";
}

sim::ReferenceSpec paper_reference() {
  sim::MultiSineSpec spec;
  spec.peak_amplitude_m = kPaperReferencePeak_m;
  spec.min_frequency_Hz = 0.2;
  spec.max_frequency_Hz = 1.0;  // the paper's 1.0 Hz as the top of the band
  spec.components = 5;
  spec.seed = 1;
  return spec;
}

model::PlantParameters paper_nominal_plant() { return model::PlantParameters{}; }

sim::Scenario paper_scenario(PaperExperiment experiment, std::string cutting_load_csv) {
  sim::Scenario s;
  s.name = std::string(scenario_name(experiment));
  s.plant = paper_nominal_plant();
  s.simulation.duration_s = kPaperDuration_s;
  s.simulation.control_period_s = kPaperControlPeriod_s;
  s.reference = paper_reference();
  // The paper's controller with its printed gains; the comparison replaces it per controller.
  s.controller = control::AbsmcDoGains{};
  // Start at rest on the reference, so the runs measure tracking, not a 1 mm initial offset.
  const auto& r = std::get<sim::MultiSineSpec>(s.reference);
  s.simulation.initial_position_m =
      sim::MultiSineReference::make(r.peak_amplitude_m, r.min_frequency_Hz, r.max_frequency_Hz,
                                    r.components, r.seed, s.simulation.duration_s)
          .evaluate(0.0)
          .position_m;
  switch (experiment) {
    case PaperExperiment::kNoDisturbance:
      s.description = "Ji & Liu 2021, 4.2.1: tracking with no disturbance (Figure 6, Table 2).";
      break;
    case PaperExperiment::kUncertainParameters:
      s.description =
          "Ji & Liu 2021, 4.2.2: 20 kg added to the slider (120 kg moving mass); the "
          "controllers keep their gains and their nominal 100 kg model (Figure 8, Table 2).";
      s.design_plant = s.plant;  // the nominal 100 kg the controllers are designed on
      s.plant.load.mass_kg += kPaperAddedMass_kg;
      break;
    case PaperExperiment::kExternalDisturbance: {
      s.description =
          "Ji & Liu 2021, 4.2.3: random external force of 1000 N amplitude applied at 1.5 s "
          "and removed at 4.5 s (Figure 9, Table 2).";
      sim::RandomForceSpec force;
      force.amplitude_N = kPaperForceAmplitude_N;
      force.min_frequency_Hz = 0.5;
      force.max_frequency_Hz = 5.0;
      force.components = 8;
      force.seed = 7;
      s.disturbance.profile = force;
      s.disturbance.on_s = kPaperForceOn_s;
      s.disturbance.off_s = kPaperForceOff_s;
      break;
    }
    case PaperExperiment::kPrototype: {
      s.description =
          "Ji & Liu 2021, 4.2.4: prototype test. A synthesised cutting-load record (drift, "
          "rotation harmonics, random bursts; see docs/experiments.md) stands in for the "
          "paper's ground-test data; the position measurement is low-pass filtered at 25 Hz "
          "(Figure 11, Table 3, evaluated by NRMSE).";
      sim::CsvForceSpec force;
      force.path = std::move(cutting_load_csv);
      force.column = std::string(kCuttingLoadColumn);
      force.sample_period_s = kPaperControlPeriod_s;
      s.disturbance.profile = force;
      s.sensors.position.lowpass_cutoff_Hz = kPrototypeLowpass_Hz;
      break;
    }
  }
  return s;
}

std::string_view realistic_scenario_name(PaperExperiment experiment) noexcept {
  switch (experiment) {
    case PaperExperiment::kNoDisturbance: return "realistic_4_2_1_no_disturbance";
    case PaperExperiment::kUncertainParameters: return "realistic_4_2_2_uncertain_parameters";
    case PaperExperiment::kExternalDisturbance: return "realistic_4_2_3_external_disturbance";
    case PaperExperiment::kPrototype: return "realistic_4_2_4_prototype";
  }
  return "unknown";
}

model::PlantParameters realistic_plant() {
  model::PlantParameters p = paper_nominal_plant();
  p.valve.dynamics = model::ValveDynamics::kSecondOrder;  // omega_sv: Table 1's 150 rad/s
  p.valve.damping_ratio = kRealisticSpoolDamping;
  p.load.coulomb_friction_N = kRealisticCoulombFriction_N;
  p.load.static_friction_N = kRealisticStaticFriction_N;
  return p;
}

sim::Scenario realistic_scenario(PaperExperiment experiment, std::string cutting_load_csv) {
  sim::Scenario s = paper_scenario(experiment, std::move(cutting_load_csv));
  s.name = std::string(realistic_scenario_name(experiment));
  const double added_mass_kg = s.plant.load.mass_kg - paper_nominal_plant().load.mass_kg;
  s.plant = realistic_plant();
  s.plant.load.mass_kg += added_mass_kg;  // 4.2.2's 20 kg, 0 elsewhere
  s.design_plant = paper_nominal_plant();
  for (sim::ChannelParameters* channel :
       {&s.sensors.position, &s.sensors.pressure1, &s.sensors.pressure2}) {
    channel->delay_samples = kRealisticLatency_periods;
  }
  s.sensors.pressure1.offset = kRealisticPressure1Offset_Pa;
  s.sensors.pressure2.offset = kRealisticPressure2Offset_Pa;
  s.sensors.position.lowpass_cutoff_Hz = 0.0;  // 4.2.4's filter smoothed the display only
  if (experiment == PaperExperiment::kPrototype) {
    s.description =
        "Ji & Liu 2021, 4.2.4: prototype test with the synthesised cutting-load record (see "
        "docs/experiments.md); the paper's 25 Hz low-pass smoothed the displayed signal and is "
        "not in the loop (Table 3 analogue, evaluated by NRMSE).";
  }
  s.description =
      "Realistic rig (150 rad/s spool, seal friction 300/450 N, 1 ms I/O latency, pressure "
      "offsets +60/-40 kPa; controllers designed on the nominal model). " +
      s.description;
  return s;
}

sim::Scenario realistic_uncertainty_base() {
  sim::Scenario s = realistic_scenario(PaperExperiment::kExternalDisturbance);
  s.name = std::string(kUncertaintyBaseName);
  for (sim::ChannelParameters* channel :
       {&s.sensors.position, &s.sensors.pressure1, &s.sensors.pressure2}) {
    channel->delay_samples = 0;
  }
  s.actuator.delay_s = kUncertaintyNominalLatency_s;
  s.description =
      "The base of the uncertainty set U (scenarios/campaigns/realistic_uncertainty.toml): the "
      "realistic 4.2.3 with its one period of I/O latency at the actuator (compute and D/A "
      "write) instead of the sensors.";
  return s;
}

}  // namespace hydrosteer::analysis
