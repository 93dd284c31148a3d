// vantage: the planning CLI. Thin: parses arguments and hands over to core/ and formats/.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli/commands.h"
#include "cli/review_commands.h"
#include "core/common/errors.h"
#include "core/common/interrupt.h"

int main(int argc, char** argv) {
  CLI::App app{"vantage: plan, simulate and review UAV inspection missions"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("vantage ") + VANTAGE_VERSION);
  std::vector<vantage::CommandRunner> commands;
  commands.push_back(vantage::AddPlanCommand(app));
  commands.push_back(vantage::AddValidateCommand(app));
  commands.push_back(vantage::AddDiffCommand(app));
  commands.push_back(vantage::AddShowCommand(app));
  commands.push_back(vantage::AddSimCommand(app));
  commands.push_back(vantage::AddRenderCommand(app));
  commands.push_back(vantage::AddScenarioCommand(app));
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr,
                 "vantage: error: %s\nRun 'vantage --help' or 'vantage <command> --help'.\n",
                 e.what());
    return 2;
  }
  vantage::InstallInterruptHandlers();
  try {
    for (const auto& run : commands) {
      const int code = run();
      if (code >= 0) return code;
    }
  } catch (const vantage::Interrupted&) {
    std::fprintf(stderr, "vantage: interrupted (signal %d); nothing was written\n",
                 vantage::InterruptSignal());
    return 128 + vantage::InterruptSignal();
  } catch (const vantage::InputError& e) {
    if (e.file().empty()) {
      std::fprintf(stderr, "vantage: error: %s\n", e.what());
    } else {
      std::fprintf(stderr, "vantage: error: %s: %s\n", e.file().c_str(), e.what());
    }
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vantage: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}
