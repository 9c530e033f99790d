#include "burrow/scene/virtual_display.h"

#include <X11/Xlib.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <string>
#include <vector>

#include "burrow/error.h"

extern char** environ;

namespace burrow::scene {

void enable_threaded_x11() {
  XInitThreads();
}

bool x_display_reachable() {
  const char* name = std::getenv("DISPLAY");
  if (name == nullptr || *name == '\0') {
    return false;
  }
  Display* display = XOpenDisplay(name);
  if (display == nullptr) {
    return false;
  }
  XCloseDisplay(display);
  return true;
}

std::unique_ptr<VirtualDisplay> VirtualDisplay::ensure(int width, int height) {
  const char* current = std::getenv("DISPLAY");
  if (current != nullptr && *current != '\0') {
    if (!x_display_reachable()) {
      throw Error(std::string("cannot open the X display '") + current +
                  "' named by DISPLAY; unset DISPLAY to render on a private Xvfb");
    }
    return nullptr;
  }
  std::array<int, 2> pipe_fds{};
  if (pipe2(pipe_fds.data(), O_CLOEXEC) != 0) {
    throw Error("cannot start Xvfb: no pipe for its display number");
  }
  // Only the write end goes to Xvfb, as a descriptor that survives exec.
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  const int child_fd = 3;
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], child_fd);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  // A screen at least as large as the frames (VTK's off-screen buffers do not need it,
  // but some Mesa paths clip to the screen).
  const std::string screen =
      std::to_string(std::max(width, 1920)) + "x" + std::to_string(std::max(height, 1080)) + "x24";
  std::vector<std::string> args{"Xvfb",      "-displayfd", std::to_string(child_fd),
                                "-screen",   "0",          screen,
                                "-nolisten", "tcp",        "-noreset"};
  std::vector<char*> argv;
  for (auto& a : args) {
    argv.push_back(a.data());
  }
  argv.push_back(nullptr);
  // Its own process group: Ctrl-C on a terminal reaches burrow-cli (which cancels and
  // then stops the server), not the server under it.
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attributes, 0);
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, "Xvfb", &actions, &attributes, argv.data(), environ);
  posix_spawnattr_destroy(&attributes);
  posix_spawn_file_actions_destroy(&actions);
  close(pipe_fds[1]);
  if (spawned != 0) {
    close(pipe_fds[0]);
    throw Error(
        "no display to render on: DISPLAY is not set and Xvfb was not found on PATH; install "
        "it (apt install xvfb; packaging/install-deps.sh does) or run under xvfb-run");
  }
  // Xvfb writes "N\n" once it accepts connections.
  std::string number;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (number.find('\n') == std::string::npos) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                          deadline - std::chrono::steady_clock::now())
                          .count();
    pollfd p{pipe_fds[0], POLLIN, 0};
    const int ready = left > 0 ? poll(&p, 1, static_cast<int>(left)) : 0;
    if (ready < 0 && errno == EINTR) {
      continue;
    }
    if (ready <= 0) {
      break;
    }
    std::array<char, 32> buffer{};
    const ssize_t got = read(pipe_fds[0], buffer.data(), buffer.size());
    if (got <= 0) {
      break;
    }
    number.append(buffer.data(), static_cast<std::size_t>(got));
  }
  close(pipe_fds[0]);
  if (number.find('\n') == std::string::npos) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      throw Error("Xvfb exited at start (status " +
                  std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) +
                  "); run `Xvfb -displayfd 1` to see why, or set DISPLAY");
    }
    kill(pid, SIGTERM);
    while (waitpid(pid, nullptr, 0) == -1 && errno == EINTR) {
    }
    throw Error("Xvfb did not start within 20 s (no display number on -displayfd)");
  }
  number.erase(number.find('\n'));
  std::unique_ptr<VirtualDisplay> display(new VirtualDisplay(pid, ":" + number));
  setenv("DISPLAY", display->name_.c_str(), 1);
  return display;
}

VirtualDisplay::~VirtualDisplay() {
  unsetenv("DISPLAY");
  kill(pid_, SIGTERM);
  while (waitpid(pid_, nullptr, 0) == -1 && errno == EINTR) {
  }
}

}  // namespace burrow::scene
