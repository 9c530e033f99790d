#include "burrow/scene/movie_writer.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include "burrow/error.h"
#include "burrow/io/png.h"

extern char** environ;

namespace burrow::scene {

namespace fs = std::filesystem;

namespace {

constexpr std::array<std::string_view, 5> format_names{"mp4", "webm", "gif", "ogv", "png"};

std::string frame_name(std::size_t index) {
  std::array<char, 32> name{};
  std::snprintf(name.data(), name.size(), "frame_%05zu.png", index);
  return name.data();
}

// Runs `argv` with stdout captured; returns its output, or nullopt when it cannot start.
std::optional<std::string> capture_output(std::vector<std::string> args) {
  std::array<int, 2> fds{};
  if (pipe2(fds.data(), O_CLOEXEC) != 0) {
    return std::nullopt;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  std::vector<char*> argv;
  for (auto& a : args) {
    argv.push_back(a.data());
  }
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(fds[1]);
  if (spawned != 0) {
    close(fds[0]);
    return std::nullopt;
  }
  std::string out;
  std::array<char, 4096> buffer{};
  ssize_t got = 0;
  while ((got = read(fds[0], buffer.data(), buffer.size())) > 0) {
    out.append(buffer.data(), static_cast<std::size_t>(got));
  }
  close(fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) == -1 && errno == EINTR) {
  }
  return out;
}

struct Encoding {
  std::string_view encoder;  ///< as `ffmpeg -encoders` lists it
  std::vector<std::string> arguments;
};

Encoding encoding_for(MovieFormat format) {
  switch (format) {
    case MovieFormat::mp4:
      return {"libx264",
              {"-c:v", "libx264", "-preset", "veryfast", "-crf", "20", "-pix_fmt", "yuv420p",
               "-movflags", "+faststart", "-f", "mp4"}};
    case MovieFormat::webm:
      return {"libvpx-vp9",
              {"-c:v", "libvpx-vp9", "-b:v", "0", "-crf", "32", "-deadline", "realtime",
               "-cpu-used", "8", "-row-mt", "1", "-pix_fmt", "yuv420p", "-f", "webm"}};
    case MovieFormat::gif:
      // A palette made from the whole movie, then dithered onto it.
      return {
          "gif",
          {"-filter_complex", "[0:v]split[a][b];[a]palettegen[p];[b][p]paletteuse", "-f", "gif"}};
    case MovieFormat::ogv:
      return {"libtheora", {"-c:v", "libtheora", "-q:v", "7", "-f", "ogg"}};
    case MovieFormat::png:
      break;
  }
  return {};
}

bool is_frame_folder(const fs::path& path) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(path, ec)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_regular_file() || name.rfind("frame_", 0) != 0 ||
        entry.path().extension() != ".png") {
      return false;
    }
  }
  return !ec;
}

std::string tail_of(const fs::path& log, std::size_t lines) {
  std::ifstream in(log);
  std::vector<std::string> all;
  for (std::string line; std::getline(in, line);) {
    all.push_back(line);
  }
  std::ostringstream out;
  for (std::size_t k = all.size() > lines ? all.size() - lines : 0; k < all.size(); ++k) {
    out << "\n  " << all[k];
  }
  return out.str();
}

}  // namespace

std::string_view movie_format_name(MovieFormat format) {
  return format_names[static_cast<std::size_t>(format)];
}

MovieFormat parse_movie_format(std::string_view name) {
  for (std::size_t k = 0; k < format_names.size(); ++k) {
    if (name == format_names[k]) {
      return static_cast<MovieFormat>(k);
    }
  }
  throw ParameterError("movie format '" + std::string(name) +
                       "' is unknown; expected mp4, webm, gif, ogv or png");
}

MovieFormat movie_format_for_path(const fs::path& out) {
  const std::string extension = out.extension().string();
  if (extension.empty()) {
    return MovieFormat::png;
  }
  if (extension == ".ogg") {
    return MovieFormat::ogv;
  }
  for (std::size_t k = 0; k < format_names.size(); ++k) {
    if (extension.substr(1) == format_names[k] && k != static_cast<std::size_t>(MovieFormat::png)) {
      return static_cast<MovieFormat>(k);
    }
  }
  throw ParameterError("cannot tell the movie format of '" + out.string() + "' from '" + extension +
                       "'; expected .mp4, .webm, .gif, .ogv, a folder name for PNG frames, "
                       "or --format");
}

