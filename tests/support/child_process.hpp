#pragma once
// One of the project's executables started as a child process that a test can signal or kill
// (the kill and checkpoint tests): in a folder, its output appended to log.txt there.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

namespace dem::testing {

// Starts exe with args in dir (output to dir/log.txt), returns its pid.
inline pid_t start_process(const std::filesystem::path& dir, const std::string& exe, const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (chdir(dir.c_str()) != 0) _exit(127);
    if (!freopen("log.txt", "a", stdout) || !freopen("log.txt", "a", stderr)) _exit(127);
    std::vector<char*> argv;
    std::string program = exe;
    argv.push_back(program.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

// Waits for the process to end: its exit code, or -1 when a signal ended it.
inline int wait_for_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace dem::testing
