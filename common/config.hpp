#pragma once
// YAML configuration without yaml-cpp in headers.
//
// Every config struct lists its fields once, in a visit() template:
//   template <class V> void visit(V& v) { v("max_range", max_range, {0.0, 500.0}); v.section("ego", ego); }
// The same list drives loading (ConfigReader: unknown keys and out-of-range values are errors naming the
// key and file) and writing the effective config (ConfigWriter), so the two can never disagree.
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace sp {

struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
};

class ConfigReader {
 public:
  // Throws sp::Error when the file is missing or not valid YAML.
  static ConfigReader from_file(const std::string& path);
  static ConfigReader from_string(const std::string& yaml, const std::string& origin = "<string>");

  void operator()(const char* key, double& value, Range range = {});
  void operator()(const char* key, float& value, Range range = {});
  void operator()(const char* key, int& value, Range range = {});
  void operator()(const char* key, bool& value, Range range = {});
  void operator()(const char* key, std::string& value, Range range = {});
  void operator()(const char* key, std::vector<double>& value, Range range = {});

  template <class T>
  void section(const char* key, T& sub) {
    if (!has(key)) return;
    ConfigReader child = child_reader(key);
    sub.visit(child);
    child.finish();
  }

  // A key that is no longer read: its presence is an error that says where it went (`instead`: the new
  // key, or why it is gone), so that an old config never runs silently with a changed meaning.
  void moved(const char* key, const char* instead) const;

  // Throws when the node holds keys no visit() asked for (typos must not pass silently).
  void finish() const;

  struct State;

 private:
  explicit ConfigReader(std::shared_ptr<State> state) : state_(std::move(state)) {}
  bool has(const char* key) const;
  ConfigReader child_reader(const char* key);
  std::shared_ptr<State> state_;
};

class ConfigWriter {
 public:
  ConfigWriter();
  void operator()(const char* key, const double& value, Range = {});
  void operator()(const char* key, const float& value, Range = {});
  void operator()(const char* key, const int& value, Range = {});
  void operator()(const char* key, const bool& value, Range = {});
  void operator()(const char* key, const std::string& value, Range = {});
  void operator()(const char* key, const std::vector<double>& value, Range = {});
  void moved(const char*, const char*) const {}  // an old key is not written

  template <class T>
  void section(const char* key, T& sub) {
    ConfigWriter child;
    sub.visit(child);
    attach(key, child);
  }

  std::string str() const;

  struct State;

 private:
  void attach(const char* key, const ConfigWriter& child);
  std::shared_ptr<State> state_;
};

template <class T>
T load_config(const std::string& path) {
  T cfg;
  if (!path.empty()) {
    ConfigReader reader = ConfigReader::from_file(path);
    cfg.visit(reader);
    reader.finish();
  }
  return cfg;
}

// Reads the YAML text `yaml` (named `origin` in errors) into cfg over the values it holds; a key cfg does not
// visit is an error (presets written as YAML: the simulator's profiles and realism levels).
template <class T>
void read_config_string(const std::string& yaml, const std::string& origin, T& cfg) {
  ConfigReader reader = ConfigReader::from_string(yaml, origin);
  cfg.visit(reader);
  reader.finish();
}

template <class T>
std::string config_to_yaml(T cfg) {
  ConfigWriter writer;
  cfg.visit(writer);
  return writer.str();
}

// Writes `text` to `path` (used for the effective config next to a run's results).
void write_text_file(const std::string& path, const std::string& text);

}  // namespace sp
