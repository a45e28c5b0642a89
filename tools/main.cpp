// damprig: the command-line tool. Each subcommand lives in its own <name>_command.cpp.
#include <CLI/CLI.hpp>
#include <iostream>

#include "cli_support.hpp"
#include "damprig/core/error.hpp"
#include "damprig/core/version.hpp"

int main(int argc, char** argv) {
  using namespace damprig::tools;
  CLI::App app{"damprig: particle-damper test-rig toolkit (free-decay analysis, rig reduction)"};
  app.set_version_flag(
      "--version",
      std::string("damprig ") + damprig::version() + " (commit " + damprig::git_commit() + ")");
  app.require_subcommand(1);
  int exit_code = kSuccess;
  register_hilbert_command(app, exit_code);
  register_hvd_command(app, exit_code);
  register_decay_command(app, exit_code);
  register_synth_command(app, exit_code);
  register_calibrate_command(app, exit_code);
  register_beam_command(app, exit_code);
  register_reduce_command(app, exit_code);
  register_plot_command(app, exit_code);
  register_report_command(app, exit_code);
  register_import_command(app, exit_code);
  register_characterize_command(app, exit_code);
  register_dem_command(app, exit_code);
  // A first word that names no command is said so, with the commands there are (CLI11 would say
  // only that a subcommand is required).
  if (argc > 1 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      names += (names.empty() ? "" : ", ") + sub->get_name();
      known = known || sub->get_name() == argv[1];
    }
    if (!known) {
      std::cerr << "damprig: error: no command '" << argv[1] << "' (commands: " << names
                << "; damprig --help)\n";
      return kBadUsage;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kSuccess : kBadUsage;
  } catch (const damprig::Error& e) {
    std::cerr << "damprig: error: " << e.what() << "\n";
    return kBadInput;
  } catch (const std::exception& e) {
    std::cerr << "damprig: internal error: " << e.what() << "\n";
    return 4;
  }
  return exit_code;
}
