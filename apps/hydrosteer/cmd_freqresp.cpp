// `hydrosteer freqresp`: frequency (or step) response of the simulation or of a rig log
// (app::freqresp), then its figure (python/plot_freqresp.py). docs/frequency-response.md.
#include <iostream>
#include <memory>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "commands.hpp"
#include "hydrosteer/app/freqresp.hpp"
#include "script_options.hpp"

namespace hydrosteer::cli {

namespace {
struct FreqrespOptions {
  app::FreqrespRequest request;
  std::vector<std::string> sets;
  std::string what = "closed-loop", excitation = "stepped-sine", out = "out/freqresp";
  std::vector<std::string> overlays;
  bool noise = false, no_refine = false, mat73 = false, no_plot = false;
  app::PythonScripts scripts;
};
}  // namespace

void register_freqresp(CLI::App& app) {
  auto o = std::make_shared<FreqrespOptions>();
  auto& q = o->request.measurement;
  CLI::App* cmd = app.add_subcommand(
      "freqresp",
      "Frequency response (Bode: gain in dB and phase against Hz, the -3 dB and -90 degree "
      "points) of the valve, the actuator, the closed loop or its compliance on the nonlinear "
      "simulation, by stepped sines (or a multisine) at amplitudes given as fractions of the "
      "rated input, with the linearised loop beside; or H1 and coherence of a rig log (--log); "
      "or a step test (--step). Writes DIR/freqresp.json, freqresp.csv, linearised_loop.mat/"
      ".json and bode.png/.svg (docs/frequency-response.md).");
  add_scenario_options(*cmd, o->request.scenario.config, o->sets);
  cmd->add_option("--rig", o->request.scenario.config, "With --log: the rig's model (a scenario) to lay over it");
  cmd->add_option("--what", o->what, "valve | actuator | closed-loop | disturbance")
      ->check(CLI::IsMember(std::vector<std::string>(analysis::kResponseKindNames.begin(),
                                                     analysis::kResponseKindNames.end())))
      ->capture_default_str();
  cmd->add_option("--controller", o->request.scenario.controller,
                  fmt::format("Replace the scenario's controller by this type with the paper's "
                              "gains: {}", fmt::join(control::controller_type_names(), ", ")));
  cmd->add_option("--gains", o->request.scenario.gains_file, "Gains JSON as tune and reproduce write it");
  cmd->add_option("--amplitude", q.amplitudes,
                  "Fractions of the rated input (valve range, half stroke, stall force); several "
                  "give several curves, e.g. 0.05 0.25 0.9")
      ->capture_default_str();
  cmd->add_option("--from", q.from_Hz, "Lowest frequency, Hz (default: the kind's range)");
  cmd->add_option("--to", q.to_Hz, "Highest frequency, Hz (at most 0.4 / control period)");
  cmd->add_option("--points", q.points, "Log-spaced frequencies")->capture_default_str();
  cmd->add_option("--excitation", o->excitation, "stepped-sine | multisine")
      ->check(CLI::IsMember(std::vector<std::string>(analysis::kExcitationNames.begin(),
                                                     analysis::kExcitationNames.end())))
      ->capture_default_str();
  cmd->add_flag("--noise", o->noise, "Keep the scenario's sensor noise (default off)");
  cmd->add_flag("--no-refine", o->no_refine, "Do not refine the -3 dB/-90 deg points");
  cmd->add_option("--log", o->request.log, "A rig log (CSV): its H1 and coherence");
  cmd->add_option("--time-column", o->request.columns.time)->capture_default_str();
  cmd->add_option("--input-column", o->request.columns.input)->capture_default_str();
  cmd->add_option("--output-column", o->request.columns.output)->capture_default_str();
  cmd->add_flag("--step", o->request.step, "A step test: smooth steps of the amplitudes (of the half stroke)");
  cmd->add_option("--step-duration", o->request.step_duration_s, "s after the step")->capture_default_str();
  cmd->add_option("--with", o->overlays, "Other freqresp output directories to draw over this one");
  cmd->add_option("--out", o->out, "Output directory (created if missing)")->capture_default_str();
  cmd->add_flag("--mat73", o->mat73, "linearised_loop.mat as MATLAB 7.3 instead of v5");
  cmd->add_flag("--no-plot", o->no_plot, "Write the data only (no Python)");
  add_python_options(cmd, o->scripts);
  cmd->footer(app::exit_code_help());
  cmd->callback([o] {
    app::FreqrespRequest& r = o->request;
    r.measurement.what = *analysis::parse_response_kind(o->what);
    r.measurement.excitation = *analysis::parse_excitation(o->excitation);
    r.measurement.measurement_noise = o->noise;
    r.measurement.refine_crossings = !o->no_refine;
    r.out_dir = o->out;
    r.mat_version = o->mat73 ? io::MatVersion::kV73 : io::MatVersion::kV5;
    const app::FreqrespResult result = call_pipeline([&] {
      r.scenario.overrides = parse_overrides(o->sets);
      return app::freqresp(r);
    });
    std::cout << result.text << std::flush;
    if (o->no_plot) {
      finish(result.code);  // returns only for kOk: the data are written, no figure wanted
      return;
    }
    std::vector<std::string> args{r.step ? "step" : "bode", "--out", o->out};
    args.push_back(o->out + (r.step ? "/step.json" : "/freqresp.json"));
    for (const auto& d : o->overlays) args.push_back(d + "/freqresp.json");
    run_script_or_finish("freqresp", "plot_freqresp.py", o->scripts, args);
    finish(result.code);
  });
}

}  // namespace hydrosteer::cli