void check_movie_encoder(MovieFormat format) {
  if (format == MovieFormat::png) {
    return;
  }
  const Encoding encoding = encoding_for(format);
  const auto encoders = capture_output({"ffmpeg", "-hide_banner", "-encoders"});
  if (!encoders) {
    throw Error(
        "ffmpeg was not found on PATH; install it (apt install ffmpeg; "
        "packaging/install-deps.sh does) or write PNG frames (--format png)");
  }
  if (encoders->find(" " + std::string(encoding.encoder) + " ") == std::string::npos) {
    throw Error("this ffmpeg has no '" + std::string(encoding.encoder) + "' encoder for " +
                std::string(movie_format_name(format)) +
                "; install Debian's ffmpeg or choose another --format");
  }
}

MovieWriter::MovieWriter(fs::path out, MovieFormat format, int width, int height, double fps)
    : out_(std::move(out)), format_(format), width_(width), height_(height) {
  // "frames/" names the folder "frames", not a nameless entry inside it.
  out_ = out_.lexically_normal();
  if (!out_.has_filename() && out_.has_parent_path()) {
    out_ = out_.parent_path();
  }
  if (width < 16 || height < 16 || width % 2 != 0 || height % 2 != 0 || width > 8192 ||
      height > 8192) {
    throw ParameterError("movie size " + std::to_string(width) + "x" + std::to_string(height) +
                         "; expected even width and height between 16 and 8192");
  }
  if (!(fps > 0 && fps <= 240)) {
    throw ParameterError("movie frame rate " + std::to_string(fps) +
                         "; expected 0 < fps ≤ 240 frames per second");
  }
  const fs::path parent = out_.has_parent_path() ? out_.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(parent, ec)) {
    throw FileError("cannot write '" + out_.string() + "': folder '" + parent.string() +
                    "' does not exist");
  }
  temporary_ = parent / ("." + out_.filename().string() + ".part-" + std::to_string(getpid()));
  if (format_ == MovieFormat::png) {
    if (fs::exists(out_, ec) && (!fs::is_directory(out_, ec) || !is_frame_folder(out_))) {
      throw FileError("cannot write PNG frames to '" + out_.string() +
                      "': it exists and is not a folder of frame_NNNNN.png files");
    }
    fs::remove_all(temporary_, ec);
    if (!fs::create_directory(temporary_, ec)) {
      throw FileError("cannot create '" + temporary_.string() + "': " + ec.message());
    }
    return;
  }

  const Encoding encoding = encoding_for(format_);
  try {
    check_movie_encoder(format_);
  } catch (const Error& e) {
    throw Error("cannot write '" + out_.string() + "': " + e.what());
  }
  log_ = temporary_;
  log_ += ".log";
  std::array<int, 2> fds{};
  if (pipe2(fds.data(), O_CLOEXEC) != 0) {
    throw Error("cannot start ffmpeg: no pipe (" + std::string(std::strerror(errno)) + ")");
  }
  std::vector<std::string> args{"ffmpeg",
                                "-hide_banner",
                                "-loglevel",
                                "error",
                                "-y",
                                "-f",
                                "rawvideo",
                                "-pix_fmt",
                                "rgb24",
                                "-s",
                                std::to_string(width) + "x" + std::to_string(height),
                                "-r",
                                std::to_string(fps),
                                "-i",
                                "pipe:0",
                                "-an"};
  args.insert(args.end(), encoding.arguments.begin(), encoding.arguments.end());
  args.push_back(temporary_.string());
  std::vector<char*> argv;
  for (auto& a : args) {
    argv.push_back(a.data());
  }
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[0], STDIN_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, log_.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  // Its own process group: Ctrl-C on a terminal cancels the render, which then stops the
  // encoder and removes its output, instead of killing the encoder mid-frame.
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attributes, 0);
  const int spawned =
      posix_spawnp(&encoder_, "ffmpeg", &actions, &attributes, argv.data(), environ);
  posix_spawnattr_destroy(&attributes);
  posix_spawn_file_actions_destroy(&actions);
  close(fds[0]);
  if (spawned != 0) {
    close(fds[1]);
    encoder_ = -1;
    std::error_code ignored;
    fs::remove(log_, ignored);
    throw Error("cannot start ffmpeg for '" + out_.string() + "': " + std::strerror(spawned));
  }
  pipe_ = fds[1];
}

