#include "monitor/alert.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>

extern char** environ;

namespace lyapcert::monitor {

AlertRunner::~AlertRunner() { Reap(); }

std::string AlertRunner::Run(const std::map<std::string, std::string>& variables) {
  // The environment is built before spawning: nothing but exec happens in
  // the child, which matters with the dashboard's threads running.
  std::vector<std::string> entries;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry(*e);
    const std::string name = entry.substr(0, entry.find('='));
    if (variables.count(name) == 0) entries.push_back(entry);
  }
  for (const auto& [name, value] : variables) entries.push_back(name + "=" + value);
  std::vector<char*> envp;
  for (std::string& entry : entries) envp.push_back(entry.data());
  envp.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, STDERR_FILENO, STDOUT_FILENO);
  std::string sh = "/bin/sh", dash_c = "-c", command = command_;
  char* argv[] = {sh.data(), dash_c.data(), command.data(), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, "/bin/sh", &actions, nullptr, argv, envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return std::string("cannot run the on_alert command: ") + std::strerror(rc);
  children_.push_back(pid);
  return {};
}

std::vector<std::string> AlertRunner::Reap() {
  std::vector<std::string> notes;
  for (std::size_t i = 0; i < children_.size();) {
    int status = 0;
    const pid_t done = ::waitpid(children_[i], &status, WNOHANG);
    if (done == 0) {
      ++i;
      continue;
    }
    if (done > 0 && WIFEXITED(status) && WEXITSTATUS(status) != 0) {
      notes.push_back("on_alert command exited with status " + std::to_string(WEXITSTATUS(status)));
    } else if (done > 0 && WIFSIGNALED(status)) {
      notes.push_back("on_alert command killed by signal " + std::to_string(WTERMSIG(status)));
    }
    children_.erase(children_.begin() + static_cast<std::ptrdiff_t>(i));
  }
  return notes;
}

}  // namespace lyapcert::monitor
