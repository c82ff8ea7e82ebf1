#pragma once

// Strict yaml loading for options structs (DESIGN.md: an unknown or ill-typed key is an error,
// never silently ignored). Each XxxOptions struct keeps its defaults in-class; a loader reads the
// keys it knows into it and the reader reports the first wrong type, missing required key, or key
// that nobody read, with the file, the key path and the line:
//
//   core::YamlOptionsReader reader(node, "config/daemon.yaml");
//   reader.Read("rate_hz", &options.rate_hz);
//   core::YamlOptionsReader& vio = reader.Child("vio");
//   vio.Read("max_features", &options.vio.max_features);
//   LONGMAP_RETURN_IF_ERROR(reader.Finish());
//   LONGMAP_RETURN_IF_ERROR(options.Validate());
//
// yaml-cpp throws; nothing here lets an exception out.

#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "shared/core/status.h"

namespace longmap::core {

// Parses a yaml file (or text, with `source` naming it in messages); syntax errors name the line.
Expected<YAML::Node> LoadYamlFile(const std::string& path);
Expected<YAML::Node> LoadYamlString(const std::string& text, const std::string& source);

class YamlOptionsReader {
 public:
  // `source` names the file in messages; `node` must be a map, or null for an empty document.
  YamlOptionsReader(const YAML::Node& node, std::string source);
  YamlOptionsReader(const YamlOptionsReader&) = delete;
  YamlOptionsReader& operator=(const YamlOptionsReader&) = delete;

  bool Has(const std::string& key) const;
  // The raw node under `key` (marked read), for values the caller parses itself.
  YAML::Node Raw(const std::string& key);

  // Reads `key` into *value when present and leaves the default otherwise. T is bool, int,
  // int64_t, uint32_t, double, std::string, or a std::vector of those.
  template <typename T>
  void Read(const std::string& key, T* value) {
    read_keys_.insert(key);
    if (!Has(key)) return;
    ConvertInto(node_[key], KeyPath(key), value);
  }
  // As Read, but a missing key is an error.
  template <typename T>
  void ReadRequired(const std::string& key, T* value) {
    if (!Has(key)) {
      Fail(key, "is required but missing");
      return;
    }
    Read(key, value);
  }

  // The reader of the nested map under `key` (an empty one when absent), owned by this reader.
  // Its errors and unread keys are reported by the root's Finish().
  YamlOptionsReader& Child(const std::string& key);

  // Records an error against `key`, e.g. a value outside an enum: "file.yaml:12: key 'a.b' <what>".
  void Fail(const std::string& key, const std::string& what);

  // The first error recorded anywhere in the tree, else the first key that nobody read.
  Status Finish() const;

 private:
  YamlOptionsReader(const YAML::Node& node, std::string source, std::string path,
                    std::shared_ptr<Status> first_error);
  std::string KeyPath(const std::string& key) const;
  std::string Where(const YAML::Node& node, const std::string& key_path) const;
  void Record(Status status);
  Status CheckUnread() const;

  template <typename T>
  static const char* TypeName() {
    if constexpr (std::is_same_v<T, bool>) return "a boolean";
    else if constexpr (std::is_same_v<T, std::string>) return "a string";
    else if constexpr (std::is_unsigned_v<T>) return "a non-negative integer";
    else if constexpr (std::is_integral_v<T>) return "an integer";
    else return "a number";
  }

  template <typename T>
  void ConvertInto(const YAML::Node& node, const std::string& key_path, T* value) {
    if constexpr (requires { typename T::value_type; } && !std::is_same_v<T, std::string>) {
      if (!node.IsSequence()) {
        Record(InvalidArgument(Where(node, key_path) + " must be a list"));
        return;
      }
      T out(node.size());
      for (size_t i = 0; i < node.size(); ++i) {
        ConvertInto(node[i], key_path + "[" + std::to_string(i) + "]", &out[i]);
      }
      *value = std::move(out);
    } else {
      if (!node.IsScalar()) {
        Record(InvalidArgument(Where(node, key_path) + " must be " + TypeName<T>()));
        return;
      }
      try {
        *value = node.as<T>();
      } catch (const YAML::Exception&) {
        Record(InvalidArgument(Where(node, key_path) + " must be " + TypeName<T>() + ", got '" +
                               node.Scalar() + "'"));
      }
    }
  }

  YAML::Node node_;
  std::string source_;
  std::string path_;  // key path of node_ from the root, "" at the root
  std::shared_ptr<Status> first_error_;
  std::set<std::string> read_keys_;
  std::map<std::string, std::unique_ptr<YamlOptionsReader>> children_;
};

}  // namespace longmap::core
