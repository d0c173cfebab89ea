#pragma once
// Child processes and folder locks, as the campaign runner, its MPI workers, `gap validate --jobs`
// and the report's Chromium check use them: one place for fork/exec, the redirections, the
// parent-death signal, waits that survive EINTR, and flock.
//
// spawn() prepares everything before fork(); after it the child makes only async-signal-safe calls
// (the parent may have threads). Whether exec itself worked comes back through a close-on-exec
// pipe, so a program that cannot be started is an error of spawn(), not an exit status 127 that
// looks like the program's own.
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace calbench::common {

struct SpawnOptions {
  /// Where the child's standard streams go: a file (truncated, created 0644), or empty to keep the
  /// parent's. stdin_file "/dev/null" detaches it from the terminal.
  std::filesystem::path stdin_file, stdout_file, stderr_file;
  bool die_with_parent = false;    ///< SIGKILL when the parent dies, however it dies (PR_SET_PDEATHSIG)
  bool own_process_group = false;  ///< a group of its own, so kill(-pid) ends its helpers too
};

struct Spawned {
  pid_t pid = -1;     ///< -1: not started, see `error`
  std::string error;  ///< why it was not started
  bool started() const { return pid > 0; }
};

/// Starts `program` with `arguments` (argv[1...]) and does not wait.
inline Spawned spawn(const std::filesystem::path& program, const std::vector<std::string>& arguments,
                     const SpawnOptions& options = {}) {
  std::vector<std::string> storage{program.string()};
  storage.insert(storage.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (auto& a : storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string in = options.stdin_file.string(), out = options.stdout_file.string(),
                    err = options.stderr_file.string();
  int report[2];
  if (::pipe2(report, O_CLOEXEC) != 0) return {-1, "cannot create a pipe: " + std::string(std::strerror(errno))};
  const pid_t parent = ::getpid();
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int e = errno;
    ::close(report[0]);
    ::close(report[1]);
    return {-1, "fork failed: " + std::string(std::strerror(e))};
  }
  if (pid == 0) {
    ::close(report[0]);
    auto fail = [&](int e) {
      (void)!::write(report[1], &e, sizeof e);
      ::_exit(127);
    };
    if (options.die_with_parent) {
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) ::_exit(127);  // the parent died before the line above
    }
    if (options.own_process_group) ::setpgid(0, 0);
    const std::pair<const std::string*, int> streams[] = {{&in, STDIN_FILENO}, {&out, STDOUT_FILENO}, {&err, STDERR_FILENO}};
    for (const auto& [file, fd] : streams) {
      if (file->empty()) continue;
      const int flags = fd == STDIN_FILENO ? O_RDONLY : O_WRONLY | O_CREAT | O_TRUNC;
      const int f = ::open(file->c_str(), flags, 0644);
      if (f < 0 || ::dup2(f, fd) < 0) fail(errno);
      if (f != fd) ::close(f);
    }
    ::execv(argv[0], argv.data());
    fail(errno);
  }
  ::close(report[1]);
  int child_errno = 0;
  ssize_t got;
  do got = ::read(report[0], &child_errno, sizeof child_errno);
  while (got < 0 && errno == EINTR);
  ::close(report[0]);
  if (got == static_cast<ssize_t>(sizeof child_errno)) {
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    return {-1, "cannot start " + program.string() + ": " + std::strerror(child_errno)};
  }
  return {pid, {}};
}

/// Waits for `pid`; its waitpid status, or nullopt if waitpid failed (not a child of ours).
inline std::optional<int> wait_for(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return std::nullopt;
  return status;
}

/// Waits for any child; its pid and waitpid status, or nullopt when there is none (ECHILD) or
/// waitpid failed otherwise.
inline std::optional<std::pair<pid_t, int>> wait_any() {
  int status = 0;
  pid_t pid;
  while ((pid = ::waitpid(-1, &status, 0)) < 0)
    if (errno != EINTR) return std::nullopt;
  return std::make_pair(pid, status);
}

/// "exit status N" or "killed by signal N", as a waitpid status says.
inline std::string exit_text(int status) {
  if (WIFSIGNALED(status)) return "killed by signal " + std::to_string(WTERMSIG(status));
  return "exit status " + std::to_string(WEXITSTATUS(status));
}

/// An exclusive, non-blocking flock on `file` (created if missing), released when destroyed or
/// when the process dies, however it dies. By default the descriptor is close-on-exec, so children
/// started afterwards do not hold the lock; with `shared_with_children` they inherit it, and the
/// lock lasts until the last of them has ended too (for children that work in the locked folder
/// and may outlive their parent). Check opened() and held().
class FileLock {
 public:
  explicit FileLock(const std::filesystem::path& file, bool shared_with_children = false) {
    fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | (shared_with_children ? 0 : O_CLOEXEC), 0644);
    if (fd_ >= 0 && ::flock(fd_, LOCK_EX | LOCK_NB) == 0) held_ = true;
  }
  ~FileLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;
  bool opened() const { return fd_ >= 0; }
  bool held() const { return held_; }  ///< false: another process holds it (or it could not be opened)

 private:
  int fd_ = -1;
  bool held_ = false;
};

}  // namespace calbench::common
