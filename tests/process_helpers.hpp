#pragma once
// Starting a tool as a child process for the tests that signal it mid-run (interruption tests).
#include <fcntl.h>
#include <unistd.h>

#include <string>
#include <vector>

namespace sp::test {

// Starts `args[0]` with `args`, stdout and stderr into `log`; returns the child's pid (127 exit: not started).
inline pid_t spawn_logged(const std::vector<std::string>& args, const std::string& log) {
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::execv(argv[0], const_cast<char* const*>(argv.data()));
    ::_exit(127);
  }
  return pid;
}

}  // namespace sp::test
