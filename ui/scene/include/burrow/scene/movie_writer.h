#pragma once
// Writing rendered frames as a movie or a PNG sequence, atomically: the output appears
// complete when finish() returns, and nothing is left behind when rendering fails or is
// cancelled. Movies are encoded by the system ffmpeg (Debian's VTK has no FFMPEG writer;
// notes/platform.md), fed raw RGB frames through a pipe.

#include <sys/types.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace burrow::scene {

enum class MovieFormat : std::uint8_t { mp4, webm, gif, ogv, png };

/// "mp4" (H.264), "webm" (VP9), "gif", "ogv" (Theora), "png" (a folder of frame_NNNNN.png).
[[nodiscard]] std::string_view movie_format_name(MovieFormat format);
/// The format of a name above; throws ParameterError listing them for anything else.
[[nodiscard]] MovieFormat parse_movie_format(std::string_view name);
/// The format that `out`'s extension names (.mp4, .webm, .gif, .ogv/.ogg); a path without
/// an extension is a PNG folder. Throws ParameterError for another extension.
[[nodiscard]] MovieFormat movie_format_for_path(const std::filesystem::path& out);

/// Throws the Error MovieWriter would when ffmpeg or its encoder for `format` is missing,
/// so that a long job can refuse before it starts rather than after it has rendered.
void check_movie_encoder(MovieFormat format);

class MovieWriter {
 public:
  /// Starts writing `out` as `format`, `width`×`height` (both even, ≥ 16) at `fps` frames/s.
  /// Throws ParameterError for a bad size or rate, Error when ffmpeg or its encoder for the
  /// format is missing (naming the package), FileError when the output cannot be created
  /// or, for a PNG folder, `out` exists and is not a folder of frames Burrow wrote.
  MovieWriter(std::filesystem::path out, MovieFormat format, int width, int height, double fps);
  /// Abandons an unfinished movie: stops the encoder and deletes what it wrote.
  ~MovieWriter();
  MovieWriter(const MovieWriter&) = delete;
  MovieWriter& operator=(const MovieWriter&) = delete;

  /// Appends one frame of width·height·3 bytes, RGB, rows from top to bottom.
  void add_frame(std::span<const std::uint8_t> rgb);
  /// Finishes the encoding and moves the result into place. Throws Error with the end of
  /// ffmpeg's log when the encoder failed, FileError when the output cannot be placed.
  void finish();

  [[nodiscard]] std::size_t frames_written() const { return frames_; }
  [[nodiscard]] const std::filesystem::path& output() const { return out_; }

 private:
  void abandon() noexcept;

  std::filesystem::path out_;
  std::filesystem::path temporary_;  ///< the file (or folder) being written
  std::filesystem::path log_;        ///< ffmpeg's stderr
  MovieFormat format_;
  int width_, height_;
  pid_t encoder_{-1};
  int pipe_{-1};
  std::size_t frames_{0};
  bool finished_{false};
};

}  // namespace burrow::scene
