#pragma once
// Runs a real midsize-server process for scenario tests: starts it with
// --port 0, waits for its ready line, and ends it when the test is done.

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace midsize::test {

class ServerProcess {
 public:
  /// `match_yaml` is written to a temporary file and passed as --config.
  ServerProcess(const std::string& match_yaml, std::vector<std::string> args) {
    static int counter = 0;
    const auto dir =
        std::filesystem::temp_directory_path() /
        ("midsize_server_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::create_directories(dir);
    config_ = (dir / "match.yaml").string();
    log_ = (dir / "server.log").string();
    std::ofstream(config_) << match_yaml;
    args.insert(args.begin(), {std::string(MIDSIZE_BIN_DIR) + "/midsize-server", "--config",
                               config_, "--port", "0", "--refbox-port0", "0", "--refbox-port1", "0",
                               "--record-dir", (dir / "matches").string(), "--log-level", "info"});
    int out[2];
    if (::pipe(out) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(out[1], STDOUT_FILENO);
      const int err = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(err, STDERR_FILENO);
      ::close(out[0]);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      std::_Exit(127);
    }
    ::close(out[1]);
    out_ = ::fdopen(out[0], "r");
    char line[1024];
    if (out_ != nullptr && std::fgets(line, sizeof line, out_) != nullptr) {
      ready_line_ = line;
      port_ = static_cast<std::uint16_t>(
          std::stoi(field("listen=").substr(field("listen=").rfind(':') + 1)));
      tokens_[0] = field("token0=");
      tokens_[1] = field("token1=");
      control_token_ = field("control_token=");
      referee_token_ = field("referee_token=");
      refbox_ports_[0] = static_cast<std::uint16_t>(std::stoi("0" + field("refbox0=")));
      refbox_ports_[1] = static_cast<std::uint16_t>(std::stoi("0" + field("refbox1=")));
      log_path_ = field("log=");
    }
  }

  ~ServerProcess() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (out_ != nullptr) std::fclose(out_);
  }

  bool ready() const { return port_ != 0; }
  std::uint16_t port() const { return port_; }
  const std::string& token(int team) const { return tokens_[team]; }
  const std::string& control_token() const { return control_token_; }
  const std::string& referee_token() const { return referee_token_; }
  std::uint16_t refbox_port(int team) const { return refbox_ports_[team]; }
  /// The match log the server writes while the match runs ("-" without one).
  const std::string& log_path() const { return log_path_; }
  /// The folder the server records into.
  std::string record_dir() const {
    return (std::filesystem::path(config_).parent_path() / "matches").string();
  }
  pid_t pid() const { return pid_; }
  const std::string& ready_line() const { return ready_line_; }

  /// Everything the server has logged so far.
  std::string log() const {
    std::ifstream in(log_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  /// Sends SIGTERM and waits; returns the exit status, or -1 on timeout.
  int terminate(std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    ::kill(pid_, SIGTERM);
    return wait_exit(timeout);
  }

  /// Waits for the process to exit by itself; -1 on timeout.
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

  /// The rest of the server's standard output (after it exited).
  std::string rest_of_stdout() {
    std::string s;
    char line[4096];
    while (out_ != nullptr && std::fgets(line, sizeof line, out_) != nullptr) s += line;
    return s;
  }

 private:
  std::string field(const std::string& key) const {
    const auto at = ready_line_.find(key);
    if (at == std::string::npos) return "";
    const auto start = at + key.size();
    const auto end = ready_line_.find_first_of(" \n", start);
    return ready_line_.substr(start, end - start);
  }

  pid_t pid_ = -1;
  bool exited_ = false;
  FILE* out_ = nullptr;
  std::string config_, log_, ready_line_;
  std::uint16_t port_ = 0;
  std::string tokens_[2];
  std::string control_token_;
  std::string referee_token_;
  std::string log_path_;
  std::uint16_t refbox_ports_[2] = {0, 0};
};

}  // namespace midsize::test