MovieWriter::~MovieWriter() {
  if (!finished_) {
    abandon();
  }
}

void MovieWriter::abandon() noexcept {
  if (pipe_ >= 0) {
    close(pipe_);
    pipe_ = -1;
  }
  if (encoder_ > 0) {
    kill(encoder_, SIGTERM);
    while (waitpid(encoder_, nullptr, 0) == -1 && errno == EINTR) {
    }
    encoder_ = -1;
  }
  std::error_code ec;
  fs::remove_all(temporary_, ec);
  if (!log_.empty()) {
    fs::remove(log_, ec);
  }
}

void MovieWriter::add_frame(std::span<const std::uint8_t> rgb) {
  const auto expected = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_) * 3;
  if (rgb.size() != expected || finished_) {
    throw Error("movie frame of " + std::to_string(rgb.size()) + " bytes; expected " +
                std::to_string(expected) + " (" + std::to_string(width_) + "x" +
                std::to_string(height_) + " RGB) before finish()");
  }
  if (format_ == MovieFormat::png) {
    io::write_png(temporary_ / frame_name(frames_), width_, height_, 3, rgb);
    ++frames_;
    return;
  }
  // A dead encoder must give an error, not SIGPIPE: block the signal on this thread for
  // the write and swallow the one it raises.
  sigset_t pipe_signal, previous;
  sigemptyset(&pipe_signal);
  sigaddset(&pipe_signal, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_signal, &previous);
  std::size_t done = 0;
  int failure = 0;
  while (done < rgb.size()) {
    const ssize_t wrote = write(pipe_, rgb.data() + done, rgb.size() - done);
    if (wrote < 0) {
      if (errno == EINTR) {
        continue;
      }
      failure = errno;
      break;
    }
    done += static_cast<std::size_t>(wrote);
  }
  if (failure == EPIPE) {
    const timespec zero{0, 0};
    sigtimedwait(&pipe_signal, nullptr, &zero);
  }
  pthread_sigmask(SIG_SETMASK, &previous, nullptr);
  if (failure != 0) {
    const std::string log = tail_of(log_, 6);
    throw Error("ffmpeg stopped while encoding '" + out_.string() + "' at frame " +
                std::to_string(frames_) + " (" + std::strerror(failure) + ")" + log);
  }
  ++frames_;
}

void MovieWriter::finish() {
  if (finished_) {
    return;
  }
  if (frames_ == 0) {
    throw Error("movie '" + out_.string() + "' has no frames; nothing was written");
  }
  std::error_code ec;
  if (format_ == MovieFormat::png) {
    // Replace an earlier frame folder whole: move it aside, move the new one in.
    const fs::path old = temporary_.string() + ".old";
    fs::remove_all(old, ec);
    const bool had_old = fs::exists(out_, ec);
    if (had_old) {
      fs::rename(out_, old, ec);
    }
    if (!ec) {
      fs::rename(temporary_, out_, ec);
      if (ec && had_old) {
        std::error_code restored;
        fs::rename(old, out_, restored);  // the earlier frames stay where they were
      }
    }
    if (ec) {
      throw FileError("cannot move the frames into '" + out_.string() + "': " + ec.message());
    }
    fs::remove_all(old, ec);
    finished_ = true;
    return;
  }
  close(pipe_);
  pipe_ = -1;
  int status = 0;
  pid_t waited = 0;
  while ((waited = waitpid(encoder_, &status, 0)) == -1 && errno == EINTR) {
  }
  encoder_ = -1;
  if (waited == -1) {
    status = -1;  // unknown: not a success
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string log = tail_of(log_, 6);
    abandon();
    throw Error("ffmpeg failed to encode '" + out_.string() + "'" + log);
  }
  fs::rename(temporary_, out_, ec);
  if (ec) {
    abandon();
    throw FileError("cannot move the movie into '" + out_.string() + "': " + ec.message());
  }
  fs::remove(log_, ec);
  finished_ = true;
}

}  // namespace burrow::scene
