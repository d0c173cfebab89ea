#include "bench/report/chromium.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <thread>

#include "bench/io/files.hpp"
#include "common/child_process.hpp"

namespace calbench::report {
namespace fs = std::filesystem;

std::optional<fs::path> find_chromium() {
  if (const char* forced = std::getenv("CALBENCH_CHROMIUM")) {
    if (*forced == '\0') return std::nullopt;
    return fs::path(forced);
  }
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
    std::size_t start = 0;
    while (start <= dirs.size()) {
      const auto end = std::min(dirs.find(':', start), dirs.size());
      const fs::path candidate = fs::path(dirs.substr(start, end - start)) / name;
      if (end > start && ::access(candidate.c_str(), X_OK) == 0) return candidate;
      start = end + 1;
    }
  }
  return std::nullopt;
}

namespace {

std::string tail_of(const fs::path& file, std::size_t n) {
  std::error_code ec;
  if (!fs::exists(file, ec)) return {};
  const std::string text = io::read_file(file);
  return text.size() > n ? text.substr(text.size() - n) : text;
}

}  // namespace

BrowserRun run_headless(const fs::path& chromium, const std::vector<std::string>& args, const fs::path& html,
                        double timeout_seconds) {
  static int counter = 0;
  const fs::path work = fs::temp_directory_path() /
                        ("calbench-chromium-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  fs::remove_all(work);
  fs::create_directories(work);
  // Every host resolves to nowhere: the page and Chromium's own services cannot fetch anything.
  std::vector<std::string> argv{"--headless",
                                "--no-sandbox",
                                "--disable-gpu",
                                "--no-first-run",
                                "--no-default-browser-check",
                                "--disable-extensions",
                                "--disable-background-networking",
                                "--disable-component-update",
                                "--disable-sync",
                                "--host-resolver-rules=MAP * ~NOTFOUND",
                                "--user-data-dir=" + (work / "profile").string()};
  argv.insert(argv.end(), args.begin(), args.end());
  argv.push_back("file://" + fs::absolute(html).string());
  const fs::path out_file = work / "stdout", err_file = work / "stderr";
  common::SpawnOptions o;
  o.stdin_file = "/dev/null";
  o.stdout_file = out_file;
  o.stderr_file = err_file;
  o.own_process_group = true;  // so a timeout kills its helpers too
  const auto child = common::spawn(chromium, argv, o);

  BrowserRun r;
  if (!child.started()) {
    r.err = "could not start " + chromium.string() + " (" + child.error + ")";
    fs::remove_all(work);
    return r;
  }
  const pid_t pid = child.pid;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_seconds);
  int status = 0;
  for (;;) {
    const pid_t w = ::waitpid(pid, &status, WNOHANG);
    if (w == pid) break;
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(-pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      r.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (!r.timed_out && WIFEXITED(status)) r.status = WEXITSTATUS(status);
  r.out = fs::exists(out_file) ? io::read_file(out_file) : std::string();
  r.err = tail_of(err_file, 4000);
  std::error_code ec;
  fs::remove_all(work, ec);
  return r;
}

void print_to_pdf(const fs::path& chromium, const fs::path& html, const fs::path& pdf) {
  const fs::path partial = pdf.string() + ".partial.pdf";
  fs::remove(partial);
  if (pdf.has_parent_path()) fs::create_directories(pdf.parent_path());
  const auto r = run_headless(chromium, {"--no-pdf-header-footer", "--print-to-pdf=" + fs::absolute(partial).string()},
                              html);
  if (r.status != 0 || !fs::exists(partial) || fs::file_size(partial) == 0) {
    std::error_code ec;
    fs::remove(partial, ec);
    throw std::runtime_error("chromium could not print " + html.string() + " to PDF" +
                             (r.timed_out ? " (timed out)" : "") + ": " + r.err.substr(r.err.size() > 600 ? r.err.size() - 600 : 0));
  }
  fs::rename(partial, pdf);
}

std::string dump_dom(const fs::path& chromium, const fs::path& html, int virtual_time_ms) {
  const auto r = run_headless(chromium, {"--virtual-time-budget=" + std::to_string(virtual_time_ms), "--dump-dom"}, html);
  if (r.status != 0 || r.out.empty())
    throw std::runtime_error("chromium could not load " + html.string() + (r.timed_out ? " (timed out)" : "") + ": " +
                             r.err.substr(r.err.size() > 600 ? r.err.size() - 600 : 0));
  return r.out;
}

}  // namespace calbench::report
