#pragma once
// Errors as values for bad data (files, user input). Programmer mistakes use SEGUE_ASSERT instead
// (base/assert.h); the two are never mixed: nothing a file contains can trip an assert.
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

#include "segue/base/assert.h"

namespace segue {

// Where and why input was refused. `line` and `column` are 1-based; 0 means "not known / whole file".
struct Error {
  Error() = default;
  explicit Error(std::string message_, std::string file_ = {}, int line_ = 0, int column_ = 0)
      : message(std::move(message_)), file(std::move(file_)), line(line_), column(column_) {}

  std::string message;  // what was expected and what was found, e.g. "expected CHANNELS after OFFSET in joint 'LeftUpLeg'"
  std::string file;
  int line = 0;
  int column = 0;

  // "file: line L, column C: message" (parts that are unknown are left out).
  std::string to_string() const;
};

// An error at byte `offset` (0-based) of `text`, with its line and column: for parsers that
// report a byte position (nlohmann::json's parse_error::byte is that plus one).
Error error_at_offset(std::string message, std::string file, std::string_view text, std::size_t offset);

// A value or the Error that prevented it. Accessing the wrong alternative is a programmer mistake.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}      // NOLINT(google-explicit-constructor)
  Result(Error error) : v_(std::move(error)) {}  // NOLINT(google-explicit-constructor)

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }

  T& value() & {
    SEGUE_ASSERT(ok(), "Result::value() on an error");
    return std::get<0>(v_);
  }
  const T& value() const& {
    SEGUE_ASSERT(ok(), "Result::value() on an error");
    return std::get<0>(v_);
  }
  T&& value() && {
    SEGUE_ASSERT(ok(), "Result::value() on an error");
    return std::get<0>(std::move(v_));
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  const Error& error() const {
    SEGUE_ASSERT(!ok(), "Result::error() on a value");
    return std::get<1>(v_);
  }
  Error& error() {
    SEGUE_ASSERT(!ok(), "Result::error() on a value");
    return std::get<1>(v_);
  }

 private:
  std::variant<T, Error> v_;
};

// For operations that produce nothing but can fail.
struct Ok {};
using Status = Result<Ok>;

}  // namespace segue
