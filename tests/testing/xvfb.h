// An Xvfb of the test's own, so a test does not depend on the caller's DISPLAY: started on a
// display number of its own (well above the ones xvfb-run -a and desktops use; other X servers
// may come and go on a shared machine), reported by Xvfb through -displayfd once it listens,
// and stopped when the object goes. Xvfb also gets SIGTERM when the test process dies without
// running destructors (a sanitizer's halt_on_error), so it cannot keep ctest's output pipe open
// until the test's timeout. Failure: ok() false and reason() says why (the test then skips).
#pragma once

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

namespace mocap::testing {

inline bool HaveProgram(const std::string& name) {
  return std::system(("command -v " + name + " >/dev/null 2>&1").c_str()) == 0;
}

class Xvfb {
 public:
  // Tries display numbers first_display + (pid * 7 + attempt * 13) % 600; sets DISPLAY.
  explicit Xvfb(int first_display = 200) {
    if (!HaveProgram("Xvfb")) {
      reason_ = "Xvfb is not installed (Debian package xvfb; scripts/setup installs it)";
      return;
    }
    for (int attempt = 0; attempt < 8 && display_.empty(); ++attempt)
      Start(first_display + static_cast<int>((getpid() * 7 + attempt * 13) % 600));
    if (!display_.empty()) setenv("DISPLAY", display_.c_str(), 1);
  }
  ~Xvfb() { Stop(); }
  Xvfb(const Xvfb&) = delete;
  Xvfb& operator=(const Xvfb&) = delete;

  bool ok() const { return !display_.empty(); }
  const std::string& display() const { return display_; }
  const std::string& reason() const { return reason_; }

 private:
  void Start(int number) {
    int fds[2];
    if (pipe(fds) != 0) return;
    const pid_t parent = getpid();
    pid_ = fork();
    if (pid_ == 0) {
      close(fds[0]);
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (getppid() != parent) _exit(1);  // the parent died before prctl
      const std::string display = ":" + std::to_string(number), fd = std::to_string(fds[1]);
      execlp("Xvfb", "Xvfb", display.c_str(), "-displayfd", fd.c_str(), "-screen", "0",
             "1024x768x24", "-nolisten", "tcp", "-noreset", static_cast<char*>(nullptr));
      _exit(127);
    }
    close(fds[1]);
    // Xvfb writes "N" then "\n" once it listens; read both (closing the pipe between the two
    // writes kills it with "Cannot write display number").
    std::string reported;
    char c = 0;
    while (reported.size() < 16 && read(fds[0], &c, 1) == 1 && c != '\n') reported += c;
    close(fds[0]);
    if (c == '\n' && std::atoi(reported.c_str()) == number) {
      display_ = ":" + std::to_string(number);
      return;
    }
    Stop();
    reason_ = "Xvfb did not start on :" + std::to_string(number);
  }
  void Stop() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }

  pid_t pid_ = -1;
  std::string display_, reason_ = "cannot start Xvfb";
};

}  // namespace mocap::testing
