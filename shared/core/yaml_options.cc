#include "shared/core/yaml_options.h"

namespace longmap::core {

Expected<YAML::Node> LoadYamlFile(const std::string& path) {
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    return NotFound(path + ": cannot open yaml file");
  } catch (const YAML::Exception& e) {
    return ParseError(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

Expected<YAML::Node> LoadYamlString(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return ParseError(source + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

YamlOptionsReader::YamlOptionsReader(const YAML::Node& node, std::string source)
    : YamlOptionsReader(node, std::move(source), "", std::make_shared<Status>()) {}

YamlOptionsReader::YamlOptionsReader(const YAML::Node& node, std::string source, std::string path,
                                     std::shared_ptr<Status> first_error)
    : node_(node), source_(std::move(source)), path_(std::move(path)),
      first_error_(std::move(first_error)) {
  if (node_.IsDefined() && !node_.IsNull() && !node_.IsMap()) {
    Record(InvalidArgument(Where(node_, path_.empty() ? "<document>" : path_) +
                           " must be a map of keys"));
  }
}

bool YamlOptionsReader::Has(const std::string& key) const {
  return node_.IsMap() && node_[key].IsDefined();
}

YAML::Node YamlOptionsReader::Raw(const std::string& key) {
  read_keys_.insert(key);
  return Has(key) ? node_[key] : YAML::Node();
}

YamlOptionsReader& YamlOptionsReader::Child(const std::string& key) {
  read_keys_.insert(key);
  auto it = children_.find(key);
  if (it == children_.end()) {
    const YAML::Node child = Has(key) ? node_[key] : YAML::Node();
    it = children_
             .emplace(key, std::unique_ptr<YamlOptionsReader>(
                               new YamlOptionsReader(child, source_, KeyPath(key), first_error_)))
             .first;
  }
  return *it->second;
}

void YamlOptionsReader::Fail(const std::string& key, const std::string& what) {
  const YAML::Node node = Has(key) ? node_[key] : node_;
  Record(InvalidArgument(Where(node, KeyPath(key)) + " " + what));
}

Status YamlOptionsReader::Finish() const {
  if (!first_error_->ok()) return *first_error_;
  return CheckUnread();
}

Status YamlOptionsReader::CheckUnread() const {
  if (node_.IsMap()) {
    for (const auto& entry : node_) {
      const std::string key = entry.first.as<std::string>();
      if (!read_keys_.count(key)) {
        return InvalidArgument(Where(entry.first, KeyPath(key)) + " is not a known option");
      }
    }
  }
  for (const auto& [key, child] : children_) {
    LONGMAP_RETURN_IF_ERROR(child->CheckUnread());
  }
  return Status::Ok();
}

std::string YamlOptionsReader::KeyPath(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

std::string YamlOptionsReader::Where(const YAML::Node& node, const std::string& key_path) const {
  std::string where = source_;
  const YAML::Mark mark = node.Mark();
  if (mark.line >= 0) where += ":" + std::to_string(mark.line + 1);
  return where + ": key '" + key_path + "'";
}

void YamlOptionsReader::Record(Status status) {
  if (first_error_->ok()) *first_error_ = std::move(status);
}

}  // namespace longmap::core
