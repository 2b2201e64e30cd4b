#include "hydrosteer/io/run_outputs.hpp"

#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

#include "hydrosteer/io/atomic_file.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/scenario_toml.hpp"
#include "hydrosteer/io/summary.hpp"
#include "hydrosteer/version.hpp"

namespace hydrosteer::io {

namespace {

const std::vector<std::string> kRunOutputNames{"trace.csv", "trace.mat", "summary.json"};

/// Whether `path` names something, if only a symbolic link that leads nowhere (a loop, a
/// dangling link): such a path is not missing, and creating a directory there fails.
bool names_something(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) return true;
  if (ec == std::errc::too_many_symbolic_link_levels) return true;
  return std::filesystem::is_symlink(std::filesystem::symlink_status(path, ec));
}

/// Why `path` leads nowhere as a symbolic link ("a symbolic-link loop", "a symbolic link to
/// X, which does not exist"), or empty.
std::string link_problem(const std::filesystem::path& path) {
  std::error_code ec;
  (void)std::filesystem::status(path, ec);
  if (ec == std::errc::too_many_symbolic_link_levels) {
    return "a symbolic-link loop (following its links never reaches a file or directory)";
  }
  if (std::filesystem::is_symlink(std::filesystem::symlink_status(path, ec)) &&
      !std::filesystem::exists(path, ec)) {
    return fmt::format("a symbolic link to {}, which does not exist",
                       std::filesystem::read_symlink(path, ec).string());
  }
  return {};
}

/// The directories of `directory` that do not exist yet, outermost first.
std::vector<std::filesystem::path> missing_directories(const std::filesystem::path& directory) {
  std::vector<std::filesystem::path> missing;
  for (auto d = directory; !d.empty() && !names_something(d); d = d.parent_path()) {
    missing.push_back(d);
    if (d == d.parent_path()) break;
  }
  std::reverse(missing.begin(), missing.end());
  return missing;
}

/// Removes what this run created: the directories, innermost first, if still empty.
void remove_created(const std::vector<std::filesystem::path>& created) noexcept {
  for (auto it = created.rbegin(); it != created.rend(); ++it) ::rmdir(it->c_str());
}

/// Creates the missing directories of `directory`, outermost first, and returns them (for
/// remove_created); on a failure removes those it made and throws io::OutputError.
std::vector<std::filesystem::path> create_missing_directories(
    const std::filesystem::path& directory) {
  std::vector<std::filesystem::path> created;
  for (const auto& d : missing_directories(directory)) {
    std::error_code ec;
    std::filesystem::create_directory(d, ec);
    if (ec) {
      remove_created(created);
      throw OutputError(fmt::format("cannot create directory {}: {}", d.string(), ec.message()));
    }
    created.push_back(d);
  }
  return created;
}

/// A writer names the temporary it wrote; the user knows the destination.
std::string with_destination(std::string message, const std::filesystem::path& temporary,
                             const std::filesystem::path& destination) {
  const std::string from = temporary.string();
  for (auto at = message.find(from); at != std::string::npos; at = message.find(from)) {
    message.replace(at, from.size(), destination.string());
  }
  return message;
}

}  // namespace

const std::vector<std::string>& run_output_names() { return kRunOutputNames; }

std::vector<std::string> run_output_names(TraceFormat traces) {
  std::vector<std::string> names;
  if (traces == TraceFormat::kCsv || traces == TraceFormat::kAll) names.push_back("trace.csv");
  if (traces == TraceFormat::kMat || traces == TraceFormat::kAll) names.push_back("trace.mat");
  names.push_back("summary.json");
  return names;
}

std::string trace_comment(const sim::Scenario& scenario) {
  return fmt::format("hydrosteer {} (commit {})\nscenario, as resolved (TOML):\n{}",
                     hydrosteer::version(), hydrosteer::git_commit(), scenario_to_toml(scenario));
}

void check_output_directory(const std::filesystem::path& directory,
                            const std::vector<std::string>& file_names) {
  const std::string shown = directory.string();
  const auto missing = missing_directories(directory);
  // The directory itself, or its nearest existing ancestor that it would be created in.
  const std::filesystem::path existing =
      missing.empty() ? directory
                      : (missing.front().parent_path().empty() ? std::filesystem::path(".")
                                                                : missing.front().parent_path());
  std::error_code ec;
  if (!std::filesystem::is_directory(existing, ec)) {
    if (const std::string link = link_problem(existing); !link.empty()) {
      throw OutputError(fmt::format("cannot write to --out {}: {} is {}; remove it or choose "
                                    "another --out",
                                    shown, existing.string(), link));
    }
    const auto kind = unwritable_kind(existing);
    throw OutputError(fmt::format("cannot write to --out {}: {} is {}, not a directory", shown,
                                  existing.string(), kind.empty() ? "a file" : kind));
  }
  if (::access(existing.c_str(), W_OK | X_OK) != 0) {
    throw OutputError(fmt::format("cannot write to --out {}: {} is not writable", shown,
                                  existing.string()));
  }
  if (!missing.empty()) return;
  for (const auto& name : file_names) {
    if (const auto kind = unwritable_kind(directory / name); !kind.empty()) {
      throw OutputError(fmt::format("refusing to write {}: it is {}, not a regular file "
                                    "(outputs replace regular files only)",
                                    (directory / name).string(), kind));
    }
  }
}

