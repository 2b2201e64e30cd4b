// `hydrosteer campaign replay DIR --run I`: one stored run again with its trace, written as
// simulate writes it, its metrics checked against the database bit for bit
// (app::replay_campaign_run).
#include <cstdio>
#include <limits>
#include <memory>

#include "commands.hpp"
#include "hydrosteer/io/trace_writers.hpp"
#include "hydrosteer/app/campaign.hpp"

namespace hydrosteer::cli {

namespace {
struct ReplayOptions {
  app::ReplayRequest request;
  std::string trace = "all";
};
}  // namespace

void register_campaign_replay(CLI::App& app) {
  CLI::App* campaign = app.get_subcommand("campaign");
  CLI::App* cmd = campaign->add_subcommand(
      "replay", "Run one run of a stored campaign again and write its trace and summary.json "
                "(as simulate); checks that its metrics equal the stored ones bit for bit");
  auto o = std::make_shared<ReplayOptions>();
  cmd->add_option("dir", o->request.dir, "The campaign's directory")->required();
  cmd->add_option("--run", o->request.run, "Run index (the runs table's run_index)")
      ->required()
      ->check(whole_number(0, std::numeric_limits<std::size_t>::max()));
  cmd->add_option("--out", o->request.out_dir, "Output directory")->required();
  cmd->add_option("--trace", o->trace, "Trace files: none, csv, mat or all")
      ->check(CLI::IsMember(io::trace_format_names()));
  cmd->footer(app::exit_code_help());
  cmd->callback([o] {
    o->request.traces = *io::trace_format_named(o->trace);
    const app::ReplayResult r = call_pipeline([&] { return app::replay_campaign_run(o->request); });
    std::printf("replayed   run %zu (sample %zu, controller %s): %s\n", o->request.run, r.sample,
                r.controller.c_str(), r.status.c_str());
    for (const auto& f : r.files) std::printf("wrote      %s\n", f.c_str());
    if (r.code != ExitCode::kOk) {
      std::fprintf(stderr, "error: the replay differs from the stored run (status %s vs %s): "
                           "was the database written by another build? (%s)\n",
                   r.status.c_str(), r.stored_status.c_str(), r.campaign_source.c_str());
      finish(r.code);
    }
    std::printf("metrics    bit-identical to the stored run (%zu values)\n", r.metric_count);
  });
}

}  // namespace hydrosteer::cli
