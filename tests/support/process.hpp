#pragma once

// Tests that run the navgraph binary: a free loopback port, a child process with its
// stderr in a log file, and its exit code. NAVGRAPH_BINARY is set by navgraph_add_test.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace navgraph::testing_support {

// A port the kernel has just handed out on 127.0.0.1 (SOCK_DGRAM or SOCK_STREAM).
inline uint16_t FreePort(int type) {
  const int fd = socket(AF_INET, type, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  close(fd);
  return ntohs(a.sin_port);
}

// Runs `navgraph args...` with stderr to `log` and stdout to /dev/null.
inline pid_t Spawn(const std::vector<std::string>& args, const std::filesystem::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (!freopen(log.c_str(), "w", stderr) || !freopen("/dev/null", "w", stdout)) _exit(126);
    std::vector<char*> argv{const_cast<char*>(NAVGRAPH_BINARY)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(NAVGRAPH_BINARY, argv.data());
    _exit(127);
  }
  return pid;
}

// The child's exit code; -1 if it did not exit normally.
inline int Wait(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// What a finished child process printed and returned.
struct RunResult {
  int code = -1;  // exit code, -1 when it did not exit normally
  std::string out, err;
};

// The whole of a (text) file, "" when it cannot be read.
inline std::string Slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs binary with args (no shell) and waits, capturing stdout and stderr in files under
// scratch (one pair per calling process: ctest runs tests as parallel processes).
inline RunResult Run(const std::string& binary, const std::vector<std::string>& args,
                     const std::filesystem::path& scratch) {
  std::filesystem::create_directories(scratch);
  const std::string tag = std::to_string(getpid());
  const std::filesystem::path out = scratch / ("stdout." + tag), err = scratch / ("stderr." + tag);
  const pid_t pid = fork();
  if (pid == 0) {
    if (!freopen(out.c_str(), "w", stdout) || !freopen(err.c_str(), "w", stderr)) _exit(126);
    std::vector<char*> argv{const_cast<char*>(binary.c_str())};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(binary.c_str(), argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, Slurp(out), Slurp(err)};
}

}  // namespace navgraph::testing_support
