#pragma once

#include <CLI/CLI.hpp>

namespace vantage {

/// Each subcommand registers its options on `app` and returns the function that runs it.
/// The function returns the process exit code; input errors throw InputError.
using CommandRunner = std::function<int()>;

CommandRunner AddPlanCommand(CLI::App& app);
CommandRunner AddSimCommand(CLI::App& app);
CommandRunner AddRenderCommand(CLI::App& app);
CommandRunner AddScenarioCommand(CLI::App& app);

}  // namespace vantage
