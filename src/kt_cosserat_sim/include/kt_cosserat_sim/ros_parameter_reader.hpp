// Reading a node's private ROS parameters with type checking, shared by the ROS nodes (limb_sim_node,
// kt_inverse_node). For the ROS nodes only: the kt_cosserat_model library stays ROS-free and must not include this
// header. Header-only; users get it through the kt_ros_parameter_reader target (include dir + catkin's).
#pragma once

#include <ros/node_handle.h>

#include <cstddef>
#include <cstdlib>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace kt_cosserat_sim {
namespace ros_params {

// A parameter that is present but unusable (wrong type, unknown enum value, wrong list length).
class ParameterError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// How the error messages name the type a parameter must have: "parameter <name> must be <typeName<T>()>".
template <typename T>
const char* typeName();
template <>
inline const char* typeName<double>() {
  return "a number";
}
template <>
inline const char* typeName<int>() {
  return "an integer";
}
template <>
inline const char* typeName<bool>() {
  return "a boolean";
}
template <>
inline const char* typeName<std::string>() {
  return "a string";
}
template <>
inline const char* typeName<std::vector<double>>() {
  return "a list of numbers";
}
template <>
inline const char* typeName<std::vector<std::string>>() {
  return "a list of strings";
}

// Reads the keys of one private namespace, remembering which ones it asked for.
class Reader {
 public:
  explicit Reader(const ros::NodeHandle& nh) : nh_(nh) {}

  // Leaves `value` as it is when the key is absent; throws ParameterError when it is present with the wrong type.
  template <typename T>
  void get(const std::string& key, T& value) {
    known_.insert(nh_.resolveName(key));
    if (!nh_.hasParam(key)) return;
    T read{};
    if (!nh_.getParam(key, read)) {
      throw ParameterError("parameter " + nh_.resolveName(key) + " must be " + typeName<T>() + numberHint(key));
    }
    value = read;
  }

  // A list of exactly n numbers; absent: `values` stay as they are.
  void getArray(const std::string& key, double* values, std::size_t n) {
    std::vector<double> list(values, values + n);
    get(key, list);
    if (list.size() != n) {
      std::ostringstream out;
      out << "parameter " << nh_.resolveName(key) << " must have " << n << " entries, has " << list.size();
      throw ParameterError(out.str());
    }
    for (std::size_t i = 0; i < n; ++i) values[i] = list[i];
  }
  template <std::size_t N>
  void getArray(const std::string& key, double (&values)[N]) {
    getArray(key, values, N);
  }

  // YAML 1.1 (rosparam) reads 70e3 and 1e-9 as strings: for a string that strtod reads whole, how to write it.
  std::string numberHint(const std::string& key) const {
    std::string text;
    if (!nh_.getParam(key, text) || text.empty()) return "";
    char* end = nullptr;
    std::strtod(text.c_str(), &end);
    if (*end != '\0') return "";
    return ", is the string '" + text +
           "' (YAML 1.1 reads an exponent form as a number only with a dot and a signed exponent: 7.0e+4, 1.0e-9)";
  }

  // Throws ParameterError for a key that is set to a value where a dictionary of known keys belongs (`~model: hello`
  // where ~model/ holds the limb's keys): the keys below it would silently keep their defaults. Call it after the
  // last get().
  void requireDictionaries() const {
    std::vector<std::string> names;
    if (!nh_.getParamNames(names)) return;
    for (const std::string& name : names) {
      const std::string prefix = name + "/";
      const auto below = known_.lower_bound(prefix);
      if (known_.count(name) != 0 || below == known_.end() || below->compare(0, prefix.size(), prefix) != 0) continue;
      throw ParameterError("parameter " + name + " must be a dictionary (of keys such as " + *below + "), is " +
                           describeValue(name));
    }
  }

  // A key the node does not read but expects (a dynamic_reconfigure server's copy of a parameter): not unknown.
  void expect(const std::string& key) { known_.insert(nh_.resolveName(key)); }

  // Keys below the private namespace that nothing asked for: most likely typos.
  std::vector<std::string> unknownKeys() const {
    std::vector<std::string> names;
    std::vector<std::string> unknown;
    if (!nh_.getParamNames(names)) return unknown;
    const std::string prefix = nh_.getNamespace() + "/";
    for (const std::string& name : names) {
      if (name.compare(0, prefix.size(), prefix) == 0 && known_.count(name) == 0) unknown.push_back(name);
    }
    return unknown;
  }

 private:
  // "the string 'hello'", "a number", ... for a message.
  std::string describeValue(const std::string& name) const {
    XmlRpc::XmlRpcValue value;
    if (!nh_.getParam(name, value)) return "unreadable";
    switch (value.getType()) {
      case XmlRpc::XmlRpcValue::TypeString: {
        const std::string text = value;
        return "the string '" + (text.size() > 60 ? text.substr(0, 60) + "..." : text) + "'";
      }
      case XmlRpc::XmlRpcValue::TypeBoolean: return "a boolean";
      case XmlRpc::XmlRpcValue::TypeInt: return "an integer";
      case XmlRpc::XmlRpcValue::TypeDouble: return "a number";
      case XmlRpc::XmlRpcValue::TypeArray: return "a list";
      default: return "not a dictionary";
    }
  }

  const ros::NodeHandle& nh_;
  std::set<std::string> known_;
};

}  // namespace ros_params
}  // namespace kt_cosserat_sim
