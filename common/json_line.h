#pragma once

#include <cstdint>
#include <string>

namespace flotilla {

// Builds one flat JSON object for `--json` output (one object per line on stdout).
class JsonLine {
 public:
  JsonLine& Add(const std::string& key, double value);
  JsonLine& Add(const std::string& key, int64_t value);
  JsonLine& Add(const std::string& key, int value) { return Add(key, static_cast<int64_t>(value)); }
  JsonLine& Add(const std::string& key, const std::string& value);
  JsonLine& Add(const std::string& key, const char* value) { return Add(key, std::string(value)); }
  JsonLine& Add(const std::string& key, bool value);
  // The object, without a trailing newline.
  std::string str() const { return "{" + body_ + "}"; }

 private:
  void Key(const std::string& key);
  std::string body_;
};

// The number after `"key":` in a one-line JSON object such as JsonLine writes, or -1 when
// the key is missing (for reading our own processes' --json output).
double JsonNumber(const std::string& line, const std::string& key);

// JSON string literal for `s`, quotes included.
std::string JsonQuote(const std::string& s);

}  // namespace flotilla
