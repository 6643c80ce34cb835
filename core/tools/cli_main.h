// The exit-code convention of the command-line tools (CLI11): 0 done; 1 the work failed, with a
// message naming what; 2 the arguments are wrong, with the message and a usage line.
#pragma once

#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>
#include <system_error>
#include <vector>

namespace de {

// Element ids as an option gives them ("1,5,9"): decimal integers from 0 to 2⁶⁴ − 1, nothing
// else ("-1" once became 2⁶⁴ − 1, "1.5" became 1, and large ids lost digits through double).
inline std::vector<std::uint64_t> parse_element_ids(const std::string& list, const std::string& option) {
  std::vector<std::uint64_t> ids;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    const std::string item = list.substr(start, comma - start);
    std::uint64_t id = 0;
    const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), id);
    if (item.empty() || item[0] == '+' || ec != std::errc() || end != item.data() + item.size())
      throw CLI::ValidationError(option, "'" + item + "' is not an element id (an integer from 0 to 18446744073709551615)");
    ids.push_back(id);
    start = comma + 1;
  }
  return ids;
}

// A file a tool reads or writes, with the option that names it ("the input", "-o").
struct NamedFile {
  std::string option, path;
};

// Refuses (as a usage error) two of `files` that are one file: the same path once normalised,
// or, where both exist, the same file on disk (a hard link, a symlink, "./x" and "x"). Writing
// an output over an input would destroy it (a DNS field that took hours) and exit 0.
inline void check_distinct_files(const std::vector<NamedFile>& files) {
  namespace fs = std::filesystem;
  for (std::size_t i = 0; i < files.size(); ++i)
    for (std::size_t j = i + 1; j < files.size(); ++j) {
      const NamedFile &a = files[i], &b = files[j];
      if (a.path.empty() || b.path.empty()) continue;
      std::error_code ec;
      const bool same = fs::absolute(a.path, ec).lexically_normal() == fs::absolute(b.path, ec).lexically_normal() ||
                        (fs::exists(a.path, ec) && fs::exists(b.path, ec) && fs::equivalent(a.path, b.path, ec));
      if (same) throw CLI::ValidationError(a.option + " and " + b.option + " name the same file (" + b.path + ")");
    }
}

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
