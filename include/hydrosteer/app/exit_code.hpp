#pragma once
/// \file
/// How a pipeline ended: the one list of the command line's exit statuses (docs/cli.md).
///
/// A pipeline returns its code in its result: a run that diverged, a check that failed, a
/// condition that could not be checked, an interrupted campaign. Invalid input and an output
/// that cannot be written are thrown (io::InputError, io::OutputError: nothing is written),
/// and exit_code_for names their code. The CLI turns a code into the process's exit status
/// with exit_status; no other place writes a status number.

#include <exception>
#include <optional>
#include <string>
#include <utility>

namespace hydrosteer::app {

enum class ExitCode : int {
  kOk = 0,
  /// The run failed (diverged or non-finite state: its outputs are written, summary.json says
  /// why); `check`: the reference is infeasible; `check gains`: a condition failed; `campaign
  /// replay`: the replay differs from the stored run; a report script failed on its data.
  kRunFailed = 1,
  /// Invalid arguments, configuration or data, or an output that cannot be written: nothing
  /// is written.
  kInvalidInput = 2,
  /// An unexpected exception: nothing is written.
  kInternalError = 3,
  /// `check gains`: no condition failed, but one could not be checked.
  kNotChecked = 4,
  /// A campaign stopped by SIGINT or SIGTERM after storing the batch in flight (the shell's
  /// 128 + SIGINT); `campaign --resume` continues it.
  kInterrupted = 130,
};

/// The process exit status of `code`.
[[nodiscard]] constexpr int exit_status(ExitCode code) noexcept { return static_cast<int>(code); }

/// The code of an exception a pipeline let through: io::InputError, io::OutputError and
/// rt::KeyFileError are kInvalidInput, anything else kInternalError.
[[nodiscard]] ExitCode exit_code_for(const std::exception& error) noexcept;

/// A pipeline call as its caller sees it: the result, or the code and message of the exception
/// the pipeline threw (exit_code_for).
template <class Result>
struct Guarded {
  std::optional<Result> result;  ///< empty when the call threw
  ExitCode code = ExitCode::kOk;  ///< the result's code, or the exception's
  std::string error;              ///< the exception's what(), or ""
};

/// Calls `call` (a pipeline with its request bound) and catches what it throws.
template <class Call>
[[nodiscard]] auto guarded(Call&& call) -> Guarded<decltype(call())> {
  Guarded<decltype(call())> g;
  try {
    g.result.emplace(std::forward<Call>(call)());
    g.code = g.result->code;
  } catch (const std::exception& e) {
    g.code = exit_code_for(e);
    g.error = e.what();
  }
  return g;
}

/// The --help footer that lists the codes every command shares (written from the enum).
[[nodiscard]] std::string exit_code_help();

}  // namespace hydrosteer::app
