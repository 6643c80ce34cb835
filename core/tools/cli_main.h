// The exit-code convention of the command-line tools (CLI11): 0 done; 1 the work failed, with a
// message naming what; 2 the arguments are wrong, with the message and a usage line.
#pragma once

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <string>

namespace de {

template <class Body>
int run_cli(CLI::App& app, int argc, char** argv, const std::string& usage, Body&& body) {
  try {
    app.parse(argc, argv);
    return body();
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {  // also what the body throws for a bad combination
    std::cerr << app.get_name() << ": " << e.what() << "\nusage: " << usage << " (" << app.get_name() << " --help)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << app.get_name() << ": " << e.what() << "\n";
    return 1;
  }
}

}  // namespace de
