#pragma once
// Runs the calbench program (or any command) in a shell for [cli] tests: its standard output,
// standard error and exit status.
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>

#include <sys/wait.h>
#include <unistd.h>

namespace calbench::test {

struct CommandResult {
  int status = -1;  ///< exit status, or -1 if the process did not exit normally
  std::string out;  ///< standard output
  std::string err;  ///< standard error
};

struct CommandOptions {
  std::string working_directory;  ///< run there (empty: the test's own working directory)
  bool merge_stderr = false;      ///< standard error into `out`, interleaved as a terminal shows it
  std::string launcher;           ///< words before the program, e.g. "mpirun -np 3 " (empty: none)
  // A constructor, so that callers may give only the first ones, {dir} or {dir, true}.
  CommandOptions(std::string directory = {}, bool merge = false, std::string launcher_words = {})
      : working_directory(std::move(directory)), merge_stderr(merge), launcher(std::move(launcher_words)) {}
};

/// Runs `arguments` appended to the calbench executable's path (CALBENCH_EXE), after the launcher if any.
inline CommandResult run_calbench(const std::string& arguments, const CommandOptions& options = {}) {
  namespace fs = std::filesystem;
  static int counter = 0;
  const fs::path err_file =
      fs::temp_directory_path() / ("calbench_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".err");
  // Built by appending: GCC 12 warns falsely (-Wrestrict) on chains of string literals and '+'.
  std::string command;
  if (!options.working_directory.empty()) command.append("cd \"").append(options.working_directory).append("\" && ");
  command.append(options.launcher).append("\"").append(CALBENCH_EXE).append("\" ").append(arguments);
  if (options.merge_stderr)
    command.append(" 2>&1");
  else
    command.append(" 2>\"").append(err_file.string()).append("\"");
  CommandResult r;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) r.out.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err_file);
  std::ostringstream ss;
  ss << in.rdbuf();
  r.err = ss.str();
  std::error_code ec;
  fs::remove(err_file, ec);
  return r;
}

/// A fresh, empty temporary folder, removed when the object goes out of scope.
struct TemporaryFolder {
  std::filesystem::path path;
  TemporaryFolder() {
    static int counter = 0;
    path = std::filesystem::temp_directory_path() /
           ("calbench_test_dir_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TemporaryFolder() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  TemporaryFolder(const TemporaryFolder&) = delete;
  TemporaryFolder& operator=(const TemporaryFolder&) = delete;
};

}  // namespace calbench::test
