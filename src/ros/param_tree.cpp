#include "ros/param_tree.hpp"

#include <fmt/format.h>

#include <cmath>

#include "core/error.hpp"

namespace fusionmap::rosnode {

namespace {

/// A double as YAML text that reads back to the same value (.inf and .nan for the non-finite).
std::string number_text(double d) {
  if (std::isnan(d)) return ".nan";
  if (std::isinf(d)) return d > 0 ? ".inf" : "-.inf";
  return fmt::format("{}", d);
}

}  // namespace

YAML::Node to_yaml(XmlRpc::XmlRpcValue& v, const std::string& where) {
  using X = XmlRpc::XmlRpcValue;
  switch (v.getType()) {
    case X::TypeBoolean: return YAML::Node(static_cast<bool>(v) ? "true" : "false");
    case X::TypeInt: return YAML::Node(fmt::format("{}", static_cast<int>(v)));
    case X::TypeDouble: return YAML::Node(number_text(static_cast<double>(v)));
    case X::TypeString: return YAML::Node(static_cast<std::string>(v));
    case X::TypeArray: {
      YAML::Node seq(YAML::NodeType::Sequence);
      for (int i = 0; i < v.size(); ++i) seq.push_back(to_yaml(v[i], fmt::format("{}[{}]", where, i)));
      return seq;
    }
    case X::TypeStruct: {
      YAML::Node map(YAML::NodeType::Map);
      for (auto& [key, child] : v) map[key] = to_yaml(child, where + "/" + key);
      return map;
    }
    default: throw Error(fmt::format("{}: a parameter of a type fusionmap cannot read (base64 or date-time)", where));
  }
}

}  // namespace fusionmap::rosnode
