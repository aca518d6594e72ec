// Starting another program without a shell (see process.h).
#include "common/process.h"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

extern char **environ;

namespace softcrystal
{
  std::string ProcessResult::last_line() const
  {
    std::size_t end = output.find_last_not_of(" \t\r\n");
    if (end == std::string::npos)
      return "";
    const std::size_t begin = output.rfind('\n', end);
    return output.substr(begin == std::string::npos ? 0 : begin + 1,
                         end + 1 - (begin == std::string::npos ? 0 : begin + 1));
  }

  ProcessResult run_process(const std::vector<std::string> &argv)
  {
    ProcessResult result;
    if (argv.empty())
      {
        result.start_error = "no program named";
        return result;
      }
    int channel[2];
    if (pipe2(channel, O_CLOEXEC) != 0)
      {
        result.start_error = std::strerror(errno);
        return result;
      }
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, channel[1], STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions, channel[1], STDERR_FILENO);
    posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);

    std::vector<char *> arguments;
    for (const std::string &word : argv)
      arguments.push_back(const_cast<char *>(word.c_str()));
    arguments.push_back(nullptr);

    pid_t     pid = 0;
    const int status =
        posix_spawnp(&pid, arguments[0], &actions, nullptr, arguments.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    close(channel[1]);
    if (status != 0)
      {
        close(channel[0]);
        result.start_error = std::strerror(status);
        return result;
      }
    result.started = true;
    char buffer[4096];
    for (;;)
      {
        const ssize_t got = read(channel[0], buffer, sizeof buffer);
        if (got > 0)
          result.output.append(buffer, static_cast<std::size_t>(got));
        else if (got == 0 || errno != EINTR)
          break;
      }
    close(channel[0]);
    int wait_status = 0;
    while (waitpid(pid, &wait_status, 0) < 0 && errno == EINTR)
      {
      }
    if (WIFEXITED(wait_status))
      result.exit_code = WEXITSTATUS(wait_status);
    else if (WIFSIGNALED(wait_status))
      result.exit_code = 128 + WTERMSIG(wait_status);
    return result;
  }
} // namespace softcrystal
