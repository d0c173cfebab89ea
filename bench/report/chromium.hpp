#pragma once
// Headless Chromium, the report's PDF printer and the browser its test loads it in. Each call is a
// child process with a fresh profile folder (removed afterwards) and every host mapped to nowhere,
// so nothing it does can reach the network or leave state behind.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace calbench::report {

/// $CALBENCH_CHROMIUM if set (empty: none, to test the fallback), else the first of chromium,
/// chromium-browser, google-chrome found on PATH.
std::optional<std::filesystem::path> find_chromium();

struct BrowserRun {
  int status = -1;   ///< exit status; -1 if it was killed or did not start
  bool timed_out = false;
  std::string out;   ///< standard output (the DOM, for --dump-dom)
  std::string err;   ///< standard error (the last 4000 characters)
};

/// Runs `chromium --headless ... ARGS file://HTML`, killed after `timeout_seconds`.
BrowserRun run_headless(const std::filesystem::path& chromium, const std::vector<std::string>& args,
                        const std::filesystem::path& html, double timeout_seconds = 180);

/// Prints `html` to `pdf` (A4, no header or footer), through a temporary file and a rename.
/// Throws std::runtime_error with Chromium's message if no PDF came out.
void print_to_pdf(const std::filesystem::path& chromium, const std::filesystem::path& html,
                  const std::filesystem::path& pdf);

/// The DOM after the page loaded and its scripts ran (up to `virtual_time_ms` of virtual time).
std::string dump_dom(const std::filesystem::path& chromium, const std::filesystem::path& html,
                     int virtual_time_ms = 5000);

}  // namespace calbench::report
