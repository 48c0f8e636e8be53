#pragma once
// A real child process for scenario tests: started from an argument list,
// its standard output read through a pipe (the first line is its ready
// line), its standard error written to a file; killed when the test is done.

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace midsize::test {

class ChildProcess {
 public:
  ChildProcess(std::vector<std::string> argv, std::string stderr_path)
      : stderr_path_(std::move(stderr_path)) {
    int out[2];
    if (::pipe(out) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(out[1], STDOUT_FILENO);
      const int err = ::open(stderr_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(err, STDERR_FILENO);
      ::close(out[0]);
      std::vector<char*> args;
      for (auto& a : argv) args.push_back(a.data());
      args.push_back(nullptr);
      ::execv(args[0], args.data());
      std::_Exit(127);
    }
    ::close(out[1]);
    out_ = ::fdopen(out[0], "r");
    char line[1024];
    if (out_ != nullptr && std::fgets(line, sizeof line, out_) != nullptr) first_line_ = line;
  }
  ~ChildProcess() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (out_ != nullptr) std::fclose(out_);
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  /// The first line the process wrote to standard output ("" if it wrote none).
  const std::string& first_line() const { return first_line_; }
  /// The value after `key` on the first line, up to the next space.
  std::string field(const std::string& key) const {
    const auto at = first_line_.find(key);
    if (at == std::string::npos) return "";
    const auto start = at + key.size();
    const auto end = first_line_.find_first_of(" \n", start);
    return first_line_.substr(start, end - start);
  }
  /// Everything written to standard error so far.
  std::string stderr_text() const {
    std::ifstream in(stderr_path_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  /// Sends SIGTERM and waits; the exit status, or -1 on timeout.
  int terminate(std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    ::kill(pid_, SIGTERM);
    return wait_exit(timeout);
  }
  /// Waits for the process to exit by itself: its exit status (128 + signal
  /// when killed), or -1 on timeout.
  int wait_exit(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        exited_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return -1;
  }
  /// The rest of standard output (read to the end: call after the exit).
  std::string rest_of_stdout() {
    std::string s;
    char line[4096];
    while (out_ != nullptr && std::fgets(line, sizeof line, out_) != nullptr) s += line;
    return s;
  }

 private:
  std::string stderr_path_;
  pid_t pid_ = -1;
  bool exited_ = false;
  FILE* out_ = nullptr;
  std::string first_line_;
};

}  // namespace midsize::test
