#include "common/textproto.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "idl/experiment.pb.h"
#include "idl/options.pb.h"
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

namespace fs = std::filesystem;

// A base file may itself have a base; this many levels are plenty and stop a runaway chain.
constexpr size_t kMaxBaseDepth = 16;

std::string FolderOf(const std::string& path) {
  return fs::absolute(fs::path(path)).parent_path().lexically_normal().string();
}

// `file`, written in a file of folder `from`, as a name relative to folder `to`.
std::string Rebase(const std::string& file, const std::string& from, const std::string& to) {
  if (file.empty() || fs::path(file).is_absolute()) return file;
  const fs::path target = (fs::path(from) / file).lexically_normal();
  const fs::path relative = target.lexically_relative(to);
  return relative.empty() ? target.string() : relative.string();
}

// Rewrites every relative_path field of `m` (and of its messages) from folder `from` to `to`.
void RebasePaths(google::protobuf::Message* m, const std::string& from, const std::string& to) {
  const google::protobuf::Reflection* refl = m->GetReflection();
  std::vector<const google::protobuf::FieldDescriptor*> fields;
  refl->ListFields(*m, &fields);
  for (const google::protobuf::FieldDescriptor* fd : fields) {
    if (fd->cpp_type() == google::protobuf::FieldDescriptor::CPPTYPE_MESSAGE) {
      if (fd->is_repeated()) {
        for (int i = 0; i < refl->FieldSize(*m, fd); ++i) {
          RebasePaths(refl->MutableRepeatedMessage(m, fd, i), from, to);
        }
      } else {
        RebasePaths(refl->MutableMessage(m, fd), from, to);
      }
    } else if (fd->cpp_type() == google::protobuf::FieldDescriptor::CPPTYPE_STRING &&
               fd->options().GetExtension(proto::relative_path)) {
      if (fd->is_repeated()) {
        for (int i = 0; i < refl->FieldSize(*m, fd); ++i) {
          refl->SetRepeatedString(m, fd, i, Rebase(refl->GetRepeatedString(*m, fd, i), from, to));
        }
      } else {
        refl->SetString(m, fd, Rebase(refl->GetString(*m, fd), from, to));
      }
    }
  }
}

// Writes the fields `own` sets over `merged`: a singular message merges field by field, a
// repeated field replaces the list, a scalar replaces the value.
void Overlay(const google::protobuf::Message& own, google::protobuf::Message* merged) {
  const google::protobuf::Reflection* refl = own.GetReflection();
  std::vector<const google::protobuf::FieldDescriptor*> fields;
  refl->ListFields(own, &fields);
  std::unique_ptr<google::protobuf::Message> flat(own.New());
  flat->CopyFrom(own);
  for (const google::protobuf::FieldDescriptor* fd : fields) {
    if (fd->cpp_type() == google::protobuf::FieldDescriptor::CPPTYPE_MESSAGE &&
        !fd->is_repeated()) {
      Overlay(refl->GetMessage(own, fd), merged->GetReflection()->MutableMessage(merged, fd));
      flat->GetReflection()->ClearField(flat.get(), fd);
    } else if (fd->is_repeated()) {
      merged->GetReflection()->ClearField(merged, fd);
    }
  }
  merged->MergeFrom(*flat);
}

}  // namespace

Status TextProtoFile::ParseFile(const std::string& path, google::protobuf::Message* message) {
  return ParseChain(path, message, {});
}

Status TextProtoFile::ParseChain(const std::string& path, google::protobuf::Message* message,
                                 std::vector<std::string> chain) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::BadInput(path + ": cannot open file (does it exist and is it readable?)");
  std::stringstream buffer;
  buffer << in.rdbuf();
  own_.reset(message->New());
  if (Status s = ParseText(buffer.str(), path, own_.get()); !s.ok()) return s;
  const google::protobuf::FieldDescriptor* base_fd =
      own_->GetDescriptor()->FindFieldByName("base_file");
  if (base_fd == nullptr || !own_->GetReflection()->HasField(*own_, base_fd)) {
    message->CopyFrom(*own_);
    return Status::Ok();
  }
  const std::string folder = FolderOf(path);
  const std::string base_name = own_->GetReflection()->GetString(*own_, base_fd);
  const std::string base_path = (fs::path(folder) / base_name).lexically_normal().string();
  chain.push_back((fs::path(folder) / fs::path(path).filename()).string());
  if (std::find(chain.begin(), chain.end(), base_path) != chain.end()) {
    std::string cycle;
    for (const std::string& c : chain) cycle += c + " -> ";
    return Status::BadInput(Error("base_file", "files that name each other as base: " + cycle +
                                                   base_path + " (a base cannot be its own base)"));
  }
  if (chain.size() > kMaxBaseDepth) {
    return Status::BadInput(
        Error("base_file", "more than " + std::to_string(kMaxBaseDepth) + " levels of base files"));
  }
  if (!fs::is_regular_file(base_path)) {
    return Status::BadInput(
        Error("base_file",
              "no such file: " + base_path + " (a base_file is relative to this file's folder)"));
  }
  base_ = std::make_unique<TextProtoFile>();
  std::unique_ptr<google::protobuf::Message> merged(message->New());
  if (Status s = base_->ParseChain(base_path, merged.get(), chain); !s.ok()) return s;
  RebasePaths(merged.get(), FolderOf(base_path), folder);
  Overlay(*own_, merged.get());
  merged->GetReflection()->ClearField(merged.get(), base_fd);
  message->CopyFrom(*merged);
  return Status::Ok();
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

TextProtoFile::Location TextProtoFile::Locate(const std::string& field) const {
  Location here{0, 0, this};
  if (message_ == nullptr) return here;
  const google::protobuf::Message* msg = message_;
  const google::protobuf::TextFormat::ParseInfoTree* tree = &tree_;
  int line = 0;
  int depth = 0;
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
    ++depth;
    if (fd->cpp_type() != google::protobuf::FieldDescriptor::CPPTYPE_MESSAGE) break;
    const google::protobuf::TextFormat::ParseInfoTree* sub = tree->GetTreeForNested(fd, index);
    msg = fd->is_repeated() ? &refl->GetRepeatedMessage(*msg, fd, index)
                            : &refl->GetMessage(*msg, fd);
    tree = sub;
  }
  here.depth = depth;
  here.line = line;
  // A base's line only where it writes more of the path than this file does.
  if (base_ != nullptr) {
    const Location there = base_->Locate(field);
    if (there.depth > here.depth) return there;
  }
  return here;
}

std::string TextProtoFile::Error(const std::string& field, const std::string& what) const {
  const Location at = Locate(field);
  // Line 1 stands for "the file as a whole" when the field was left at its default.
  return at.file->path_ + ":" + std::to_string(at.line > 0 ? at.line : 1) + ": " + field + ": " +
         what;
}

}  // namespace flotilla
