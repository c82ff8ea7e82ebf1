#include "shared/core/yaml_options.h"

#include <gtest/gtest.h>

namespace longmap::core {
namespace {

struct ExampleOptions {
  int max_features = 700;
  double rate_hz = 20.0;
  bool enabled = false;
  std::string name = "default";
  std::vector<double> weights = {1.0};
  struct Inner {
    uint32_t cpu = 0;
  } inner;
};

Status Load(const std::string& text, ExampleOptions* options) {
  auto node = LoadYamlString(text, "test.yaml");
  if (!node.ok()) return node.status();
  YamlOptionsReader reader(*node, "test.yaml");
  reader.Read("max_features", &options->max_features);
  reader.Read("rate_hz", &options->rate_hz);
  reader.Read("enabled", &options->enabled);
  reader.ReadRequired("name", &options->name);
  reader.Read("weights", &options->weights);
  reader.Child("inner").Read("cpu", &options->inner.cpu);
  return reader.Finish();
}

TEST(YamlOptions, ReadsKnownKeysAndKeepsDefaults) {
  ExampleOptions o;
  const Status s = Load("name: vio\nrate_hz: 30\nweights: [0.5, 2]\ninner: {cpu: 3}\n", &o);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(o.name, "vio");
  EXPECT_DOUBLE_EQ(o.rate_hz, 30.0);
  EXPECT_EQ(o.max_features, 700);
  EXPECT_FALSE(o.enabled);
  ASSERT_EQ(o.weights.size(), 2u);
  EXPECT_DOUBLE_EQ(o.weights[1], 2.0);
  EXPECT_EQ(o.inner.cpu, 3u);
}

TEST(YamlOptions, UnknownKeyIsAnErrorWithFileLineAndPath) {
  ExampleOptions o;
  const Status s = Load("name: a\ninner:\n  cpu: 1\n  cpus: 2\n", &o);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(), "test.yaml:4: key 'inner.cpus' is not a known option");
}

TEST(YamlOptions, WrongTypesAreErrors) {
  ExampleOptions o;
  Status s = Load("name: a\nmax_features: 1.5\n", &o);
  EXPECT_EQ(s.message(), "test.yaml:2: key 'max_features' must be an integer, got '1.5'");
  s = Load("name: a\nenabled: maybe\n", &o);
  EXPECT_EQ(s.message(), "test.yaml:2: key 'enabled' must be a boolean, got 'maybe'");
  s = Load("name: a\nrate_hz: [1]\n", &o);
  EXPECT_EQ(s.message(), "test.yaml:2: key 'rate_hz' must be a number");
  s = Load("name: a\nweights: [1, x]\n", &o);
  EXPECT_EQ(s.message(), "test.yaml:2: key 'weights[1]' must be a number, got 'x'");
  s = Load("name: a\ninner: {cpu: -1}\n", &o);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("inner.cpu"), std::string::npos) << s.message();
  s = Load("name: a\ninner: 3\n", &o);
  EXPECT_EQ(s.message(), "test.yaml:2: key 'inner' must be a map of keys");
}

TEST(YamlOptions, MissingRequiredKeyAndSyntaxError) {
  ExampleOptions o;
  Status s = Load("rate_hz: 1\n", &o);
  EXPECT_EQ(s.message(), "test.yaml:1: key 'name' is required but missing");
  s = Load("name: [unclosed\n", &o);
  EXPECT_EQ(s.code(), StatusCode::kParseError);
  EXPECT_NE(s.message().find("test.yaml:"), std::string::npos);
}

TEST(YamlOptions, MissingFileIsNotFound) {
  const auto node = LoadYamlFile("/nonexistent/longmap.yaml");
  ASSERT_FALSE(node.ok());
  EXPECT_EQ(node.status().code(), StatusCode::kNotFound);
  EXPECT_NE(node.status().message().find("/nonexistent/longmap.yaml"), std::string::npos);
}

}  // namespace
}  // namespace longmap::core
