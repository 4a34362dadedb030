#include "common/config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include "common/error.hpp"

namespace sp {

struct ConfigReader::State {
  YAML::Node node;
  std::string origin;  // file name, for messages
  std::string prefix;  // dotted path of this section
  std::set<std::string> used;
};

namespace {

std::string describe(const ConfigReader::State& s, const char* key) {
  return "config " + s.origin + ": key '" + s.prefix + key + "'";
}

template <class T>
T read_scalar(const ConfigReader::State& s, const YAML::Node& n, const char* key) {
  if (!n.IsScalar()) throw Error(describe(s, key) + " must be a scalar");
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    throw Error(describe(s, key) + " has an invalid value '" + n.Scalar() + "'");
  }
}

void check_range(const ConfigReader::State& s, const char* key, double v, Range r) {
  if (!std::isfinite(v) || v < r.min || v > r.max) {
    std::ostringstream os;
    os << describe(s, key) << " = " << v << " is out of range [" << r.min << ", " << r.max << "]";
    throw Error(os.str());
  }
}

}  // namespace

ConfigReader ConfigReader::from_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("config " + path + ": cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  return from_string(ss.str(), path);
}

ConfigReader ConfigReader::from_string(const std::string& yaml, const std::string& origin) {
  auto state = std::make_shared<State>();
  state->origin = origin;
  try {
    state->node = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw Error("config " + origin + ": invalid YAML at line " + std::to_string(e.mark.line + 1) + ": " +
                e.msg);
  }
  if (state->node.IsNull()) state->node = YAML::Node(YAML::NodeType::Map);
  if (!state->node.IsMap()) throw Error("config " + origin + ": top level must be a mapping");
  return ConfigReader(state);
}

bool ConfigReader::has(const char* key) const { return bool(state_->node[key]); }

ConfigReader ConfigReader::child_reader(const char* key) {
  state_->used.insert(key);
  auto child = std::make_shared<State>();
  child->node = state_->node[key];
  child->origin = state_->origin;
  child->prefix = state_->prefix + key + ".";
  if (!child->node.IsMap()) throw Error(describe(*state_, key) + " must be a mapping");
  return ConfigReader(child);
}

#define SP_READ_NUMBER(TYPE)                                               \
  void ConfigReader::operator()(const char* key, TYPE& value, Range r) {   \
    const YAML::Node n = state_->node[key];                                \
    if (!n) return;                                                        \
    state_->used.insert(key);                                              \
    const TYPE v = read_scalar<TYPE>(*state_, n, key);                     \
    check_range(*state_, key, static_cast<double>(v), r);                  \
    value = v;                                                             \
  }
SP_READ_NUMBER(double)
SP_READ_NUMBER(float)
SP_READ_NUMBER(int)
#undef SP_READ_NUMBER

void ConfigReader::operator()(const char* key, bool& value, Range) {
  const YAML::Node n = state_->node[key];
  if (!n) return;
  state_->used.insert(key);
  value = read_scalar<bool>(*state_, n, key);
}

void ConfigReader::operator()(const char* key, std::string& value, Range) {
  const YAML::Node n = state_->node[key];
  if (!n) return;
  state_->used.insert(key);
  value = read_scalar<std::string>(*state_, n, key);
}

void ConfigReader::operator()(const char* key, std::vector<double>& value, Range r) {
  const YAML::Node n = state_->node[key];
  if (!n) return;
  state_->used.insert(key);
  if (!n.IsSequence()) throw Error(describe(*state_, key) + " must be a list of numbers");
  std::vector<double> out;
  for (const auto& item : n) {
    const double v = read_scalar<double>(*state_, item, key);
    check_range(*state_, key, v, r);
    out.push_back(v);
  }
  value = std::move(out);
}

void ConfigReader::moved(const char* key, const char* instead) const {
  if (has(key)) throw Error(describe(*state_, key) + " is no longer read: " + instead);
}

void ConfigReader::finish() const {
  for (const auto& kv : state_->node) {
    const std::string key = kv.first.as<std::string>();
    if (!state_->used.count(key))
      throw Error("config " + state_->origin + ": unknown key '" + state_->prefix + key + "'");
  }
}

struct ConfigWriter::State {
  YAML::Node node{YAML::NodeType::Map};
};

namespace {
// Shortest round-tripping text of a number: -8.33, not yaml-cpp's -8.3300000000000001.
std::string number_text(double v, int digits) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}
}  // namespace

ConfigWriter::ConfigWriter() : state_(std::make_shared<State>()) {}
void ConfigWriter::operator()(const char* key, const double& v, Range) { state_->node[key] = number_text(v, 15); }
void ConfigWriter::operator()(const char* key, const float& v, Range) { state_->node[key] = number_text(v, 7); }
void ConfigWriter::operator()(const char* key, const int& v, Range) { state_->node[key] = v; }
void ConfigWriter::operator()(const char* key, const bool& v, Range) { state_->node[key] = v; }
void ConfigWriter::operator()(const char* key, const std::string& v, Range) { state_->node[key] = v; }
void ConfigWriter::operator()(const char* key, const std::vector<double>& v, Range) {
  YAML::Node seq(YAML::NodeType::Sequence);
  for (double x : v) seq.push_back(number_text(x, 15));
  seq.SetStyle(YAML::EmitterStyle::Flow);
  state_->node[key] = seq;
}
void ConfigWriter::attach(const char* key, const ConfigWriter& child) { state_->node[key] = child.state_->node; }

std::string ConfigWriter::str() const {
  YAML::Emitter out;
  out << state_->node;
  return std::string(out.c_str()) + "\n";
}

void write_text_file(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  if (!out) throw Error("cannot write " + path);
  out << text;
  if (!out) throw Error("write failed: " + path);
}

}  // namespace sp
