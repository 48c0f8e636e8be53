#pragma once
// Runs a real midsize-server process for scenario tests: starts it with
// --port 0, waits for its ready line, and ends it when the test is done.

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "child_process.hpp"

namespace midsize::test {

class ServerProcess {
 public:
  /// `match_yaml` is written to a temporary file and passed as --config;
  /// `launcher` runs the server (e.g. a shell that sets a limit first).
  explicit ServerProcess(const std::string& match_yaml, std::vector<std::string> args = {},
                         const std::vector<std::string>& launcher = {}) {
    static int counter = 0;
    const auto dir =
        std::filesystem::temp_directory_path() /
        ("midsize_server_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::create_directories(dir);
    config_ = (dir / "match.yaml").string();
    std::ofstream(config_) << match_yaml;
    args.insert(args.begin(), {std::string(MIDSIZE_BIN_DIR) + "/midsize-server", "--config",
                               config_, "--port", "0", "--refbox-port0", "0", "--refbox-port1", "0",
                               "--record-dir", (dir / "matches").string(), "--log-level", "info"});
    args.insert(args.begin(), launcher.begin(), launcher.end());
    proc_ = std::make_unique<ChildProcess>(std::move(args), (dir / "server.log").string());
    const std::string listen = proc_->field("listen=");
    if (listen.empty()) return;
    port_ = static_cast<std::uint16_t>(std::stoi(listen.substr(listen.rfind(':') + 1)));
    tokens_[0] = proc_->field("token0=");
    tokens_[1] = proc_->field("token1=");
    control_token_ = proc_->field("control_token=");
    referee_token_ = proc_->field("referee_token=");
    refbox_ports_[0] = static_cast<std::uint16_t>(std::stoi("0" + proc_->field("refbox0=")));
    refbox_ports_[1] = static_cast<std::uint16_t>(std::stoi("0" + proc_->field("refbox1=")));
    log_path_ = proc_->field("log=");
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
  pid_t pid() const { return proc_->pid(); }
  const std::string& ready_line() const { return proc_->first_line(); }
  /// Everything the server has logged so far.
  std::string log() const { return proc_->stderr_text(); }
  /// Sends SIGTERM and waits; returns the exit status, or -1 on timeout.
  int terminate(std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    return proc_->terminate(timeout);
  }
  /// Waits for the process to exit by itself; -1 on timeout.
  int wait_exit(std::chrono::milliseconds timeout) { return proc_->wait_exit(timeout); }
  /// The rest of the server's standard output (after it exited).
  std::string rest_of_stdout() { return proc_->rest_of_stdout(); }
  /// After the server exited: the log's final name (with the score), from its last line.
  std::string final_log_path() {
    const std::string out = rest_of_stdout();
    const auto at = out.find("midsize-server: log ");
    if (at == std::string::npos) return log_path_;
    return out.substr(at + 20, out.find('\n', at) - at - 20);
  }

 private:
  std::unique_ptr<ChildProcess> proc_;
  std::string config_;
  std::uint16_t port_ = 0;
  std::string tokens_[2];
  std::string control_token_;
  std::string referee_token_;
  std::string log_path_;
  std::uint16_t refbox_ports_[2] = {0, 0};
};

}  // namespace midsize::test
