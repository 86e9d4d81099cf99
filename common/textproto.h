#pragma once

#include <google/protobuf/message.h>
#include <google/protobuf/text_format.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "common/status.h"

namespace flotilla {

// A text-format Protobuf file parsed into a message, remembering where each field was
// written so validation errors can say `file:line: field: what is wrong`. A file whose
// message has a `base_file` field that is set starts from that file (recursively): its own
// fields replace the base's (message fields merge field by field, repeated fields replace the
// base's list), file names the base writes (fields marked relative_path) are rewritten to
// stay the same files, and the result has no base_file.
class TextProtoFile {
 public:
  // Reads and parses `path` (and its bases) into `message`. Errors: missing/unreadable file,
  // syntax error, unknown field, a missing or circular base_file; each as `file:line:...`.
  Status ParseFile(const std::string& path, google::protobuf::Message* message);
  // Parses `text` (base_file is not followed); `source` stands for the file name in errors.
  Status ParseText(const std::string& text, const std::string& source,
                   google::protobuf::Message* message);

  // `file:line: field: what` for `field` (a dotted path such as "reward.k_dis" or
  // "targets[1].x"), using the file and line where the field (or its closest written parent)
  // appears: this file's, or a base file's when only the base writes it.
  std::string Error(const std::string& field, const std::string& what) const;

 private:
  struct Location {
    int depth = 0;  // parts of the field path that matched a written field
    int line = 0;
    const TextProtoFile* file = nullptr;
  };
  Status ParseChain(const std::string& path, google::protobuf::Message* message,
                    std::vector<std::string> chain);
  Location Locate(const std::string& field) const;

  std::string path_;
  const google::protobuf::Message* message_ = nullptr;  // the fields this file writes
  std::unique_ptr<google::protobuf::Message> own_;      // owns them when there is a base
  google::protobuf::TextFormat::ParseInfoTree tree_;
  std::unique_ptr<TextProtoFile> base_;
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
