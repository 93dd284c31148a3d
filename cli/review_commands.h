#pragma once
// The review commands (docs/review.md): validate, diff and show. Same contract as
// cli/commands.h.

#include "cli/commands.h"

namespace vantage {

CommandRunner AddValidateCommand(CLI::App& app);
CommandRunner AddDiffCommand(CLI::App& app);
CommandRunner AddShowCommand(CLI::App& app);

}  // namespace vantage
