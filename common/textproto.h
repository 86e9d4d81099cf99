#pragma once

#include <google/protobuf/message.h>
#include <google/protobuf/text_format.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "common/status.h"

namespace flotilla {

// A text-format Protobuf file parsed into a message, remembering where each field was
// written so validation errors can say `file:line: field: what is wrong`.
class TextProtoFile {
 public:
  // Reads and parses `path` into `message`. Errors: missing/unreadable file, syntax error,
  // unknown field; each as `file:line:col: ...`.
  Status ParseFile(const std::string& path, google::protobuf::Message* message);
  // Parses `text`; `source` stands for the file name in errors.
  Status ParseText(const std::string& text, const std::string& source,
                   google::protobuf::Message* message);

  // `file:line: field: what` for `field` (a dotted path such as "reward.k_dis" or
  // "targets[1].x"), using the line where the field (or its closest written parent) appears.
  std::string Error(const std::string& field, const std::string& what) const;

 private:
  int LineOf(const std::string& field) const;

  std::string path_;
  const google::protobuf::Message* message_ = nullptr;
  google::protobuf::TextFormat::ParseInfoTree tree_;
};

// Collects the first validation error of a parsed file, as `file:line: field: what`;
// checks read as a list of rules.
class FieldChecker {
 public:
  explicit FieldChecker(const TextProtoFile& where) : where_(where) {}
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }

  void Require(bool condition, const std::string& field, const std::string& what) {
    if (ok() && !condition) error_ = where_.Error(field, what);
  }
  void Positive(float value, const std::string& field) {
    Require(std::isfinite(value) && value > 0.0f, field,
            "must be a finite number > 0 (got " + Str(value) + ")");
  }
  void NonNegative(float value, const std::string& field) {
    Require(std::isfinite(value) && value >= 0.0f, field,
            "must be a finite number >= 0 (got " + Str(value) + ")");
  }
  static std::string Str(float v) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%g", v);
    return buf;
  }

 private:
  const TextProtoFile& where_;
  std::string error_;
};

}  // namespace flotilla
