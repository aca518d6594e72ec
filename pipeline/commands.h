// The `softcrystal` subcommands.  Each registers its options on the CLI11
// app and returns the action to run; main() maps errors to exit codes
// (0 ok, 2 bad input, 1 numerical failure).
#pragma once

#include <CLI/CLI.hpp>

#include <functional>

namespace softcrystal
{
  using Action = std::function<int()>;

  /// Each adds one subcommand to `app` and sets `action` when it is chosen.
  void add_check_command(CLI::App &app, Action &action);
  void add_fit_command(CLI::App &app, Action &action);
  void add_calibrate_command(CLI::App &app, Action &action);
  void add_dem_command(CLI::App &app, Action &action);
  void add_em_command(CLI::App &app, Action &action);
  void add_run_command(CLI::App &app, Action &action);
  void add_contact_command(CLI::App &app, Action &action);
  void add_table_command(CLI::App &app, Action &action);
  void add_study_command(CLI::App &app, Action &action);
  void add_fe_crystal_command(CLI::App &app, Action &action);
  void add_bands_command(CLI::App &app, Action &action);
} // namespace softcrystal
