// Subcommands of `cutpoint` register themselves here, one file each, so
// adding a command never edits main.cpp.
#pragma once
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace cutpoint::app {

// `setup` adds a subcommand to `root`; its callback returns the exit status
// through `exit_code`.
using CommandSetup = std::function<void(CLI::App& root, int& exit_code)>;

struct CommandEntry {
  std::string name;
  int order;
  CommandSetup setup;
};

std::vector<CommandEntry>& commandRegistry();

struct CommandRegistrar {
  CommandRegistrar(std::string name, int order, CommandSetup setup) {
    commandRegistry().push_back({std::move(name), order, std::move(setup)});
  }
};

}  // namespace cutpoint::app
