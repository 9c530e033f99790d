#pragma once
// The exceptions that Burrow's core throws for errors a user can cause.
//
// Every message names the file, key or value at fault and what was expected, so that a
// front end can print it as one line. Programmer errors are assertions, not exceptions.

#include <stdexcept>
#include <string>

namespace burrow {

/// Root of every user-facing error thrown by burrow_core.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A file could not be read or written, or its content is not what was expected.
class FileError : public Error {
 public:
  using Error::Error;
};

/// A parameter is missing, unknown, out of range or not a number.
class ParameterError : public Error {
 public:
  using Error::Error;
};

/// A simulation went bad: its state stopped being finite or two bodies sank into each
/// other beyond any physical overlap. The message names the frame, step and grain, and
/// the input that is suspect.
class NumericalError : public Error {
 public:
  using Error::Error;
};

/// A long operation stopped because its cancellation token was triggered.
/// Stages leave their inputs unchanged when they throw it.
class Cancelled : public Error {
 public:
  Cancelled() : Error("cancelled") {}
};

}  // namespace burrow
