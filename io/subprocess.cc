#include "io/subprocess.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#ifdef __linux__
#include <sys/prctl.h>
#endif

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "io/error.h"
#include "io/stopwatch.h"

namespace flue::io {
namespace {

bool IsExecutable(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(path.c_str(), X_OK) == 0;
}

class Fd {
 public:
  explicit Fd(int fd = -1) : fd_(fd) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() { Close(); }
  int get() const { return fd_; }
  void Close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_;
};

// Splits output into lines at '\n' and '\r' (progress bars rewrite one line).
class LineSplitter {
 public:
  LineSplitter(const OutputLineCallback& on_line, std::string* last)
      : on_line_(on_line), last_(last) {}
  void Add(const char* data, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      if (data[i] == '\n' || data[i] == '\r') {
        Emit();
      } else {
        line_ += data[i];
      }
    }
  }
  void Emit() {
    if (line_.empty()) return;
    *last_ = line_;
    if (on_line_) on_line_(line_);
    line_.clear();
  }

 private:
  const OutputLineCallback& on_line_;
  std::string* last_;
  std::string line_;
};

[[noreturn]] void ExecChild(const std::string& path, const std::vector<std::string>& argv,
                            int out_fd, int error_fd) {
  ::setpgid(0, 0);
#ifdef __linux__
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
#endif
  ::dup2(out_fd, STDOUT_FILENO);
  ::dup2(out_fd, STDERR_FILENO);
  const int null_fd = ::open("/dev/null", O_RDONLY);
  if (null_fd >= 0) ::dup2(null_fd, STDIN_FILENO);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  ::execv(path.c_str(), args.data());
  const int e = errno;
  [[maybe_unused]] const ssize_t w = ::write(error_fd, &e, sizeof e);
  ::_exit(127);
}

ProcessResult Finish(int status, ProcessResult result) {
  if (WIFEXITED(status)) {
    result.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    result.signal = WTERMSIG(status);
  }
  return result;
}

// SIGTERM to the group, SIGKILL after the grace period; reaps the child.
void StopGroup(pid_t pid, double grace_s) {
  ::kill(-pid, SIGTERM);
  const auto start = std::chrono::steady_clock::now();
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (SecondsSince(start) > grace_s) {
      ::kill(-pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(-pid, SIGKILL);  // grandchildren that ignored SIGTERM
}

}  // namespace

std::string FindProgram(const std::string& name) {
  if (name.empty()) return {};
  if (name.find('/') != std::string::npos) return IsExecutable(name) ? name : std::string();
  const char* path = std::getenv("PATH");
  std::string dirs = path != nullptr ? path : "/usr/local/bin:/usr/bin:/bin";
  std::size_t begin = 0;
  while (begin <= dirs.size()) {
    std::size_t end = dirs.find(':', begin);
    if (end == std::string::npos) end = dirs.size();
    // An empty PATH entry means the current folder.
    std::string candidate = end > begin ? dirs.substr(begin, end - begin) : std::string(1, '.');
    candidate += '/';
    candidate += name;
    if (IsExecutable(candidate)) return candidate;
    begin = end + 1;
  }
  return {};
}

ProcessResult RunProcess(const ProcessOptions& options, const OutputLineCallback& on_line,
                         const KeepGoingCallback& keep_going) {
  if (options.argv.empty()) throw InputError("no program to run");
  const std::string path = FindProgram(options.argv[0]);
  if (path.empty())
    throw InputError(options.argv[0] + ": program not found (not in PATH or not executable)");
  Fd log(options.log_path.empty()
             ? -1
             : ::open(options.log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644));
  if (!options.log_path.empty() && log.get() < 0)
    throw IoError(options.log_path + ": cannot open the log: " + std::strerror(errno));
  int out_pipe[2], error_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0 || ::pipe2(error_pipe, O_CLOEXEC) != 0)
    throw IoError(std::string("cannot create a pipe: ") + std::strerror(errno));
  Fd out_read(out_pipe[0]), out_write(out_pipe[1]);
  Fd error_read(error_pipe[0]), error_write(error_pipe[1]);
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid < 0) throw IoError(std::string("cannot start ") + path + ": " + std::strerror(errno));
  if (pid == 0) ExecChild(path, options.argv, out_write.get(), error_write.get());
  ::setpgid(pid, pid);
  out_write.Close();
  error_write.Close();
  int exec_errno = 0;
  if (::read(error_read.get(), &exec_errno, sizeof exec_errno) == sizeof exec_errno) {
    ::waitpid(pid, nullptr, 0);
    throw InputError(path + ": cannot execute: " + std::strerror(exec_errno));
  }

  ProcessResult result;
  LineSplitter lines(on_line, &result.last_line);
  const auto stop = [&] {
    StopGroup(pid, options.grace_s);
    throw Cancelled();
  };
  char buffer[8192];
  int status = 0;
  bool reaped = false;
  for (;;) {
    pollfd p{out_read.get(), POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(1000 * options.poll_s));
    if (ready > 0) {
      const ssize_t n = ::read(out_read.get(), buffer, sizeof buffer);
      if (n <= 0) break;  // EOF: every writer closed its end
      if (log.get() >= 0 && ::write(log.get(), buffer, static_cast<std::size_t>(n)) != n) {
        StopGroup(pid, options.grace_s);
        throw IoError(options.log_path + ": cannot write the log: " + std::strerror(errno));
      }
      lines.Add(buffer, static_cast<std::size_t>(n));
    } else if (::waitpid(pid, &status, WNOHANG) == pid) {
      // The program ended but something it started still holds the pipe.
      reaped = true;
      break;
    }
    if (keep_going && !keep_going()) stop();
  }
  lines.Emit();
  if (!reaped) ::waitpid(pid, &status, 0);
  result.seconds = SecondsSince(start);
  return Finish(status, result);
}

}  // namespace flue::io
