#include "common/textproto.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>

#include <fstream>
#include <memory>
#include <sstream>

#include "idl/experiment.pb.h"
#include "idl/scenario.pb.h"

namespace flotilla {
namespace {

// Keeps the first parse error with its position (the parser reports 0-based lines).
class FirstError : public google::protobuf::io::ErrorCollector {
 public:
  void AddError(int line, google::protobuf::io::ColumnNumber column,
                const std::string& message) override {
    if (!has_error_) {
      has_error_ = true;
      line_ = line + 1;
      column_ = column + 1;
      message_ = message;
    }
  }
  bool has_error_ = false;
  int line_ = 0;
  int column_ = 0;
  std::string message_;
};

// The project's two kinds of config file, for the hint when one is given for the other.
struct FileKind {
  const google::protobuf::Descriptor* type;
  const char* noun;
  const char* example;
};

// When `text`, refused as `expected`, parses cleanly as the other kind of config file: the
// hint that names both ("; this is a scenario file, and an experiment file is expected here
// (...)"); else empty.
std::string WrongKindHint(const std::string& text, const google::protobuf::Descriptor* expected) {
  const FileKind kinds[] = {
      {proto::Experiment::descriptor(), "an experiment",
       "deploy/configs/experiment_*.textproto, whose scenario_file names the scenario"},
      {proto::Scenario::descriptor(), "a scenario",
       "deploy/configs/paper_*.textproto, or the scenario_file an experiment names"}};
  const FileKind* wanted = nullptr;
  for (const FileKind& k : kinds) {
    if (k.type == expected) wanted = &k;
  }
  if (wanted == nullptr) return "";
  for (const FileKind& k : kinds) {
    if (&k == wanted) continue;
    std::unique_ptr<google::protobuf::Message> other(
        google::protobuf::MessageFactory::generated_factory()->GetPrototype(k.type)->New());
    google::protobuf::TextFormat::Parser parser;
    FirstError quiet;
    parser.RecordErrorsTo(&quiet);
    if (parser.ParseFromString(text, other.get()) && !quiet.has_error_) {
      return std::string("; this is ") + k.noun + " file, and " + wanted->noun +
             " file is expected here (" + wanted->example + ")";
    }
  }
  return "";
}

}  // namespace

Status TextProtoFile::ParseFile(const std::string& path, google::protobuf::Message* message) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::BadInput(path + ": cannot open file (does it exist and is it readable?)");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return ParseText(buffer.str(), path, message);
}

Status TextProtoFile::ParseText(const std::string& text, const std::string& source,
                                google::protobuf::Message* message) {
  path_ = source;
  message_ = message;
  const std::string& path = source;

  google::protobuf::TextFormat::Parser parser;
  FirstError errors;
  parser.RecordErrorsTo(&errors);
  parser.WriteLocationsTo(&tree_);
  google::protobuf::io::ArrayInputStream stream(text.data(), static_cast<int>(text.size()));
  if (!parser.Parse(&stream, message) || errors.has_error_) {
    return Status::BadInput(path + ":" + std::to_string(errors.line_) + ":" +
                            std::to_string(errors.column_) + ": " + errors.message_ +
                            WrongKindHint(text, message->GetDescriptor()));
  }
  return Status::Ok();
}

int TextProtoFile::LineOf(const std::string& field) const {
  if (message_ == nullptr) return 0;
  const google::protobuf::Message* msg = message_;
  const google::protobuf::TextFormat::ParseInfoTree* tree = &tree_;
  int line = 0;
  std::stringstream parts(field);
  std::string part;
  while (tree != nullptr && msg != nullptr && std::getline(parts, part, '.')) {
    int index = -1;
    const size_t bracket = part.find('[');
    if (bracket != std::string::npos) {
      index = std::stoi(part.substr(bracket + 1));
      part = part.substr(0, bracket);
    }
    const google::protobuf::FieldDescriptor* fd = msg->GetDescriptor()->FindFieldByName(part);
    if (fd == nullptr) break;
    const google::protobuf::Reflection* refl = msg->GetReflection();
    if (fd->is_repeated()) {
      // A repeated field without an index points at its first element.
      if (index < 0) index = 0;
      if (index >= refl->FieldSize(*msg, fd)) break;
    } else {
      index = -1;
    }
    const google::protobuf::TextFormat::ParseLocation loc = tree->GetLocation(fd, index);
    if (loc.line < 0) break;
    line = loc.line + 1;
    if (fd->cpp_type() != google::protobuf::FieldDescriptor::CPPTYPE_MESSAGE) break;
    const google::protobuf::TextFormat::ParseInfoTree* sub = tree->GetTreeForNested(fd, index);
    msg = fd->is_repeated() ? &refl->GetRepeatedMessage(*msg, fd, index)
                            : &refl->GetMessage(*msg, fd);
    tree = sub;
  }
  return line;
}

std::string TextProtoFile::Error(const std::string& field, const std::string& what) const {
  const int line = LineOf(field);
  // Line 1 stands for "the file as a whole" when the field was left at its default.
  return path_ + ":" + std::to_string(line > 0 ? line : 1) + ": " + field + ": " + what;
}

}  // namespace flotilla
