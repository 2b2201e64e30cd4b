#include "hydrosteer/app/exit_code.hpp"

#include <fmt/format.h>

#include "hydrosteer/io/error.hpp"
#include "hydrosteer/rt/key_file.hpp"

namespace hydrosteer::app {

ExitCode exit_code_for(const std::exception& error) noexcept {
  if (dynamic_cast<const io::InputError*>(&error) != nullptr ||
      dynamic_cast<const io::OutputError*>(&error) != nullptr ||
      dynamic_cast<const rt::KeyFileError*>(&error) != nullptr) {
    return ExitCode::kInvalidInput;
  }
  return ExitCode::kInternalError;
}

std::string exit_code_help() {
  return fmt::format(
      "Exit codes: {} ok; {} the run failed (diverged or non-finite state: outputs are written, "
      "summary.json says why) or, for check, the reference is infeasible; {} invalid input "
      "(arguments, config, CSV): nothing is written; {} internal error (unexpected exception): "
      "nothing is written.",
      exit_status(ExitCode::kOk), exit_status(ExitCode::kRunFailed),
      exit_status(ExitCode::kInvalidInput), exit_status(ExitCode::kInternalError));
}

}  // namespace hydrosteer::app