namespace {
/// A trace file of the set (trace.csv, trace.mat) that this run did not write belongs to an
/// earlier run into the same directory: left there, `plot` and `compare` would draw it under
/// this run's summary (issue 22 item 15). It goes once the new set is in place; a kill just
/// before leaves it, and plot_run.py then refuses the pair (its settings differ).
void remove_stale_traces(const std::filesystem::path& directory,
                         const std::vector<std::string>& written) {
  for (const auto& name : run_output_names()) {
    if (name == "summary.json" ||
        std::find(written.begin(), written.end(), name) != written.end()) {
      continue;
    }
    std::error_code ec;
    const std::filesystem::path stale = directory / name;
    if (std::filesystem::is_regular_file(std::filesystem::symlink_status(stale, ec))) {
      std::filesystem::remove(stale, ec);
    }
  }
}
}  // namespace

std::vector<std::filesystem::path> write_output_files(const std::filesystem::path& directory,
                                                      const std::vector<ExtraOutput>& files) {
  std::vector<OutputFile> outputs;
  outputs.reserve(files.size());
  for (const auto& f : files) outputs.push_back(text_output(f.file_name, f.content));
  return write_output_set(directory, outputs);
}

std::vector<std::filesystem::path> write_run_outputs(const std::filesystem::path& directory,
                                                     const sim::Scenario& scenario,
                                                     const analysis::RunOutcome& outcome,
                                                     MatVersion mat_version,
                                                     const std::vector<ExtraOutput>& extra,
                                                     const analysis::Preflight* preflight,
                                                     TraceFormat traces) {
  std::vector<std::string> names = run_output_names(traces);
  const std::size_t own = names.size();
  for (const auto& e : extra) names.push_back(e.file_name);
  check_output_directory(directory, names);
  const std::vector<std::filesystem::path> created = create_missing_directories(directory);
  if (!outcome.trace && own > 1) {  // summary.json alone needs no trace
    throw std::logic_error("write_run_outputs: the run recorded no trace");
  }
  std::vector<std::filesystem::path> files;
  for (const auto& name : names) files.push_back(directory / name);
  try {
    AtomicFileSet set;
    std::vector<std::filesystem::path> temporaries;
    for (const auto& file : files) temporaries.push_back(set.add(file));
    const auto write = [&](std::size_t i, const auto& writer) {
      try {
        writer(temporaries[i]);
      } catch (const OutputError& e) {
        throw OutputError(with_destination(e.what(), temporaries[i], files[i]));
      }
    };
    for (std::size_t i = 0; i < own; ++i) {
      if (names[i] == "trace.csv") {
        std::string comment = trace_comment(scenario);
        while (!comment.empty() && comment.back() == '\n') comment.pop_back();
        write(i, [&](const auto& f) { write_trace_csv(f, *outcome.trace, comment); });
      } else if (names[i] == "trace.mat") {
        write(i, [&](const auto& f) {
          write_trace_mat(f, *outcome.trace, mat_version, settings_json(scenario));
        });
      } else {
        write(i, [&](const auto& f) { write_summary_json(f, scenario, outcome, preflight); });
      }
    }
    for (std::size_t i = 0; i < extra.size(); ++i) {
      write(own + i, [&](const auto& f) {
        std::ofstream out(f, std::ios::binary);
        out << extra[i].content;
        out.close();
        if (!out) throw OutputError(fmt::format("cannot write {}", f.string()));
      });
    }
    set.commit();
  } catch (...) {
    remove_created(created);
    throw;
  }
  remove_stale_traces(directory, names);
  return files;
}

std::vector<std::filesystem::path> write_output_set(const std::filesystem::path& directory,
                                                    const std::vector<OutputFile>& outputs) {
  std::vector<std::string> names;
  for (const auto& o : outputs) names.push_back(o.file_name);
  check_output_directory(directory, names);
  const std::vector<std::filesystem::path> created = create_missing_directories(directory);
  std::vector<std::filesystem::path> files;
  for (const auto& name : names) files.push_back(directory / name);
  try {
    AtomicFileSet set;
    for (std::size_t i = 0; i < outputs.size(); ++i) {
      const auto temporary = set.add(files[i]);
      try {
        outputs[i].write(temporary);
      } catch (const OutputError& e) {
        throw OutputError(with_destination(e.what(), temporary, files[i]));
      }
    }
    set.commit();
  } catch (...) {
    remove_created(created);
    throw;
  }
  return files;
}

OutputFile text_output(std::string file_name, std::string text) {
  return {std::move(file_name), [text = std::move(text)](const std::filesystem::path& f) {
            std::ofstream out(f, std::ios::binary);
            out << text;
            out.close();
            if (!out) throw OutputError(fmt::format("cannot write {}", f.string()));
          }};
}

}  // namespace hydrosteer::io
