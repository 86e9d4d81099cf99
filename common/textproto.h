#pragma once

#include <google/protobuf/message.h>
#include <google/protobuf/text_format.h>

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

}  // namespace flotilla
