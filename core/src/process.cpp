#include "pitlab/core/process.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <fmt/format.h>

#include "pitlab/core/error.hpp"

extern char** environ;

namespace pitlab {

ProcessResult run_process(const std::vector<std::string>& argv, const ProcessOptions& o) {
  if (argv.empty()) throw Error("run_process: no program given");
  std::vector<std::string> args = argv;
  std::vector<char*> cargv;
  for (auto& a : args) cargv.push_back(a.data());
  cargv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  struct Cleanup {
    posix_spawn_file_actions_t* a;
    int fds[2] = {-1, -1};
    ~Cleanup() {
      posix_spawn_file_actions_destroy(a);
      for (int fd : fds)
        if (fd >= 0) ::close(fd);
    }
  } cleanup{&actions};
  if (!o.cwd.empty()) posix_spawn_file_actions_addchdir_np(&actions, o.cwd.c_str());
  const bool capture = o.output.empty() && o.capture;
  if (!o.output.empty()) {
    // Opened here, not by the child: a failure is this process's error with the file's name.
    const int fd = ::open(o.output.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) throw Error(fmt::format("{}: cannot write the output of {}", o.output.string(), argv[0]));
    cleanup.fds[0] = fd;
    posix_spawn_file_actions_adddup2(&actions, fd, 1);
    posix_spawn_file_actions_adddup2(&actions, fd, 2);
  } else if (capture) {
    // Close-on-exec: a program started by another thread at the same moment must not inherit the
    // pipe (it would hold it open, and the read below would wait for that program too).
    if (::pipe2(cleanup.fds, O_CLOEXEC) != 0) throw Error(fmt::format("cannot create a pipe for {}", argv[0]));
    posix_spawn_file_actions_adddup2(&actions, cleanup.fds[1], 1);
    posix_spawn_file_actions_adddup2(&actions, cleanup.fds[1], 2);
  }
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, cargv[0], &actions, nullptr, cargv.data(), environ);
  ProcessResult r;
  if (rc != 0) {
    r.exit_code = 127;
    return r;
  }
  if (capture) {
    ::close(cleanup.fds[1]);
    cleanup.fds[1] = -1;
    char buf[4096];
    for (;;) {
      const ssize_t n = ::read(cleanup.fds[0], buf, sizeof buf);
      if (n > 0) r.output.append(buf, static_cast<std::size_t>(n));
      else if (n == 0 || errno != EINTR) break;
    }
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  return r;
}

}  // namespace pitlab
